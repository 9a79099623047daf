"""The model (particles + physics + one time step) and the simulation (run control and outputs).

The model knows nothing about files or schedules; the simulation owns the clock, lands every step
on scheduled output times exactly, writes snapshots and the summary, and shows progress.
"""

from __future__ import annotations

import math
import signal
import threading
import time
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
from rich.console import Console
from rich.progress import BarColumn, Progress, TextColumn, TimeRemainingColumn

from sphflume import __version__
from sphflume.build.setup import (
    Setup,
    absorption_offset_limit,
    domain_box,
    initial_particles,
    make_physics,
    wave_numbers,
)
from sphflume.case.schema import MLSFilter, ShepardFilter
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
from sphflume.runtime.compile_cache import NotCached, compiling_refused
from sphflume.probes.gauges import WaveGauges
from sphflume.probes.recorder import Recorder
from sphflume.analysis.wave_analysis import wave_analysis_block, wave_analysis_line
from sphflume.geometry.lattice import FLUID, PADDLE, RETIRED, WALL
from sphflume.output.paraview_state import write_paraview_state
from sphflume.output.progress_log import progress_log
from sphflume.output.summary import write_json
from sphflume.output.vtu import PARTICLE_KINDS, PvdCollection
from sphflume.physics.walls import DynamicWalls, ghost_nodes, mirrors_density, wall_reach2
from sphflume.sph.kernels import make_kernel, support_radius
from sphflume.sph.neighbours import FollowingPointList, VerletList, cell_order, make_cell_grid
from sphflume.sph.rates import (
    MLSPass,
    Particles,
    Physics,
    ShepardPass,
    _for_each_particle,
    allocate_rates,
    equation_of_state,
    evaluate_rates,
    filter_density,
)
from sphflume.simulation.stability import Unstable, make_monitor
from sphflume.runtime.threads import (
    CHUNK_PARTICLES,
    ThreadGovernor,
    default_threads,
    scheduled,
    usable_cores,
)
from sphflume.runtime.throughput import record_run
from sphflume.time_stepping.integrators import INTEGRATORS
from sphflume.time_stepping.timestep import land_on, stable_timestep
from sphflume.wavemaker.theory import AbsorbingPiston, slow_filters_lead

REORDER_INTERVAL = 50
# Neighbour-list skin as a fraction of the kernel support 2h: the list then holds 21 % more
# pairs, and lasts until neighbouring particles' moves differ by 10 % of 2h (VerletList; about
# 8 steps in the developed Saville flow at dx 0.05 m, 6 with the older test of the two largest
# moves). Measured with the older test: 0.05 to 0.15 within 10 % of each other, 0.2 slower.
NEIGHBOUR_SKIN = 0.1
EXIT_OK, EXIT_UNSTABLE, EXIT_INTERRUPTED = 0, 3, 130
ROUND_OFF = 1e-9  # relative tolerance of a scheduled time


