"""The stability monitor: stops a run that has left the range where its results mean anything.

Every ``stability.check_interval`` steps the monitor looks at the particles (outside the jitted
hot loop, in NumPy); the time step is checked every step. A failed check raises
:class:`Unstable` carrying a :class:`Diagnosis`: which check, when, where (the worst particles'
ids and positions) and what to change in the case. Only the checks a scene needs are composed at
set-up: the energy check only in a closed tank (no wavemaker), the paddle-face check only with a
paddle.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from sphflume.case.wavemakers import NoWavemaker
from sphflume.geometry.lattice import FLUID, PADDLE, RETIRED, WALL

KIND_NAMES = {FLUID: "fluid", WALL: "wall", PADDLE: "paddle", RETIRED: "retired"}

WORST_SHOWN = 5  # particles named in a diagnosis


@dataclass(frozen=True)
class Diagnosis:
    """Why a run was stopped."""

    check: str
    t: float
    step: int
    detail: str
    advice: str
    ids: tuple[int, ...] = ()
    positions: tuple[tuple[float, float], ...] = ()
    kinds: tuple[str, ...] = ()  # fluid, wall, paddle or retired, for each particle named

    @property
    def message(self) -> str:
        where = ""
        if self.ids:
            places = ", ".join(
                f"#{i} ({kind}) at ({x:.4g}, {z:.4g}) m"
                for i, (x, z), kind in zip(self.ids, self.positions, self.kinds, strict=True)
            )
            where = f"; particles {places}"
        return (
            f"{self.check} at t = {self.t:.6g} s (step {self.step:,}): {self.detail}{where}. "
            f"Try: {self.advice}"
        )

    def as_dict(self) -> dict[str, Any]:
        return {
            "check": self.check,
            "t_s": self.t,
            "step": self.step,
            "detail": self.detail,
            "advice": self.advice,
            "particle_ids": list(self.ids),
            "particle_positions_m": [list(p) for p in self.positions],
            "particle_kinds": list(self.kinds),
        }


class Unstable(RuntimeError):
    """The run left the range where its results mean anything."""

    def __init__(self, diagnosis: Diagnosis):
        super().__init__(diagnosis.message)
        self.diagnosis = diagnosis


@dataclass
class Scene:
    """What the checks need to know about the case, fixed at set-up."""

    box: tuple[float, float, float, float]
    bed_levels: Callable[[np.ndarray], np.ndarray]
    x_start: float
    x_end: float
    bed_z: float
    dx: float
    rho0: float
    g: float
    depth: float
    motion: Any
    closed: bool
    cfl: float
    sound_speed_coefficient: float
    gamma: float
    density_treatment: str  # "delta_sph", "shepard", "mls" or "none"
    viscosity: Any  # the case's [viscosity] section


@dataclass
class Monitor:
    """Runs the case's checks and keeps the extremes seen, for the summary."""

    scene: Scene
    settings: Any  # the case's [stability] section
    dt_floor: float
    checks: list[Callable[[Monitor, Any, float], None]] = field(default_factory=list)
    energy0: float | None = None
    largest_density_error: float = 0.0
    largest_density_error_at: tuple[float, int, float, float] | None = None  # t, id, x, z
    largest_energy_growth: float = 0.0
    checks_run: int = 0
    step: int = 0

    def check_timestep(self, dt: float, t: float, step: int) -> None:
        if not math.isfinite(dt) or dt <= 0.0:
            self._fail(
                "non-finite time step",
                t,
                step,
                f"the time step became {dt!r} (the rates are not finite)",
                self._advice_smaller_step(),
            )
        if dt < self.dt_floor:
            self._fail(
                "time step collapse",
                t,
                step,
                f"the time step fell to {dt:.3g} s, below the floor {self.dt_floor:.3g} s "
                f"(stability.timestep_floor = {self.settings.timestep_floor:g} of the estimate)",
                self._advice_smaller_step() + "; look for particles pressed into a wall",
            )

    def due(self, step: int) -> bool:
        return step % self.settings.check_interval == 0

    def check(self, model: Any, t: float) -> None:
        """Run every check on the model's current state; raises Unstable on the first failure."""
        self.step = model.steps
        self.checks_run += 1
        for check in self.checks:
            check(self, model, t)

    def record_start(self, model: Any) -> None:
        if self.scene.closed:
            self.energy0 = fluid_energy(model.particles, self.scene.g)

    def check_start(self, model: Any) -> None:
        """The initial state, before the first step: water at rest whose density is already
        beyond the limit (a sound speed too low for the depth) fails here, as what it is."""
        scene = self.scene
        p = model.particles
        error = _density_error(p, scene.rho0)
        limit = self.settings.density_error_limit
        if float(error.max(initial=0.0)) <= limit:
            return
        coefficient = scene.sound_speed_coefficient
        compression = (1.0 + scene.gamma / coefficient**2) ** (1.0 / scene.gamma) - 1.0
        self._worst(
            model,
            np.where(p.kind == FLUID, error, -np.inf),
            0.0,
            "initial density beyond the limit",
            f"the particles at rest already have |rho/rho0 - 1| up to {float(error.max()):.3g}, "
            f"beyond stability.density_error_limit = {limit:g}: with c0 = {coefficient:g} "
            f"sqrt(g H) the hydrostatic pressure compresses the water at the deepest bed by "
            f"(1 + gamma / {coefficient:g}^2)^(1/gamma) - 1 = {compression:.3g}",
            f"a larger fluid.sound_speed_coefficient (now {coefficient:g}; 10, the usual "
            "choice, keeps the compression near 1 %)",
        )

    def state(self) -> dict[str, float]:
        """What a checkpoint keeps: the reference energy and the extremes seen so far."""
        return {
            "energy0": math.nan if self.energy0 is None else self.energy0,
            "largest_density_error": self.largest_density_error,
            "largest_energy_growth": self.largest_energy_growth,
            "checks_run": self.checks_run,
            "largest_density_error_at": np.array(self.largest_density_error_at or [np.nan] * 4),
        }

    def restore(self, state: dict[str, float]) -> None:
        energy0 = float(state["energy0"])
        self.energy0 = None if math.isnan(energy0) else energy0
        self.largest_density_error = float(state["largest_density_error"])
        self.largest_energy_growth = float(state["largest_energy_growth"])
        self.checks_run = int(state["checks_run"])
        at = state["largest_density_error_at"]
        self.largest_density_error_at = (
            None if np.isnan(at[0]) else (float(at[0]), int(at[1]), float(at[2]), float(at[3]))
        )

    def summary(self) -> dict[str, Any]:
        return {
            "checks_run": self.checks_run,
            "largest_density_error": self.largest_density_error,
            "largest_density_error_at": _where(self.largest_density_error_at),
            "largest_energy_growth": self.largest_energy_growth if self.scene.closed else None,
        }

    def _fail(self, check, t, step, detail, advice) -> None:
        raise Unstable(Diagnosis(check, t, step, detail, advice))

    def _advice_smaller_step(self) -> str:
        return (
            f"a smaller numerics.cfl (now {self.scene.cfl:g}) or a finer "
            f"numerics.particle_spacing (now {self.scene.dx:g} m)"
        )

    def _worst(self, model: Any, badness: np.ndarray, t: float, check: str, detail, advice):
        order = np.argsort(-badness)[:WORST_SHOWN]
        p = model.particles
        kinds = tuple(KIND_NAMES.get(int(k), str(int(k))) for k in p.kind[order])
        positions = tuple((float(a), float(b)) for a, b in zip(p.x[order], p.z[order], strict=True))
        ids = tuple(int(i) for i in model.ids[order])
        raise Unstable(Diagnosis(check, t, model.steps, detail, advice, ids, positions, kinds))

    def _advice_density(self) -> str:
        """What may hold the density down, among what the case does not do already."""
        scene = self.scene
        advice = [
            f"a larger fluid.sound_speed_coefficient (now {scene.sound_speed_coefficient:g}) "
            "so the fluid is stiffer",
            f"a smaller numerics.cfl (now {scene.cfl:g})",
        ]
        if scene.density_treatment == "none":
            advice.append("a density treatment (numerics.density_treatment)")
        elif scene.density_treatment in ("shepard", "mls"):
            advice.append('delta-SPH (numerics.density_treatment = {kind = "delta_sph"})')
        return ", ".join(advice[:-1]) + ", or " + advice[-1]

    def _advice_viscosity(self) -> str:
        """More damping, said in the terms of the case's own viscosity."""
        viscosity = self.scene.viscosity
        if viscosity.kind == "artificial":
            return f"a larger viscosity.alpha (now {viscosity.alpha:g})"
        if viscosity.kind == "none":
            return "viscosity (viscosity.kind)"
        return 'artificial viscosity (viscosity = {kind = "artificial", alpha = 0.01})'

    def _too_many(self, count: int, fluid_count: int) -> bool:
        return count > self.settings.lost_fraction_limit * fluid_count


