"""Does a long process's allocation history slow its steps? Steps timed from a checkpoint,
then again after thousands of neighbour-list builds and re-sorts (an experiment)."""

import sys
import tempfile
import time
from pathlib import Path

import numba

from sphflume import simulation as sim_module
from sphflume.build import build_setup
from sphflume.case.io import read_case
from sphflume.checkpoint import CHECKPOINT, read_checkpoint

numba.set_num_threads(2)
setup = build_setup(read_case(Path("cases/saville/config1.toml"), overrides=["run.duration=80"]))
sim_module.warm_up(setup)
with tempfile.TemporaryDirectory() as out:
    sim = sim_module.Simulation(setup, Path(out), overwrite=True, resume=False)
    model = sim.model
    saved = read_checkpoint(Path(sys.argv[1]) / CHECKPOINT)
    model.restore(saved.particles, saved.steps, saved.force_evaluations)
    sim.t = saved.t
    for schedule in (sim.snapshot_times, sim.probe_times):
        schedule.due(sim.t)

    def timed(steps):
        t0 = time.perf_counter()
        for _ in range(steps):
            sim.step(80.0)
        return (time.perf_counter() - t0) / steps * 1e3

    print(f"fresh: {timed(1000):.2f} ms/step at t = {sim.t:.3f}", flush=True)
    churn = int(sys.argv[2])
    t0 = time.perf_counter()
    for k in range(churn):
        model.neighbours.invalidate()
        model.neighbour_list(model.particles)
        if k % 8 == 0:
            model.reorder()
    print(
        f"{churn} builds and {churn // 8} re-sorts in {time.perf_counter() - t0:.0f} s", flush=True
    )
    print(f"after: {timed(1000):.2f} ms/step at t = {sim.t:.3f}", flush=True)
    print(f"again: {timed(1000):.2f} ms/step at t = {sim.t:.3f}", flush=True)