class Model:
    """Particles, their physics and the paddle: advances the state by one step.

    Parameters
    ----------
    physics : Physics
        The scene's terms.
    particles : Particles
        Initial particles (owned and modified by the model).
    box : tuple
        (x_min, x_max, z_min, z_max) of the neighbour grid.
    motion : object
        Paddle motion law with ``displacement(t, z)`` and ``velocity(t, z)``.
    """

    def __init__(
        self,
        physics: Physics,
        particles: Particles,
        box: tuple[float, float, float, float],
        motion: Any,
        *,
        cfl: float,
        integrator: str,
        density_filter: tuple[Any, int] | None = None,
        bed_z: float,
        drain_zone: tuple[float, float] | None = None,
        return_zone: tuple[float, float] | None = None,
        spacing: float = 0.0,
    ):
        self.physics = physics
        self.spacing = spacing  # the lattice's dx (where returned water is placed)
        self.drain_zone = drain_zone
        self.return_zone = return_zone
        self.returned_particles, self.returned_volume, self.return_column = 0, 0.0, 0
        self.reused_ids = np.zeros(0, dtype=np.int64)  # ids given to returned water
        # a wavemaker with state (active absorption) measures before each step
        self.before_step = getattr(motion, "before_step", None)
        self.drained_volume, self.drained_particles = 0.0, 0
        self.box = box
        self.cfl = cfl
        scheme = INTEGRATORS[integrator]
        self.scheme = scheme._replace(
            predict=scheduled(CHUNK_PARTICLES, scheme.predict),
            finish=scheduled(CHUNK_PARTICLES, scheme.finish),
        )
        # (the filter's pass, its interval in steps) or None
        self.density_filter = density_filter
        self.motion = motion
        # the search reaches the kernel support and the repulsive walls' slightly longer range
        self.radius = max(support_radius(physics.kernel), math.sqrt(wall_reach2(physics.walls)))
        skin = NEIGHBOUR_SKIN * self.radius
        self.grid = make_cell_grid(*box, cell_size=self.radius + skin)
        self.neighbours = VerletList(self.grid, self.radius, skin)
        # modified dynamic walls: the fluid near each wall particle's ghost node
        mirrors = mirrors_density(physics.walls)
        self.ghosts = FollowingPointList(self.neighbours) if mirrors else None
        self.particles = particles
        self.ids = np.arange(particles.x.size)
        self.rest_x = particles.x.copy()
        self.bed_z = bed_z
        self.height = particles.z - bed_z
        self.rates = allocate_rates(particles.x.size)
        self._refresh_derived()
        self.steps = 0
        self.force_evaluations = 0

    def _refresh_derived(self) -> None:
        p = self.particles
        self.paddle = np.flatnonzero(p.kind == PADDLE)
        dynamic = isinstance(self.physics.walls, DynamicWalls)
        self.evolves = np.ones(p.x.size, dtype=np.bool_) if dynamic else p.kind == FLUID
        self.fixed_walls = p.kind == WALL  # whose pairs with each other the list leaves out
        self.half = Particles(*(a.copy() for a in p))  # the state the rates are evaluated at
        self.neighbours.invalidate()  # the list is of particle numbers
        self.rates_current = False  # whether self.rates are those of the present state

    def neighbour_list(self, particles: Particles) -> tuple[np.ndarray, np.ndarray]:
        """The neighbour list at these positions: one list serves both evaluations of a step
        and the steps after, until it could miss a pair (:class:`VerletList`). It holds no
        pair of two fixed wall particles: no term has one (a wall's density answers the fluid
        alone), and they are about a tenth of a flume's pairs."""
        return self.neighbours.update(particles.x, particles.z, self.fixed_walls)

    def _ghost_list(self, particles: Particles) -> tuple[np.ndarray, np.ndarray] | None:
        """The ghost list at these positions (after :meth:`neighbour_list`), or None: no
        modified dynamic walls."""
        if self.ghosts is None:
            return None
        p = particles
        return self.ghosts.update(p.x, p.z, lambda: ghost_nodes(p.x, p.z, p.kind, p.nx, p.nz))

    def _place_paddle(self, particles: Particles, t: float) -> None:
        if self.paddle.size == 0:
            return
        heights = self.height[self.paddle]
        particles.x[self.paddle] = self.rest_x[self.paddle] + self.motion.displacement(t, heights)
        particles.u[self.paddle] = self.motion.velocity(t, heights)

    def reorder(self) -> None:
        """Retire the fluid that left the domain, drain a draining basin, then sort all arrays
        by cell so that neighbours are near in memory."""
        self._retire_lost()
        p = self.particles
        if self.drain_zone is None:
            self.select(cell_order(self.grid, p.x, p.z))
            return
        kept = self._drain_basin()
        if self.return_zone is not None:
            drained = np.setdiff1d(np.arange(p.x.size), kept)
            self.particles = self._return_water(drained)
            kept = np.concatenate([kept, np.arange(p.x.size, p.x.size + drained.size)])
            p = self.particles
        self.select(kept[cell_order(self.grid, p.x[kept], p.z[kept])])

    def _return_water(self, drained: np.ndarray) -> Particles:
        """The particles with the drained ones placed again, on the free surface of the
        return zone: each one dx above the highest fluid particle within dx of the next
        column's centre line (columns in turn, so the water is spread), with that particle's
        velocity and density, and the drained particle's id (the overtopping line is told it
        is seaward again).

        Within dx, not within the column's own half dx either side: on a sloping surface a
        neighbour column's top can stand higher, and a particle put closer than dx to it
        carries a density that its packing does not have; continuity keeps that offset, and
        the water returned over a 20-wave run (a fifth of the flume's) compacted the
        column by several per cent (docs/validation/water_swelling.md)."""
        p = self.particles
        if drained.size == 0:
            self.reused_ids = np.zeros(0, dtype=np.int64)
            return p
        dx = self.spacing
        x_from, x_to = self.return_zone
        columns = max(1, int((x_to - x_from) / dx))
        fluid = np.flatnonzero(p.kind == FLUID)
        new = {name: [] for name in Particles._fields}
        placed_in: dict[int, int] = {}  # a column given more than one stacks them
        for k in drained:
            slot = self.return_column % columns
            x0 = x_from + (slot + 0.5) * dx
            self.return_column += 1
            placed_in[slot] = placed_in.get(slot, 0) + 1
            column = fluid[np.abs(p.x[fluid] - x0) < dx]
            if column.size == 0:
                column = fluid[np.argsort(np.abs(p.x[fluid] - x0))[:1]]
            top = column[np.argmax(p.z[column])]
            z0 = p.z[top] + placed_in[slot] * dx
            values = dict(x=x0, z=z0, u=p.u[top], w=p.w[top], rho=p.rho[top], m=p.m[k])
            values.update(kind=FLUID, nx=0.0, nz=0.0)
            for name in Particles._fields:
                new[name].append(values[name])
            self.returned_volume += float(p.m[k] / p.rho[k])
        self.returned_particles += drained.size
        self.reused_ids = self.ids[drained].copy()
        placed = Particles(
            *(
                np.concatenate([getattr(p, name), np.asarray(new[name], getattr(p, name).dtype)])
                for name in Particles._fields
            )
        )
        self.ids = np.concatenate([self.ids, self.reused_ids])
        self.rest_x = np.concatenate([self.rest_x, placed.x[p.x.size :]])
        self.height = np.concatenate([self.height, placed.z[p.x.size :] - self.bed_z])
        return placed

    def _drain_basin(self) -> np.ndarray:
        """The particles that stay: fluid that has fallen into a draining basin is removed
        and its volume counted (the overtopping line keeps it counted as overtopped)."""
        p = self.particles
        x_from, z_below = self.drain_zone
        drained = (p.kind == FLUID) & (p.x > x_from) & (p.z < z_below)
        if drained.any():
            self.drained_volume += float(np.sum(p.m[drained] / p.rho[drained]))
            self.drained_particles += int(np.count_nonzero(drained))
        return np.flatnonzero(~drained)

    def _retire_lost(self) -> None:
        """Make every fluid particle outside the domain box ``RETIRED``: parked at rest below
        the box, beyond the reach of anything inside it, and no longer integrated.

        A particle that leaks through a wall would otherwise fall for ever, ever faster: the
        neighbour list, rebuilt whenever some particle has moved half its skin, was then rebuilt
        at every step (half of each step of a dx = 0.05 m Saville run that had lost one,
        docs/benchmarks/profile_2026-12-16_46bac0f.md).
        The overtopping line keeps counting a retired particle where it was when it left; the
        summary counts it as lost, as before.
        """
        p = self.particles
        x_min, x_max, z_min, _ = self.box
        lost = np.flatnonzero((p.kind == FLUID) & _outside(p, self.box))
        if lost.size:
            p.kind[lost] = RETIRED
            p.x[lost] = np.clip(np.nan_to_num(p.x[lost]), x_min, x_max)
            p.z[lost] = z_min - 2.0 * self.radius
            p.u[lost] = 0.0
            p.w[lost] = 0.0

    def select(self, order: np.ndarray) -> None:
        """Keep the particles ``order`` lists, in that order (every per-particle array)."""
        self.particles = Particles(*(a[order] for a in self.particles))
        self.ids, self.rest_x, self.height = self.ids[order], self.rest_x[order], self.height[order]
        self.rates = allocate_rates(order.size)
        self._refresh_derived()

    def state(self) -> dict[str, np.ndarray]:
        """Every per-particle array, for a checkpoint."""
        arrays = {f"particle_{name}": a.copy() for name, a in self.particles._asdict().items()}
        arrays.update(ids=self.ids.copy(), rest_x=self.rest_x.copy(), height=self.height.copy())
        arrays["drained"] = np.array(
            [
                self.drained_volume,
                self.drained_particles,
                self.returned_volume,
                self.returned_particles,
                self.return_column,
            ]
        )
        if self.before_step is not None:
            arrays["wavemaker"] = self.motion.state()
        return arrays

    def restore(self, arrays: dict[str, np.ndarray], steps: int, force_evaluations: int) -> None:
        """The state of a checkpoint (particles in the order they were saved in)."""
        fields = Particles._fields
        self.particles = Particles(*(np.ascontiguousarray(arrays[f"particle_{f}"]) for f in fields))
        self.ids, self.rest_x = arrays["ids"].copy(), arrays["rest_x"].copy()
        self.height = arrays["height"].copy()
        drained = arrays.get("drained", np.zeros(2))  # checkpoints before draining basins: none
        self.drained_volume, self.drained_particles = float(drained[0]), int(drained[1])
        if drained.size >= 5:  # checkpoints before the return: nothing returned
            self.returned_volume, self.returned_particles = float(drained[2]), int(drained[3])
            self.return_column = int(drained[4])
        if self.before_step is not None:
            self.motion.restore(arrays["wavemaker"])
        self.rates = allocate_rates(self.ids.size)
        self._refresh_derived()
        self.steps, self.force_evaluations = steps, force_evaluations

    @property
    def fresh(self) -> bool:
        """Whether the coming evaluation must depend on the present state alone: at the first
        step and wherever a checkpoint may be taken (right after a re-sort)."""
        return self.steps % REORDER_INTERVAL == 0

    def filter_density(self) -> None:
        """The case's density filter (Shepard or MLS) on the present state."""
        start, index = self.neighbour_list(self.particles)
        filter_density(
            self.density_filter[0], self.physics, self.particles, start, index, self.rates
        )
        self.rates_current = False

    def rates_and_timestep(self, t: float) -> float:
        """Rates at the current state and the stable step; applies the density filter when due.

        A one-evaluation scheme reuses the rates the previous step evaluated at its end state,
        except where they are stale (filtered densities, a re-sort) or a fresh evaluation is
        due: every REORDER_INTERVAL steps, as DualSPHysics's Verlet corrects every 40.
        """
        p = self.particles
        if self.density_filter and self.steps > 0 and self.steps % self.density_filter[1] == 0:
            self.filter_density()
        if self.scheme.evaluations == 2 or self.fresh or not self.rates_current:
            start, index = self.neighbour_list(p)
            self.rates = evaluate_rates(
                self.physics, p, start, index, self.rates, fresh=self.fresh,
                ghosts=self._ghost_list(p),
            )  # fmt: skip
            self.force_evaluations += 1
            self.rates_current = True
        r = self.rates
        return stable_timestep(
            self.physics.h, self.cfl, p.kind, r.ax, r.az, r.c, r.mu_max, self.evolves
        )

    def advance(self, t: float, dt: float) -> None:
        """One step from t to t + dt, the rates at t having been evaluated."""
        p, predicted, scheme = self.particles, self.half, self.scheme
        if self.before_step is not None:
            self.before_step(p, t, dt)
        rho0 = self.physics.eos.rho0
        scheme.predict(p, self.rates, dt, self.evolves, rho0, predicted)
        self._place_paddle(predicted, t + scheme.evaluated_at * dt)
        start, index = self.neighbour_list(predicted)
        self.rates = evaluate_rates(
            self.physics, predicted, start, index, self.rates, fresh=False,
            ghosts=self._ghost_list(predicted),
        )  # fmt: skip
        self.force_evaluations += 1
        scheme.finish(p, self.rates, dt, self.evolves, rho0, predicted)
        self._place_paddle(p, t + dt)
        # the leapfrog's rates were evaluated at the end state (its predicted velocities)
        self.rates_current = scheme.evaluations == 1
        self.steps += 1
        if self.steps % REORDER_INTERVAL == 0:
            self.reorder()