def _where(at: tuple[float, int, float, float] | None) -> dict[str, Any] | None:
    if at is None:
        return None
    t, particle, x, z = at
    return {"t_s": t, "particle_id": particle, "position_m": [x, z]}


def fluid_energy(particles: Any, g: float) -> float:
    """Kinetic plus potential energy of the fluid (J per metre of width)."""
    fluid = particles.kind == FLUID
    m = particles.m[fluid]
    speed2 = particles.u[fluid] ** 2 + particles.w[fluid] ** 2
    return float(np.sum(m * (0.5 * speed2 + g * particles.z[fluid])))


def _non_finite(monitor: Monitor, model: Any, t: float) -> None:
    p = model.particles
    bad = np.zeros(p.x.size, dtype=bool)
    for values in (p.x, p.z, p.u, p.w, p.rho):
        bad |= ~np.isfinite(values)
    if bad.any():
        monitor._worst(
            model,
            bad.astype(float),
            t,
            "non-finite values",
            f"{np.count_nonzero(bad)} particles have NaN or infinite position, velocity or density",
            monitor._advice_smaller_step(),
        )


def _density_error(particles: Any, rho0: float) -> np.ndarray:
    return np.abs(particles.rho / rho0 - 1.0)


def _density(monitor: Monitor, model: Any, t: float) -> None:
    p = model.particles
    error = _density_error(p, monitor.scene.rho0)
    worst = int(np.argmax(error))
    largest = float(error[worst])
    if largest > monitor.largest_density_error:
        monitor.largest_density_error = largest
        monitor.largest_density_error_at = (
            t,
            int(model.ids[worst]),
            float(p.x[worst]),
            float(p.z[worst]),
        )
    limit = monitor.settings.density_error_limit
    if largest > limit:
        monitor._worst(
            model,
            error,
            t,
            "density blow-up",
            f"|rho/rho0 - 1| reached {largest:.3g}, beyond stability.density_error_limit = "
            f"{limit:g} ({np.count_nonzero(error > limit)} particles)",
            monitor._advice_density(),
        )


