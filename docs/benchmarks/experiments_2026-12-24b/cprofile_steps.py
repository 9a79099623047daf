"""400 steps of the developed Saville flow (from the t = 40 s checkpoint, two threads) under
cProfile, after 20 unprofiled ones: the 25 functions with the most time of their own."""

import cProfile
import os
import pstats
import tempfile
from pathlib import Path

import numba
from state import REPOSITORY, RUN

numba.set_num_threads(int(os.environ.get("THREADS", "2")))
from sphflume import simulation as simulation_module  # noqa: E402
from sphflume.build import build_setup  # noqa: E402
from sphflume.case.io import read_case  # noqa: E402
from sphflume.checkpoint import CHECKPOINT, read_checkpoint  # noqa: E402

case = read_case(REPOSITORY / "cases/saville/config1.toml", overrides=["run.duration=60"])
setup = build_setup(case)
simulation_module.warm_up(setup)
out = Path(tempfile.mkdtemp())
simulation = simulation_module.Simulation(setup, out, overwrite=True, resume=False)
saved = read_checkpoint(RUN / CHECKPOINT)
simulation.model.restore(saved.particles, saved.steps, saved.force_evaluations)
simulation.t = saved.t
for schedule in (simulation.snapshot_times, simulation.probe_times):
    schedule.due(simulation.t)
for _ in range(20):
    simulation.step(60.0)
profile = cProfile.Profile()
profile.enable()
for _ in range(400):
    simulation.step(60.0)
profile.disable()
pstats.Stats(profile).sort_stats("tottime").print_stats(25)