class Every:
    """A schedule: every ``interval`` seconds of simulated time. The k-th time is k * interval
    (no accumulated round-off), and steps are shortened to land on it exactly."""

    def __init__(self, interval: float):
        self.interval = interval
        self.count = 1

    @property
    def next(self) -> float:
        return self.count * self.interval

    def due(self, t: float) -> bool:
        """Whether t reached the next time; if so the schedule moves past t. A time within
        round-off of k * interval counts as reached: 3 * 0.1 is 0.30000000000000004, and a run
        of 0.3 s must still write its snapshot at 0.3 s."""
        reached = t + ROUND_OFF * self.interval
        if reached < self.next:
            return False
        while self.next <= reached:
            self.count += 1
        return True


@dataclass
class RunSummary:
    """What a run reports in ``summary.json``; ``exit_code`` is the CLI's exit status."""

    data: dict[str, Any]
    exit_code: int
    out_dir: Path
    model: Model | None = field(default=None, repr=False)


def make_model(setup: Setup) -> Model:
    numerics = setup.case.numerics
    treatment = numerics.density_treatment
    return Model(
        make_physics(setup),
        initial_particles(setup),
        domain_box(setup),
        paddle_motion(setup),
        cfl=numerics.cfl,
        integrator=numerics.integrator,
        density_filter=density_filter(treatment),
        bed_z=float(setup.profile.bed[0, 1]),
        drain_zone=setup.drain_zone,
        return_zone=setup.return_zone,
        spacing=setup.dx,
    )


