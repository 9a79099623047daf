"""Where a step's time goes: each pass of the hot loop timed over a stretch of a real run
(:func:`profile`; ``scripts/profile_step.py`` is its entry point, with the options and examples).

The scene is built as ``sphflume run`` builds it and run through the
:class:`~sphflume.simulation.loop.Simulation` (probes, monitor and output schedule included, no
files kept); every pass is wrapped in a timer.
"""

from __future__ import annotations

import tempfile
import time
from collections import defaultdict
from pathlib import Path

from sphflume.build.setup import build_setup
from sphflume.case.io import read_case
from sphflume.simulation import loop as sim_module
from sphflume.simulation import model as model_module
from sphflume.simulation.checkpoint import CHECKPOINT, read_checkpoint
from sphflume.simulation.warm_up import warm_up
from sphflume.sph import rates as rates_module
from sphflume.sph.kernels import support_radius
from sphflume.studies.pages import REPOSITORY

ROOT = REPOSITORY


def profile(
    case: str,
    overrides: list[str],
    steps: int,
    skip: float,
    threads: int,
    from_run: Path | None = None,
) -> list[str]:
    import numba
    import numpy as np

    numba.set_num_threads(threads)
    setup = build_setup(read_case(ROOT / case, overrides=overrides))
    warm_up(setup)
    totals: dict[str, float] = defaultdict(float)

    def timed(name, function):
        def wrapper(*a, **k):
            started = time.perf_counter()
            result = function(*a, **k)
            totals[name] += time.perf_counter() - started
            return result

        return wrapper

    passes = {
        rates_module.EquationOfStatePass: "equation of state",
        rates_module.StrainRatePass: "strain rate (SPS)",
        rates_module.RatesPass: "rates (momentum, continuity)",
        rates_module.ShepardPass: "Shepard filter",
    }
    run_pass = rates_module.run_pass

    def timed_pass(pass_, *a):
        started = time.perf_counter()
        run_pass(pass_, *a)
        totals[passes[type(pass_)]] += time.perf_counter() - started

    rates_module.run_pass = timed_pass
    with tempfile.TemporaryDirectory() as out:
        simulation = sim_module.Simulation(setup, Path(out), overwrite=True, resume=False)
        model = simulation.model
        if from_run is not None:
            saved = read_checkpoint(from_run / CHECKPOINT)
            model.restore(saved.particles, saved.steps, saved.force_evaluations)
            simulation.t = saved.t
            for schedule in (writer.schedule for writer in simulation.writers):
                schedule.due(simulation.t)
        while simulation.t < skip:
            simulation.step(setup.case.run.duration)
        totals.clear()  # the passes were timed through the skipped stretch too
        model.neighbours.update = timed("neighbour list", model.neighbours.update)
        scheme = model.scheme
        model.scheme = scheme._replace(
            predict=timed("integrator", scheme.predict), finish=timed("integrator", scheme.finish)
        )
        model._place_paddle = timed("paddle", model._place_paddle)
        if model.before_step is not None:  # an absorbing paddle reads its gauge
            model.before_step = timed("paddle's absorption (its gauge)", model.before_step)
        model.reorder = timed("re-sort by cell", model.reorder)
        model_module.stable_timestep = timed("time step", model_module.stable_timestep)
        recorder, snapshots = simulation.recorder, simulation.snapshot_writer
        recorder.write = timed("probes (gauges, overtopping line)", recorder.write)
        snapshots.write = timed("snapshots", snapshots.write)
        simulation.monitor.check = timed("stability monitor", simulation.monitor.check)
        evaluations0, builds0 = model.force_evaluations, model.neighbours.builds
        t0 = simulation.t
        started = time.perf_counter()
        for _ in range(steps):
            simulation.step(setup.case.run.duration)
        wall = time.perf_counter() - started
        evaluations = model.force_evaluations - evaluations0
        builds = model.neighbours.builds - builds0
        p = model.particles
        start, index = model.neighbour_list(p)
        j = index.astype(np.int64)
        i = np.repeat(np.arange(p.x.size), np.diff(start))
        support = support_radius(model.physics.kernel)
        r2 = (p.x[i] - p.x[j]) ** 2 + (p.z[i] - p.z[j]) ** 2
        in_range = int(np.count_nonzero(r2 < support**2))
    n = int(p.x.size)
    accounted = sum(totals.values())
    totals["other (Python loop, schedules)"] = wall - accounted
    lines = [
        f"{setup.case.case.name}: {n:,} particles, dx = {setup.dx:g} m, {threads} thread(s), "
        f"{steps} steps from t = {t0:.3f} s to {simulation.t:.3f} s, {evaluations} force "
        f"evaluations, {builds} neighbour-list builds",
        f"{wall / steps * 1e3:.3f} ms/step, {n * steps / wall / 1e6:.2f} M particle-steps/s, "
        f"{in_range * evaluations / wall / 1e6:.1f} M pair interactions/s "
        f"({in_range / n:.1f} pairs per particle within 2h, {index.size / n:.1f} listed)",
        "",
        "| pass | ms/step | share |",
        "|---|---:|---:|",
    ]
    for name, seconds in sorted(totals.items(), key=lambda item: -item[1]):
        lines.append(f"| {name} | {seconds / steps * 1e3:.3f} | {seconds / wall:.1%} |")
    return lines
