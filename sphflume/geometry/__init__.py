"""The flume's geometry: the bed and structure profile and the initial particle lattice."""