def density_filter(treatment: Any) -> tuple[Any, int] | None:
    """The filter pass and its interval in steps of a periodic density re-initialisation."""
    if isinstance(treatment, ShepardFilter):
        return ShepardPass(), treatment.interval
    if isinstance(treatment, MLSFilter):
        return MLSPass(), treatment.interval
    return None


def paddle_motion(setup: Setup) -> Any:
    """The case's paddle motion; with active absorption a fresh absorbing piston (it has
    state, so each model gets its own)."""
    wavemaker = setup.case.wavemaker
    if getattr(wavemaker, "absorption", "none") != "active":
        return setup.motion
    waves = wave_numbers(setup.case, setup.profile)
    omega = 2.0 * math.pi / waves.period
    kernel = make_kernel(setup.case.numerics.kernel, setup.h)
    support = support_radius(kernel)
    gauge_offset = support + setup.dx  # the kernel then lies in the fluid alone
    gauge = WaveGauges(
        ["paddle"],
        [setup.profile.x_start],
        [setup.profile.bed_level_at(setup.profile.x_start)],
        setup.profile.wall_top,
        setup.profile.still_water_level,
        setup.dx,
        kernel,
        support,
    )
    return AbsorbingPiston(
        target=setup.motion,
        gain=omega * waves.stroke / waves.height,  # omega / (H/S)
        celerity=waves.wavelength / waves.period,
        gauge_offset=gauge_offset,
        face_x=setup.profile.x_start,
        measure=gauge.at,
        drift_time=ABSORPTION_DRIFT_PERIODS * wavemaker.period,
        offset_limit=absorption_offset_limit(setup),
        lag_time=gauge_lag_time(
            gauge_offset,
            waves.wavelength,
            omega,
            slow_filters_lead(AbsorbingPiston.MEAN_PERIODS, ABSORPTION_DRIFT_PERIODS),
        ),
    )