def _left_domain(monitor: Monitor, model: Any, t: float) -> None:
    p = model.particles
    x_min, x_max, z_min, z_max = monitor.scene.box
    fluid = (p.kind == FLUID) | (p.kind == RETIRED)  # the retired are parked outside
    outside = fluid & ((p.x < x_min) | (p.x > x_max) | (p.z < z_min) | (p.z > z_max))
    if monitor._too_many(np.count_nonzero(outside), np.count_nonzero(fluid)):
        monitor._worst(
            model,
            np.where(outside, 1.0 + np.hypot(p.u, p.w), 0.0),
            t,
            "particles left the domain",
            f"{np.count_nonzero(outside)} fluid particles are outside x = {x_min:.4g}..{x_max:.4g}"
            f" m, z = {z_min:.4g}..{z_max:.4g} m (stability.lost_fraction_limit = "
            f"{monitor.settings.lost_fraction_limit:g} of the fluid)",
            monitor._advice_smaller_step()
            + f", or {monitor._advice_viscosity()} to damp ejections",
        )


def _entered_solid(monitor: Monitor, model: Any, t: float) -> None:
    """Fluid more than dx behind a solid surface (bed, end wall, or the paddle's face)."""
    p, scene = model.particles, monitor.scene
    fluid = p.kind == FLUID
    depth_in = scene.bed_levels(p.x) - p.z
    depth_in = np.maximum(depth_in, p.x - scene.x_end)
    height = np.clip(p.z - scene.bed_z, 0.0, None)
    face = scene.x_start + np.asarray(scene.motion.displacement(t, height))
    depth_in = np.maximum(depth_in, face - p.x)
    inside = fluid & (depth_in > scene.dx)
    if monitor._too_many(np.count_nonzero(inside), np.count_nonzero(fluid)):
        monitor._worst(
            model,
            np.where(inside, depth_in, -np.inf),
            t,
            "fluid entered a solid",
            f"{np.count_nonzero(inside)} fluid particles are more than dx = {scene.dx:g} m "
            f"inside the bed, the end wall or behind the paddle (up to {depth_in.max():.3g} m)",
            'dynamic walls (walls.kind = "dynamic"), '
            + monitor._advice_smaller_step()
            + ", or a larger fluid.sound_speed_coefficient",
        )


