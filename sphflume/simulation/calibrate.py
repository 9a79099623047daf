"""The wall-time estimate of `validate --calibrate`: a few steps of the case itself, timed now."""

from __future__ import annotations

import tempfile
import time
from pathlib import Path
from typing import Any

from sphflume.runtime.throughput import Estimate
from sphflume.simulation.loop import Simulation
from sphflume.simulation.warm_up import warm_up

CALIBRATION_STEPS = 30


def calibrate(setup: Any, steps: int, threads: int) -> Estimate:
    """Time CALIBRATION_STEPS steps of the case itself (after compiling) in a scratch folder."""

    warm_up(setup)
    particles = setup.lattice.count["total"]
    with tempfile.TemporaryDirectory() as scratch:
        simulation = Simulation(setup, Path(scratch), overwrite=True, resume=False)
        simulation.step(setup.case.run.duration)  # the first step builds the list
        started = time.perf_counter()
        for _ in range(CALIBRATION_STEPS):
            simulation.step(setup.case.run.duration)
        wall = time.perf_counter() - started
    rate = particles * CALIBRATION_STEPS / wall
    basis = (
        f"{CALIBRATION_STEPS} steps of this case from rest, timed now on {threads} thread(s) "
        "(a developed flow with breaking waves ran 1.1-1.5 times slower per step in "
        "docs/benchmarks/profile_2026-12-16_46bac0f.md)"
    )
    return Estimate(particles * steps / rate, rate, basis)