def gauge_lag_time(
    gauge_offset: float, wavelength: float, omega: float, lead: float = 0.0
) -> float:
    """The lag filter's time constant that delays the absorber's reading by the phase an
    incoming wave gains on its way from the gauge to the face, k s, and by ``lead``, what the
    slow filters put ahead (:func:`~sphflume.wavemaker.slow_filters_lead`); capped at 45
    degrees."""
    phase = min(2.0 * math.pi * gauge_offset / wavelength + lead, math.pi / 4)
    return math.tan(phase) / omega


# the drift correction's time scale, in wave periods. A step of about 4 cm in the level at
# the Saville paddle (the returned water's long wave) moved the offset by 0.54 m at most with
# the tracker over 2.5 periods and this drift (measured, configuration 1 at dx 0.1 m), where
# a tracker over 5 periods and a drift over 4 took it to the stroke's end (0.66 m)
ABSORPTION_DRIFT_PERIODS = 2


def warm_up(setup: Setup) -> float:
    """Compile (or load from cache) every kernel on a small copy of the scene; returns seconds.

    The rates pass's parallel driver is never compiled in the process that runs: where the
    cache lacks it, a child process compiles it (:func:`compile_in_child`) and this one loads
    it, so that a first run computes with the same code as its reruns
    (:func:`~sphflume.compile_cache.compiling_refused` says why).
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
    sphflume.compile_child``, the case on its standard input). If that fails, this process
    compiles them itself when it next calls them."""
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


