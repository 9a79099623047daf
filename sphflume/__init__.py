"""sphflume: a numerical wave flume (2D weakly-compressible SPH) for coastal engineers."""

from sphflume.runtime.compile_cache import configure_compile_cache  # noqa: E402
from sphflume.runtime.threads import configure_threading  # noqa: E402
from sphflume.version import __version__

configure_threading()  # before any of numba's threads start
configure_compile_cache()  # before any jitted function is defined

from sphflume.api import RunResult, load_case, run, setup  # noqa: E402

__all__ = ["RunResult", "load_case", "run", "setup", "__version__"]
