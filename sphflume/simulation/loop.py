"""The simulation: one run of a built case. It owns the clock, lands every step on scheduled
output times exactly, writes snapshots, series, checkpoints and the summary, and shows progress;
the model (:mod:`sphflume.simulation.model`) advances the state.
"""

from __future__ import annotations

import math
import signal
import time
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
from rich.console import Console
from rich.progress import BarColumn, Progress, TextColumn, TimeRemainingColumn

from sphflume.build.model import make_model
from sphflume.build.scene import domain_box
from sphflume.build.setup import Setup
from sphflume.geometry.lattice import FLUID, RETIRED
from sphflume.output.progress_log import progress_log
from sphflume.output.snapshots import SnapshotWriter
from sphflume.output.summary import write_json
from sphflume.output.writers import Writer
from sphflume.probes.recorder import Recorder
from sphflume.runtime.threads import (
    ThreadGovernor,
    default_threads,
    usable_cores,
)
from sphflume.runtime.throughput import record_run
from sphflume.simulation.checkpoint import (
    CHECKPOINT,
    FAILED_CHECKPOINT,
    RESUMABLE_CHANGES,
    Checkpoint,
    ResumeError,
    incompatible_keys,
    read_checkpoint,
    write_checkpoint,
)
from sphflume.simulation.model import REORDER_INTERVAL, Model
from sphflume.simulation.stability import Unstable, make_monitor
from sphflume.simulation.stop import StopRequest
from sphflume.simulation.summary import drained_block, fluid_extent, lost_particles, print_summary
from sphflume.simulation.warm_up import warm_up
from sphflume.sph.rates import (
    equation_of_state,
)
from sphflume.time_stepping.schedule import Every
from sphflume.time_stepping.timestep import land_on

EXIT_OK, EXIT_UNSTABLE, EXIT_INTERRUPTED = 0, 3, 130


@dataclass
class RunSummary:
    """What a run reports in ``summary.json``; ``exit_code`` is the CLI's exit status."""

    data: dict[str, Any]
    exit_code: int
    out_dir: Path
    model: Model | None = field(default=None, repr=False)


def holds_run(out_dir: str | Path) -> bool:
    """Whether a folder already holds the outputs of a run."""
    folder = Path(out_dir)
    return any((folder / name).exists() for name in ("summary.json", "particles.pvd", CHECKPOINT))