def _outside(p: Particles, box: tuple[float, float, float, float]) -> np.ndarray:
    """Which particles are outside the box (x_min, x_max, z_min, z_max); NaN counts as out."""
    x_min, x_max, z_min, z_max = box
    return ~((p.x >= x_min) & (p.x <= x_max) & (p.z >= z_min) & (p.z <= z_max))


def _lost_particles(model: Model, box: tuple[float, float, float, float]) -> np.ndarray:
    """Ids of the fluid outside the domain: retired, or gone since the last re-sort."""
    p = model.particles
    return model.ids[((p.kind == FLUID) & _outside(p, box)) | (p.kind == RETIRED)]


def holds_run(out_dir: str | Path) -> bool:
    """Whether a folder already holds the outputs of a run."""
    folder = Path(out_dir)
    return any((folder / name).exists() for name in ("summary.json", "particles.pvd", CHECKPOINT))


_SIGHUP = getattr(signal, "SIGHUP", None)


class StopRequest:
    """SIGINT/SIGTERM/SIGHUP handling for the run: the first signal asks the loop to stop at the
    next checkpointable step (at most REORDER_INTERVAL steps later), a second one stops at once.

    SIGHUP (the terminal or ssh session went away) stops a run as SIGTERM does, unless the run
    was started to ignore it (``nohup``): then it stays ignored and the run goes on."""

    SIGNALS = tuple(
        getattr(signal, name) for name in ("SIGINT", "SIGTERM", "SIGHUP") if hasattr(signal, name)
    )

    def __init__(self) -> None:
        self.signum: int | None = None
        self._previous: dict[int, Any] = {}

    def __enter__(self) -> StopRequest:
        # handlers can only be installed from the main thread (not in a Dask worker thread)
        if threading.current_thread() is threading.main_thread():
            for signum in self.SIGNALS:
                if signum == _SIGHUP and signal.getsignal(signum) is signal.SIG_IGN:
                    continue  # nohup: the user asked for the run to outlive the terminal
                self._previous[signum] = signal.signal(signum, self._handle)
        return self

    def __exit__(self, *exc: object) -> None:
        for signum, handler in self._previous.items():
            signal.signal(signum, handler)

    def _handle(self, signum: int, frame: Any) -> None:
        if self.signum is not None:
            raise KeyboardInterrupt
        self.signum = signum


