"""The developed Saville flow (configuration 1, dx 0.05 m) at t = 40 s, as the rates pass sees
it: the model resumed from a run folder's checkpoint, its neighbour list and fresh rates.

    ROOT=<a checkout> python docs/benchmarks/experiments_2026-12-24b/time_rates.py

ROOT (default: this repository) is the checkout whose sphflume is imported, so that two
versions of the code can be timed against each other on the same state; RUN is the run
folder (default runs/perf/s1_dx005_b5ecc19, the whole run of docs/benchmarks/
whole_runs_2026-12-24)."""

import os
import sys
import tempfile
from pathlib import Path

REPOSITORY = Path(__file__).resolve().parents[3]
ROOT = Path(os.environ.get("ROOT", REPOSITORY))
sys.path.insert(0, str(ROOT))
RUN = REPOSITORY / os.environ.get("RUN", "runs/perf/s1_dx005_b5ecc19")


def resumed():
    """(setup, simulation) of the case resumed from the checkpoint, its clock set."""
    from sphflume.build import build_setup
    from sphflume.case.io import read_case
    from sphflume.checkpoint import CHECKPOINT, read_checkpoint
    from sphflume.simulation import Simulation

    case = read_case(REPOSITORY / "cases/saville/config1.toml", overrides=["run.duration=60"])
    setup = build_setup(case)
    simulation = Simulation(setup, Path(tempfile.mkdtemp()), overwrite=True, resume=False)
    saved = read_checkpoint(RUN / CHECKPOINT)
    simulation.model.restore(saved.particles, saved.steps, saved.force_evaluations)
    simulation.t = saved.t
    for schedule in (simulation.snapshot_times, simulation.probe_times):
        schedule.due(simulation.t)
    return setup, simulation


def load():
    """(model, physics, particles, start, index, rates) at the checkpoint."""
    from sphflume.sph.rates import allocate_rates

    model = resumed()[1].model
    particles = model.particles
    start, index = model.neighbour_list(particles)
    return model, model.physics, particles, start, index, allocate_rates(particles.x.size)