class Simulation:
    """One run of a built case: the model, its schedules, outputs and monitor."""

    def __init__(self, setup: Setup, out_dir: Path, overwrite: bool, resume: bool):
        self.setup, self.out_dir = setup, out_dir
        case = setup.case
        self.model = make_model(setup)
        self.box = domain_box(setup)
        self.monitor = make_monitor(setup, self.box, self.model.motion)
        output = case.output
        self.checkpoint_times = Every(output.checkpoint_interval or output.snapshot_interval)
        self.checkpoint_pending = False
        self.t, self.wall_before, self.resumes, self.resumed_from = 0.0, 0.0, 0, None
        model = self.model
        self.recorder = Recorder(
            setup,
            out_dir,
            model.physics.kernel,
            model.ids,
            model.particles.x,
            model.particles.kind,
            model.motion,
        )
        self.snapshot_writer = SnapshotWriter(setup, out_dir, self.box, overwrite=overwrite)
        # the outputs (sphflume.output.writers.Writer), in the order of their summary.json keys;
        # a new output is a writer added here
        self.writers: list[Writer] = [self.snapshot_writer, self.recorder]
        if resume:
            self._resume()
        else:
            self.fluid_mass0 = float(model.particles.m[model.particles.kind == FLUID].sum())
            self.monitor.record_start(model)
            for writer in self.writers:
                writer.start(self)
            self.flush()

    def _resume(self) -> None:
        saved = read_checkpoint(self.out_dir / CHECKPOINT)
        given = self.setup.case.model_dump(mode="json", exclude_none=True)
        differing = incompatible_keys(saved.case, given)
        if differing:
            raise ResumeError(
                f"the case differs from the checkpoint's in {', '.join(differing)}; a resumed "
                f"run may change only {', '.join(RESUMABLE_CHANGES)}"
            )
        self.model.restore(saved.particles, saved.steps, saved.force_evaluations)
        self.t = self.resumed_from = saved.t
        self.wall_before, self.resumes = saved.wall_time_s, saved.resumes + 1
        self.fluid_mass0 = saved.fluid_mass0
        for schedule in (*(writer.schedule for writer in self.writers), self.checkpoint_times):
            schedule.due(self.t)
        for writer in self.writers:
            # the checkpoint keeps the series' state (its "recorder" group); the snapshots
            # are read back from their files
            writer.resume(self.t, saved.recorder if writer.name == "recorder" else {})
        self.monitor.restore(saved.monitor)

    def pressures(self) -> np.ndarray:
        model = self.model
        equation_of_state(model.physics, model.particles, model.rates)
        return model.rates.p

    def flush(self) -> None:
        """Every output's files up to date (at each snapshot, checkpoint and the end)."""
        for writer in self.writers:
            writer.flush()

    def checkpoint(self, name: str, wall_time: float) -> None:
        """The state now, with the outputs flushed so their files hold every row up to now."""
        self.flush()
        model = self.model
        state = Checkpoint(
            t=self.t,
            steps=model.steps,
            force_evaluations=model.force_evaluations,
            wall_time_s=self.wall_before + wall_time,
            resumes=self.resumes,
            fluid_mass0=self.fluid_mass0,
            case=self.setup.case.model_dump(mode="json", exclude_none=True),
            particles=model.state(),
            recorder=self.recorder.state(),
            monitor=self.monitor.state(),
        )
        write_checkpoint(self.out_dir / name, state)

    def step(self, duration: float) -> float:
        """One step (landing on the next output time); the outputs due after it."""
        model, t = self.model, self.t
        dt = model.rates_and_timestep(t)
        self.monitor.check_timestep(dt, t, model.steps)
        target = min(*(writer.schedule.next for writer in self.writers), duration)
        dt = land_on(dt, t, target)
        model.advance(t, dt)
        if model.reused_ids.size:
            self.recorder.seaward_again(model.reused_ids)
            model.reused_ids = model.reused_ids[:0]
        self.t = t = target if target - (t + dt) < 1e-9 * dt else t + dt
        if self.monitor.due(model.steps):
            self.monitor.check(model, t)
        due = [writer for writer in self.writers if writer.schedule.due(t)]
        for writer in due:
            writer.write(self)
        if self.snapshot_writer in due:
            self.flush()
        if self.checkpoint_times.due(t):
            self.checkpoint_pending = True
        return dt

    @property
    def at_checkpointable_step(self) -> bool:
        """Right after a re-sort: the neighbour list is rebuilt from the positions alone, so
        the state in a checkpoint taken now determines the rest of the run exactly."""
        return self.model.steps % REORDER_INTERVAL == 0

    def after_failure(self, wall_time: float) -> None:
        """Keep the failed state for inspection: a last snapshot and its own checkpoint (the
        last good checkpoint.h5 stays, to resume from with changed settings)."""
        if self.t > self.snapshot_writer.last_time:
            self.snapshot_writer.write(self)
            self.flush()
        self.checkpoint(FAILED_CHECKPOINT, wall_time)