class Simulation:
    """One run of a built case: the model, its schedules, outputs and monitor."""

    def __init__(self, setup: Setup, out_dir: Path, overwrite: bool, resume: bool):
        self.setup, self.out_dir = setup, out_dir
        case = setup.case
        self.model = make_model(setup)
        self.box = domain_box(setup)
        self.monitor = make_monitor(setup, self.box, self.model.motion)
        output = case.output
        self.snapshot_times = Every(output.snapshot_interval)
        self.probe_times = Every(output.probe_interval)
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
        if resume:
            self._resume()
        else:
            self.snapshots = PvdCollection(out_dir, overwrite=overwrite)
            write_paraview_state(
                out_dir,
                case=case.case.name,
                version=__version__,
                box=self.box,
                h=setup.h,
                kernel=case.numerics.kernel,
                kinds=PARTICLE_KINDS,
            )
            self.fluid_mass0 = float(model.particles.m[model.particles.kind == FLUID].sum())
            self.monitor.record_start(model)
            self.sample()
            self.snapshot()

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
        for schedule in (self.snapshot_times, self.probe_times, self.checkpoint_times):
            schedule.due(self.t)
        self.snapshots = PvdCollection.resume(self.out_dir, after=self.t)
        self.recorder.resume(self.t, saved.recorder)
        self.monitor.restore(saved.monitor)

    def pressures(self) -> np.ndarray:
        model = self.model
        equation_of_state(model.physics, model.particles, model.rates)
        return model.rates.p

    def snapshot(self) -> None:
        p = self.model.particles
        # mass and h: what ParaView's SPH interpolators need besides the density
        smoothing = np.full(p.x.size, self.setup.h)
        self.snapshots.add(
            self.t,
            p.x,
            p.z,
            p.u,
            p.w,
            self.pressures(),
            p.rho,
            p.kind,
            {"mass": p.m, "smoothing_length": smoothing},
            extra_units={"mass": "kg/m", "smoothing_length": "m"},
        )
        self.recorder.flush()

    def sample(self) -> None:
        p = self.model.particles
        self.recorder.sample(self.t, self.model.ids, p.x, p.z, p.kind, p.m, p.rho, self.pressures())

    def checkpoint(self, name: str, wall_time: float) -> None:
        """The state now, with the series flushed so their files hold every row up to now."""
        self.recorder.flush()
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
        target = min(self.snapshot_times.next, self.probe_times.next, duration)
        dt = land_on(dt, t, target)
        model.advance(t, dt)
        if model.reused_ids.size:
            self.recorder.seaward_again(model.reused_ids)
            model.reused_ids = model.reused_ids[:0]
        self.t = t = target if target - (t + dt) < 1e-9 * dt else t + dt
        if self.monitor.due(model.steps):
            self.monitor.check(model, t)
        if self.probe_times.due(t):
            self.sample()
        if self.snapshot_times.due(t):
            self.snapshot()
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
        last = self.snapshots.entries[-1].time if self.snapshots.entries else -math.inf
        if self.t > last:
            self.snapshot()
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
    sim.recorder.flush()
    data = _summary(sim, status, message, wall_time, compile_time)
    data["threads"] = threads
    data["threads_used_last"] = governor.threads
    data["console_output_lost"] = getattr(console.file, "lost", None) if console else None
    data["stability"]["diagnosis"] = diagnosis
    write_json(out_dir / "summary.json", data)
    record_run(data, case.numerics.integrator)  # for validate's wall-time estimates
    if console is not None:
        _print_summary(console, data)
    return RunSummary(data, exit_code, out_dir, model)


