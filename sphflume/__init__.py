"""sphflume: a numerical wave flume (2D weakly-compressible SPH) for coastal engineers."""

from sphflume.api import RunResult, load_case, run, setup

__version__ = "0.1.0"
__all__ = ["RunResult", "load_case", "run", "setup", "__version__"]
