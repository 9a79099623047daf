"""Compiling before a run: every kernel the case uses, loaded from the cache or compiled in a child
process.
"""

from __future__ import annotations

import time

import numpy as np

from sphflume.build.model import make_model
from sphflume.build.setup import (
    Setup,
)
from sphflume.runtime.compile_cache import NotCached, compiling_refused
from sphflume.sph.rates import (
    _for_each_particle,
)


def warm_up(setup: Setup) -> float:
    """Compile (or load from cache) every kernel on a small copy of the scene; returns seconds.

    The rates pass's parallel driver is never compiled in the process that runs: where the
    cache lacks it, a child process compiles it (:func:`compile_in_child`) and this one loads
    it, so that a first run computes with the same code as its reruns
    (:func:`~sphflume.runtime.compile_cache.compiling_refused` says why).
    """
    started = time.perf_counter()
    try:
        with compiling_refused(_for_each_particle):
            exercise_kernels(setup)
    except NotCached:
        compile_in_child(setup)
        exercise_kernels(setup)
    return time.perf_counter() - started


def exercise_kernels(setup: Setup) -> None:
    """Run every kernel the case uses once, on a few particles of each kind."""
    model = make_model(setup)
    model.select(
        np.concatenate([np.flatnonzero(model.particles.kind == k)[:30] for k in (0, 1, 2)])
    )
    dt = model.rates_and_timestep(0.0)
    model.advance(0.0, min(dt, 1e-6))
    if model.density_filter:
        model.filter_density()
    model.reorder()


def compile_in_child(setup: Setup) -> None:
    """Compile the case's kernels into the cache in a process of their own (``python -m
    sphflume.simulation.compile_child``, the case on its standard input). If that fails, this
    process compiles them itself when it next calls them."""
    import json
    import subprocess
    import sys

    payload = json.dumps(
        {"case": setup.case.model_dump(mode="json", exclude_none=True), "source": setup.source}
    )
    subprocess.run(
        [sys.executable, "-m", "sphflume.simulation.compile_child"],
        input=payload,
        text=True,
        capture_output=True,
        check=False,
    )