def _drained(setup: Setup, model: Model) -> dict[str, Any]:
    """What a draining basin removed, and the fall of the still-water level it implies (the
    volume spread over the still-water surface seaward of the structure)."""
    if setup.drain_zone is None:
        return {}
    x_lo, x_hi = setup.profile.water_x_range
    block = {
        "drained_particles": model.drained_particles,
        "drained_volume_m2": model.drained_volume,
        "still_water_level_fall_m": (model.drained_volume - model.returned_volume) / (x_hi - x_lo),
    }
    if setup.return_zone is not None:
        block["returned_particles"] = model.returned_particles
        block["returned_volume_m2"] = model.returned_volume
    return block


def _fluid_extent(model: Model) -> dict[str, float | None]:
    """Where the fluid in the domain reaches at the end of the run: a dam break's surge
    front is x_max_m (the quantity of a resolution study, `sphflume study`)."""
    p = model.particles
    fluid = p.kind == FLUID
    if not fluid.any():
        return {"x_min_m": None, "x_max_m": None, "z_max_m": None}
    x, z = p.x[fluid], p.z[fluid]
    return {"x_min_m": float(x.min()), "x_max_m": float(x.max()), "z_max_m": float(z.max())}


def _progress_info(t: float, dt: float, steps: int, wall: float) -> str:
    return f"t={t:.3f} s  dt={dt:.2e} s  {steps / max(wall, 1e-9):.0f} steps/s"


def _summary(
    sim: Simulation, status: str, message: str, wall_time: float, compile_time: float
) -> dict[str, Any]:
    model, setup = sim.model, sim.setup
    t = sim.t
    total_wall = sim.wall_before + wall_time
    lost = _lost_particles(model, sim.box)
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
            **_drained(setup, model),
        },
        "fluid_extent": _fluid_extent(model),
        "stability": sim.monitor.summary(),
        "resume": {"resumes": sim.resumes, "resumed_from_s": sim.resumed_from},
        "snapshots": len(sim.snapshots.entries),
        "overtopping": sim.recorder.summary(),
        "wave_analysis": wave_analysis_block(setup, sim.recorder.gauge_series),
        "series": sim.recorder.series_block(),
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


def _print_summary(console: Console, data: dict[str, Any]) -> None:
    style = "green" if data["status"] == "completed" else "bold red"
    headline = f"[{style}]{data['status']}[/]"
    console.print(f"{headline}: {data['message']}" if data["message"] else headline)
    rate = data["particle_steps_per_s"] or 0.0
    console.print(
        f"{data['steps']:,} steps to t = {data['simulated_time_s']:.4g} s in "
        f"{data['wall_time_s']:.1f} s (+{data['compile_time_s']:.1f} s compile), "
        f"{rate / 1e6:.2f} M particle-steps/s; particles lost: "
        f"{data['balance']['particles_lost']}",
        highlight=False,
    )
    overtopping = data.get("overtopping")
    if overtopping:
        console.print(_overtopping_line(overtopping), highlight=False)
    for entry in data.get("wave_analysis") or ():
        console.print(wave_analysis_line(entry), highlight=False)


def _overtopping_line(block: dict[str, Any]) -> str:
    text = f"overtopped volume {block['volume_m2']:.4g} m^2/m"
    window = block.get("window")
    if block.get("q_star") is not None and window:
        span = f"t = {window['t_start_s']:.2f}-{window['t_end_s']:.2f} s"
        if "first_wave" in window:
            span = f"waves {window['first_wave']}-{window['last_wave']} ({span})"
        text += f"; Q* = {block['q_star']:.4g} over {span}"
        if block.get("pov") is not None:
            text += f", Pov = {block['pov']:.2f}"
    elif block.get("message"):
        text += f"; {block['message']}"
    if block.get("eurotop_2018_q_star") is not None:
        text += f"; EurOtop 2018: {block['eurotop_2018_q_star']:.3g}"
    if block.get("relative_error") is not None:
        text += f"; error against the reference: {block['relative_error']:+.1%}"
    return text
