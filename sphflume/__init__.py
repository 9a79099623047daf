"""sphflume: a numerical wave flume (2D weakly-compressible SPH) for coastal engineers."""

__version__ = "0.1.0"