def _energy_growth(monitor: Monitor, model: Any, t: float) -> None:
    scene = monitor.scene
    fluid = model.particles.kind == FLUID
    scale = float(model.particles.m[fluid].sum()) * scene.g * scene.depth
    growth = (fluid_energy(model.particles, scene.g) - monitor.energy0) / scale
    monitor.largest_energy_growth = max(monitor.largest_energy_growth, growth)
    limit = monitor.settings.energy_growth_limit
    if growth > limit:
        p = model.particles
        monitor._worst(
            model,
            np.where(fluid, p.u**2 + p.w**2, -np.inf),
            t,
            "energy growth in a closed tank",
            f"the fluid's kinetic + potential energy grew by {growth:.3g} M g D (limit "
            f"stability.energy_growth_limit = {limit:g}); the fastest particles are named",
            monitor._advice_smaller_step() + f", or {monitor._advice_viscosity()}",
        )


def make_monitor(setup: Any, box: tuple[float, float, float, float], motion: Any = None) -> Monitor:
    """The monitor with the checks this case needs; ``motion`` is the paddle's as the model
    moves it (default: the case's)."""
    case = setup.case
    scene = Scene(
        box=box,
        bed_levels=setup.profile.bed_levels,
        x_start=setup.profile.x_start,
        x_end=setup.profile.x_end,
        bed_z=float(setup.profile.bed[0, 1]),
        dx=setup.dx,
        rho0=case.fluid.density,
        g=setup.g,
        depth=setup.H_ref,
        motion=setup.motion if motion is None else motion,
        closed=isinstance(case.wavemaker, NoWavemaker),
        cfl=case.numerics.cfl,
        sound_speed_coefficient=case.fluid.sound_speed_coefficient,
        gamma=case.fluid.gamma,
        density_treatment=case.numerics.density_treatment.kind,
        viscosity=case.viscosity,
    )
    checks = [_non_finite, _density, _left_domain, _entered_solid]
    if scene.closed:
        checks.append(_energy_growth)
    settings = case.stability
    return Monitor(scene, settings, settings.timestep_floor * setup.dt_estimate, checks)
