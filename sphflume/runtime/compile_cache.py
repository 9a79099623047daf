"""Where numba keeps sphflume's compiled code: a folder per version of the sources.

numba decides whether a cached compilation is still good from the modification time of the
one file that defines the function. sphflume's pair loops are assembled from term functions in
other files (kernels, viscosity, walls, density) with compile options set in yet another
(:mod:`sphflume.sph.terms`), so a change to those left the cached loop as it was: after an
update the loops ran the old terms, and here ran 1.7 times slower with the vectorisation that
the new options allow missing (docs/benchmarks/experiments_2026-12-16.md). Keying the whole
cache by a hash of every source file of the package (and numba's and Python's versions) makes
any change recompile everything once, and a second run of the same sources load it all from
the cache as before.
"""

from __future__ import annotations

import hashlib
import os
import platform
import sys
from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path

PACKAGE = Path(__file__).resolve().parents[1]
KEPT_VERSIONS = 8  # cache folders of other source versions kept (a few MB each)
# SPHFLUME_CACHE_DIR moves the cache; the default follows the XDG convention
CACHE_ENVIRONMENT = "SPHFLUME_CACHE_DIR"


def sources_digest() -> str:
    """A short hash of every ``.py`` file of the package, with numba's and Python's versions."""
    import numba

    digest = hashlib.sha256()
    digest.update(f"{numba.__version__} {platform.python_version()} {sys.platform}".encode())
    for path in sorted(PACKAGE.rglob("*.py")):
        digest.update(str(path.relative_to(PACKAGE)).encode())
        digest.update(path.read_bytes())
    return digest.hexdigest()[:16]


def cache_root() -> Path:
    """The folder that holds one cache folder per version of the sources."""
    if os.environ.get(CACHE_ENVIRONMENT):
        return Path(os.environ[CACHE_ENVIRONMENT])
    base = os.environ.get("XDG_CACHE_HOME") or Path.home() / ".cache"
    return Path(base) / "sphflume" / "numba"


def configure_compile_cache() -> Path:
    """Point numba's cache at this version's folder (before any jitted function is defined);
    returns the folder. Leaves a ``NUMBA_CACHE_DIR`` that the user set alone.

    Set in the environment, not only in ``numba.config``: numba re-reads its configuration from
    the environment at times, and the term functions compiled later (the overloads the pair
    loops are assembled from) were then cached in the source tree again.
    """
    import numba

    if os.environ.get("NUMBA_CACHE_DIR"):
        return Path(os.environ["NUMBA_CACHE_DIR"])
    folder = cache_root() / sources_digest()
    os.environ["NUMBA_CACHE_DIR"] = str(folder)
    numba.config.CACHE_DIR = str(folder)
    _prune(folder)
    return folder


def _prune(current: Path) -> None:
    """Remove all but the most recently used KEPT_VERSIONS cache folders of other versions."""
    import shutil

    try:
        others = [
            p
            for p in current.parent.iterdir()
            if p.is_dir() and p != current and len(p.name) == 16 and _is_hex(p.name)
        ]
        others.sort(key=lambda p: p.stat().st_mtime, reverse=True)
        for stale in others[KEPT_VERSIONS:]:
            shutil.rmtree(stale, ignore_errors=True)
    except OSError:
        pass  # a cache that cannot be tidied is still a cache


def _is_hex(name: str) -> bool:
    return all(c in "0123456789abcdef" for c in name)


class NotCached(Exception):
    """A jitted function was about to be compiled in this process: its code is not cached."""


@contextmanager
def compiling_refused(dispatcher) -> Iterator[None]:
    """Within it, a call of ``dispatcher`` with argument types whose compiled code the cache
    does not hold raises :class:`NotCached` instead of compiling it here; cached code loads as
    usual.

    Why: a parallel function that numba has just compiled and the same function loaded from
    its cache can run differently optimised code (numba issue 10617). Here the rates pass's
    driver then gave results that differed in the last digit, so that a case's first run
    (compiled) differed from its reruns (loaded) by round-off, which grows over a long run, and
    a killed first run did not resume bit for bit. Loading the code again in the process that
    compiled it does not help (its symbols are taken). So the caller compiles in a child
    process (:func:`sphflume.simulation.warm_up.warm_up`) and every run loads the cached code. The
    check reaches into numba's dispatcher and cache; where it cannot tell, it compiles here as
    before.
    """
    original = dispatcher.compile

    def compile_if_cached(signature):
        if not _in_cache(dispatcher, signature):
            raise NotCached(getattr(dispatcher, "__name__", "a jitted function"))
        return original(signature)

    dispatcher.compile = compile_if_cached
    try:
        yield
    finally:
        del dispatcher.compile  # the class's method again


def _in_cache(dispatcher, signature) -> bool:
    """Whether ``dispatcher`` holds, or its disk cache has, code for ``signature``."""
    try:
        from numba.core import sigutils

        arguments, _ = sigutils.normalize_signature(signature)
        if tuple(arguments) in dispatcher.overloads:
            return True
        cache = dispatcher._cache
        key = cache._index_key(signature, dispatcher.targetctx.codegen())
        return key in cache._cache_file._load_index()
    except Exception:  # numba's internals changed: cannot tell, so compile here
        return True
