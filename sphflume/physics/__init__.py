"""The physics terms: equation of state, viscosity and turbulence, density treatments and wall
models."""
