"""Does a step get dearer as a process runs on? ms/step per 2,000 steps from a checkpoint,
outputs and checkpoints as a run makes them (an experiment)."""

import sys
import tempfile
import time
from pathlib import Path

import numba

from sphflume import simulation as sim_module
from sphflume.build import build_setup
from sphflume.case.io import read_case
from sphflume.checkpoint import CHECKPOINT, read_checkpoint

numba.set_num_threads(int(sys.argv[2]))
setup = build_setup(read_case(Path("cases/saville/config1.toml"), overrides=["run.duration=200"]))
sim_module.warm_up(setup)
with tempfile.TemporaryDirectory() as out:
    sim = sim_module.Simulation(setup, Path(out), overwrite=True, resume=False)
    model = sim.model
    saved = read_checkpoint(Path(sys.argv[1]) / CHECKPOINT)
    model.restore(saved.particles, saved.steps, saved.force_evaluations)
    sim.t = saved.t
    for schedule in (sim.snapshot_times, sim.probe_times, sim.checkpoint_times):
        schedule.due(sim.t)
    blocks = int(sys.argv[3])
    for block in range(blocks):
        t0 = time.perf_counter()
        builds0 = model.neighbours.builds
        for _ in range(2000):
            sim.step(200.0)
            if sim.checkpoint_pending and sim.at_checkpointable_step:
                sim.checkpoint(CHECKPOINT, 0.0)
                sim.checkpoint_pending = False
        ms = (time.perf_counter() - t0) / 2000 * 1e3
        print(
            f"block {block}: t = {sim.t:.2f} s, {ms:.2f} ms/step, "
            f"{model.neighbours.builds - builds0} builds",
            flush=True,
        )