def run_setup(
    setup: Setup,
    out_dir: str | Path,
    *,
    threads: int | None = None,
    console: Console | None = None,
    overwrite: bool = False,
    resume: bool = False,
    on_progress: Callable[[float, float, str], None] | None = None,
) -> RunSummary:
    """Run a built case to its duration, writing snapshots and ``summary.json`` into out_dir.

    With ``resume`` the run continues from ``out_dir/checkpoint.h5`` (ResumeError if there is
    none or the case differs in more than duration, outputs, stability settings or CFL).
    ``on_progress(t, duration, info)`` is called about twice a second (batch runs use it to
    show every case in one display).
    """
    out_dir = Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    # no more threads than numba's pool (NUMBA_NUM_THREADS) has
    threads = min(threads or default_threads(setup.lattice.count["total"]), usable_cores())
    governor = ThreadGovernor(threads)
    compile_time = warm_up(setup)
    sim = Simulation(setup, out_dir, overwrite, resume)
    model, case = sim.model, setup.case
    duration = case.run.duration
    status, message, exit_code, diagnosis = "completed", "", EXIT_OK, None
    started = time.perf_counter()
    steps0 = model.steps
    progress = _progress(console)
    task = progress.add_task(case.case.name, total=duration, info="", completed=sim.t)
    log = progress_log(console)
    last_update = 0.0
    checkpointed = started  # wall clock of the last checkpoint
    dt = math.nan  # no step yet (a resume at the end of the run makes none)
    wall_interval = case.output.checkpoint_wall_interval
    try:
        if not resume:
            sim.monitor.check_start(model)
        with progress, StopRequest() as stop:
            while sim.t < duration:
                step_started = time.perf_counter()
                dt = sim.step(duration)
                step_ended = time.perf_counter()
                governor.record(step_ended - step_started)
                if sim.at_checkpointable_step and (
                    sim.checkpoint_pending
                    or stop.signum
                    or step_ended - checkpointed > wall_interval
                ):
                    sim.checkpoint(CHECKPOINT, time.perf_counter() - started)
                    sim.checkpoint_pending = False
                    checkpointed = time.perf_counter()
                    if stop.signum:
                        name = signal.Signals(stop.signum).name
                        status, exit_code = "interrupted", 128 + stop.signum
                        message = f"stopped by {name} at t = {sim.t:.6g} s; continue with --resume"
                        break
                now = time.perf_counter()
                if now - last_update > 0.5:
                    last_update = now
                    info = _progress_info(sim.t, dt, model.steps - steps0, now - started)
                    progress.update(task, completed=sim.t, info=info)
                    if log is not None:
                        log.update(case.case.name, sim.t / duration, info)
                    if on_progress is not None:
                        on_progress(sim.t, duration, info)
            # the last frame shows where the run ended, not the last half-second update
            info = _progress_info(sim.t, dt, model.steps - steps0, time.perf_counter() - started)
            progress.update(task, completed=sim.t, info=info)
        if status == "completed":
            sim.checkpoint(CHECKPOINT, time.perf_counter() - started)
    except Unstable as error:
        status, message, exit_code = "unstable", str(error), EXIT_UNSTABLE
        diagnosis = error.diagnosis.as_dict()
        sim.after_failure(time.perf_counter() - started)
    except KeyboardInterrupt:
        status, exit_code = "interrupted", EXIT_INTERRUPTED
        message = "interrupted by the user (no checkpoint written at this time)"
    wall_time = time.perf_counter() - started
    sim.flush()
    data = _summary(sim, status, message, wall_time, compile_time)
    data["threads"] = threads
    data["threads_used_last"] = governor.threads
    data["console_output_lost"] = getattr(console.file, "lost", None) if console else None
    data["stability"]["diagnosis"] = diagnosis
    write_json(out_dir / "summary.json", data)
    record_run(data, case.numerics.integrator)  # for validate's wall-time estimates
    if console is not None:
        print_summary(console, data)
    return RunSummary(data, exit_code, out_dir, model)


def _progress_info(t: float, dt: float, steps: int, wall: float) -> str:
    return f"t={t:.3f} s  dt={dt:.2e} s  {steps / max(wall, 1e-9):.0f} steps/s"


def _summary(
    sim: Simulation, status: str, message: str, wall_time: float, compile_time: float
) -> dict[str, Any]:
    model, setup = sim.model, sim.setup
    t = sim.t
    total_wall = sim.wall_before + wall_time
    lost = lost_particles(model, sim.box)
    n = model.particles.x.size
    fluid = (model.particles.kind == FLUID) | (model.particles.kind == RETIRED)
    return {
        "status": status,
        "message": message,
        "case": setup.case.case.name,
        "steps": model.steps,
        "force_evaluations": model.force_evaluations,
        "simulated_time_s": t,
        "wall_time_s": total_wall,
        "compile_time_s": compile_time,
        "wall_time_per_simulated_s": total_wall / t if t > 0 else None,
        "particles": setup.lattice.count,
        "particle_steps_per_s": n * model.steps / total_wall if total_wall > 0 else None,
        "mean_dt_s": t / model.steps if model.steps else None,
        "particle_spacing_m": setup.dx,
        "smoothing_length_m": setup.h,
        "sound_speed_m_s": setup.c0,
        "balance": {
            "fluid_particles_initial": int(setup.lattice.count["fluid"]),
            "fluid_particles_final": int(np.count_nonzero(fluid)),
            "particles_lost": int(lost.size),
            "lost_ids": lost[:100].tolist(),
            "fluid_mass_initial_kg_per_m": sim.fluid_mass0,
            "fluid_mass_final_kg_per_m": float(model.particles.m[fluid].sum()),
            "fluid_mass_in_domain_kg_per_m": float(
                model.particles.m[fluid].sum() - model.particles.m[0] * lost.size
            ),
            **drained_block(setup, model),
        },
        "fluid_extent": fluid_extent(model),
        "stability": sim.monitor.summary(),
        "resume": {"resumes": sim.resumes, "resumed_from_s": sim.resumed_from},
        **{
            key: value for writer in sim.writers for key, value in writer.summary_items(sim).items()
        },
        "case_file": setup.source,
        "inputs": setup.case.model_dump(mode="json", exclude_none=True),
    }


def _progress(console: Console | None) -> Progress:
    return Progress(
        TextColumn("[bold]{task.description}"),
        BarColumn(),
        TextColumn("{task.percentage:>5.1f}%"),
        TextColumn("{task.fields[info]}"),
        TimeRemainingColumn(),
        console=console or Console(quiet=True),
        disable=console is None,
    )
