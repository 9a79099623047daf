"""Case -> runtime objects: the one place where descriptive names meet kernel symbols.

Everything derived from a case (h, c0, B, particle mass, the paddle's motion law, the particle
layout) is computed here once, and every check that needs the geometry is made here, so that an
impossible case fails before any particle moves, with the key to change.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import numpy as np

from sphflume.case import limits, schema
from sphflume.case.io import CaseError, Problem
from sphflume.case.schema import (
    IRREGULAR_WAVEMAKERS,
    Case,
    DynamicWalls,
    ModifiedDynamicWalls,
    NoWavemaker,
    SeriesPistonWavemaker,
)
from sphflume.geometry.lattice import Lattice, build_lattice
from sphflume.geometry.profile import FlumeProfile, make_profile
from sphflume.wavemaker.paddle_setup import (
    absorption_room,
    case_motion,
    paddle_travel,
    room_note,
    sea_fact,
    sea_warnings,
)
from sphflume.physics import density as density_terms
from sphflume.physics import viscosity as viscosity_terms
from sphflume.physics import walls as wall_terms
from sphflume.physics.eos import make_tait_eos
from sphflume.wavemaker.sea_state import SpectrumPistonMotion, read_signal
from sphflume.sph.kernels import make_kernel
from sphflume.sph.rates import Particles, Physics
from sphflume.wavemaker.theory import piston_height_to_stroke, wavelength, wavenumber

MIN_PARTICLES_OVER_DEPTH = 4
MAX_PARTICLES = 10_000_000
"""More particles than a 2D flume run of this code can hold: a too fine dx or a too big flume."""
MAX_STEPS = 1_000_000_000
"""More time steps than any run can take: a too long duration or a too small time step."""


@dataclass(frozen=True)
class Setup:
    """A case turned into numbers and particles, ready for the solver.

    Symbols follow the physics: ``dx`` spacing, ``h`` smoothing length, ``c0`` reference sound
    speed, ``B`` Tait pressure constant, ``rho0`` reference density, ``g`` gravity, ``m`` particle
    mass per metre of width (rho0 dx^2).
    """

    case: Case
    source: str
    profile: FlumeProfile
    lattice: Lattice
    dx: float
    h: float
    c0: float
    B: float
    rho0: float
    gamma: float
    g: float
    m: float
    H_ref: float
    motion: Any
    overtopping_x: float | None
    drain_zone: tuple[float, float] | None  # (x beyond, z below) of a draining basin
    return_zone: tuple[float, float] | None = None  # (x from, x to) where drained water returns

    @property
    def dt_estimate(self) -> float:
        """Monaghan-Kos step of the fluid at rest: CFL min(sqrt(h/g), h/c0)."""
        return self.case.numerics.cfl * min(math.sqrt(self.h / self.g), self.h / self.c0)

    @property
    def steps_estimate(self) -> int:
        return math.ceil(self.case.run.duration / self.dt_estimate)

    def describe(self) -> dict[str, Any]:
        """The numbers `sphflume validate` reports."""
        counts = self.lattice.count
        x, z = self.lattice.x, self.lattice.z
        return {
            "case": self.case.case.name,
            "particles": counts,
            "domain": {
                "x_min": float(x.min()),
                "x_max": float(x.max()),
                "z_min": float(z.min()),
                "z_max": float(z.max()),
                "still_water_level": self.profile.still_water_level,
            },
            "particle_spacing": self.dx,
            "smoothing_length": self.h,
            "sound_speed": self.c0,
            "reference_depth": self.H_ref,
            "particle_mass": self.m,
            "dt_estimate": self.dt_estimate,
            "steps_estimate": self.steps_estimate,
            "duration": self.case.run.duration,
            "paddle_stroke": getattr(self.motion, "stroke", None),
            "overtopping_x": self.overtopping_x,
            "waves": self.wave_notes(),
        }

    def wave_notes(self) -> dict[str, list[str]] | None:
        """What the wave asked for at the paddle is (facts) and what may not be meant
        (warnings), for validate and the start of a run; None without a wavemaker."""
        waves = wave_numbers(self.case, self.profile)
        if waves is None:
            return None
        facts, warnings = limits.notes(waves)
        if isinstance(self.motion, SpectrumPistonMotion):
            facts.insert(0, sea_fact(self.case, self.motion))
            warnings += sea_warnings(self.case, self.motion)
        from sphflume.analysis.wave_analysis import array_warnings  # it imports build

        for analysis in self.case.wave_analysis:
            warnings += array_warnings(self, analysis)
        return {"facts": facts, "warnings": warnings}


def build_setup(case: Case, source: str = "<case>") -> Setup:
    """Derive the numbers and particles of a case; raise CaseError for impossible geometry."""
    profile = _profile_or_error(case, source)
    dx = case.numerics.particle_spacing
    h = case.numerics.smoothing_ratio * dx
    g = case.fluid.gravity
    H_ref = profile.max_water_depth()
    problems = _geometry_problems(case, profile, H_ref)
    if problems:
        raise CaseError(source, problems)
    motion = case_motion(case, profile)
    travel = paddle_travel(case, motion, profile, h)
    lattice = build_lattice(
        profile,
        dx,
        moving_paddle=not isinstance(case.wavemaker, NoWavemaker),
        paddle_travel=travel,
        wall_layers=_wall_layers(case, h, dx),
        wall_set_back=_wall_set_back(case, dx),
        # a wall whose density is the fluid's has no density of its own to stop water
        # squeezing through a gap in its corners
        fill_corners=isinstance(case.walls, ModifiedDynamicWalls),
    )
    if lattice.count["fluid"] == 0:
        raise CaseError(
            source,
            [
                Problem(
                    "flume.water_depth",
                    case.flume.water_depth,
                    "no fluid particle fits: the flume holds no water",
                )
            ],
        )
    c0 = case.fluid.sound_speed_coefficient * math.sqrt(g * H_ref)
    rho0 = case.fluid.density
    gamma = case.fluid.gamma
    return Setup(
        case=case,
        source=source,
        profile=profile,
        lattice=lattice,
        dx=dx,
        h=h,
        c0=c0,
        B=c0 * c0 * rho0 / gamma,
        rho0=rho0,
        gamma=gamma,
        g=g,
        m=rho0 * dx * dx,
        H_ref=H_ref,
        motion=motion,
        overtopping_x=_overtopping_x(case, profile),
        drain_zone=_drain_zone(case, profile, h),
        return_zone=_return_zone(case, profile, travel),
    )


def _profile_or_error(case: Case, source: str) -> FlumeProfile:
    try:
        return make_profile(case.flume)
    except ValueError as error:
        key = "flume.shape.toe_depth" if "toe_depth" in str(error) else "flume.shape"
        value = getattr(case.flume.shape, "toe_depth", None)
        raise CaseError(source, [Problem(key, value, str(error))]) from None


def _geometry_problems(case: Case, profile: FlumeProfile, H_ref: float) -> list[Problem]:
    problems: list[Problem] = []
    dx = case.numerics.particle_spacing
    x_lo, x_hi = profile.water_x_range
    if x_hi <= x_lo or H_ref <= 0.0:
        extent = case.flume.water_extent
        if extent is not None and not (
            extent[0] < extent[1] and extent[0] < profile.x_end and extent[1] > profile.x_start
        ):
            flume = f"{profile.x_start:.4g} .. {profile.x_end:.4g} m"
            allowed = f"no water: give [lo, hi], lo < hi, that overlaps the flume {flume}"
            problems.append(Problem("flume.water_extent", extent, allowed))
        else:  # the bed itself leaves no room: no length, or above still water at the paddle
            allowed = "no water: the flume has no length or its bed rises above still water at once"
            problems.append(Problem("flume.shape", case.flume.shape.model_dump(), allowed))
        return problems
    if H_ref / dx < MIN_PARTICLES_OVER_DEPTH:
        allowed = (
            f"at most {H_ref / MIN_PARTICLES_OVER_DEPTH:.4g} m so that the deepest water "
            f"({H_ref:.4g} m) holds {MIN_PARTICLES_OVER_DEPTH} particles"
        )
        problems.append(Problem("numerics.particle_spacing", dx, allowed))
    elif x_hi - x_lo < dx:
        allowed = f"at most {x_hi - x_lo:.4g} m so that a particle fits the water's length"
        problems.append(Problem("numerics.particle_spacing", dx, allowed))
    if profile.wall_top <= profile.still_water_level:
        problems.append(
            Problem(
                "flume.wall_height",
                case.flume.wall_height,
                "the walls must reach above still water",
            )
        )
    inside = f"inside the flume, {profile.x_start:.4g} < x < {profile.x_end:.4g} m"
    for i, gauge in enumerate(case.gauges):
        if not profile.x_start < gauge.x < profile.x_end:
            problems.append(Problem(f"gauges.{i}.x", gauge.x, inside))
    for i, probe in enumerate(case.pressure_probes):
        if not profile.x_start < probe.x < profile.x_end:
            problems.append(Problem(f"pressure_probes.{i}.x", probe.x, inside))
        if not profile.bed[:, 1].min() - dx <= probe.z <= profile.wall_top:
            problems.append(
                Problem(
                    f"pressure_probes.{i}.z",
                    probe.z,
                    f"between the lowest bed point and the wall top {profile.wall_top:.4g} m",
                )
            )
    if case.overtopping is not None:
        line = _overtopping_x(case, profile)
        if line is None:
            problems.append(
                Problem("overtopping.x", None, "required for a polyline flume (no crest is known)")
            )
        elif not profile.x_start < line < profile.x_end:
            problems.append(Problem("overtopping.x", line, inside))
        problems += _incident_array_problems(case)
    problems += _wave_analysis_problems(case)
    waves = _wave_problems(case, profile)
    if waves:  # the paddle motion of such a wave means nothing: no size checks on it
        return problems + waves
    return problems + _size_problems(case, profile, H_ref)


def _incident_array_problems(case: Case) -> list[Problem]:
    """The incident/reflected split needs the offshore gauge and others at other x."""
    names = case.overtopping.incident_gauges
    if not names:
        return []
    x = {gauge.name: gauge.x for gauge in case.gauges}
    key = "overtopping.incident_gauges"
    unknown = [name for name in names if name not in x]
    if unknown:
        return [Problem(key, names, f"names of gauges of the case ({sorted(x)}); not {unknown}")]
    if OFFSHORE_GAUGE not in x:
        return [Problem(key, names, f"needs a gauge named {OFFSHORE_GAUGE!r}, where it splits")]
    positions = {x[name] for name in names} | {x[OFFSHORE_GAUGE]}
    if len(positions) < 2 or len(positions) < len(set(names) | {OFFSHORE_GAUGE}):
        allowed = "gauges at distinct x, at least one besides the offshore gauge's"
        return [Problem(key, names, allowed)]
    return []


def _wave_analysis_problems(case: Case) -> list[Problem]:
    """Each analysis names gauges of the case, each once."""
    known = sorted(gauge.name for gauge in case.gauges)
    problems = []
    for k, analysis in enumerate(case.wave_analysis):
        key, names = f"wave_analysis.{k}.gauges", analysis.gauges
        unknown = [name for name in names if name not in known]
        if unknown:
            allowed = f"names of gauges of the case ({known}); not {unknown}"
            problems.append(Problem(key, names, allowed))
        elif len(set(names)) < len(names):
            problems.append(Problem(key, names, "each gauge once"))
    return problems


def incident_array(case: Case) -> tuple[str, ...]:
    """The gauges of the incident/reflected split, the offshore one first; () without one."""
    names = case.overtopping.incident_gauges if case.overtopping else []
    if not names:
        return ()
    return (OFFSHORE_GAUGE, *(name for name in names if name != OFFSHORE_GAUGE))


OFFSHORE_GAUGE = "offshore"


def wave_numbers(case: Case, profile: FlumeProfile) -> limits.WaveNumbers | None:
    """The regular wave the wavemaker is asked for, at the paddle (None without one)."""
    wavemaker = case.wavemaker
    if isinstance(wavemaker, NoWavemaker):
        return None
    depth = profile.water_depth_at(profile.x_start)
    period, g = wavemaker.period, case.fluid.gravity
    height_over_stroke = piston_height_to_stroke(wavenumber(period, depth, g), depth)
    stroke = getattr(wavemaker, "stroke", None)
    if wavemaker.wave_height is not None:
        height = wavemaker.wave_height
        if wavemaker.kind.startswith("piston"):  # a sea's: the peak's stroke
            stroke = height / height_over_stroke
    else:
        height = stroke * height_over_stroke
    order = getattr(wavemaker, "order", 1)
    irregular = isinstance(wavemaker, IRREGULAR_WAVEMAKERS)
    length = wavelength(period, depth, g)
    return limits.WaveNumbers(height, period, depth, length, stroke, order, irregular)


def _signal_problems(case: Case) -> list[Problem]:
    """A replayed signal's file must be readable, and hold a signal in its band."""
    sea = case.wavemaker
    if not isinstance(sea, SeriesPistonWavemaker):
        return []
    allowed = "a CSV file with a header line and (t, signal) columns, uniformly sampled"
    try:
        t, _ = read_signal(sea.file)
    except ValueError as error:
        return [Problem("wavemaker.file", sea.file, f"{allowed}: {error}")]
    if not 1.0 / (t[-1] - t[0]) < sea.frequency_range[1] / sea.peak_period:
        return [Problem("wavemaker.file", sea.file, f"{allowed}, longer than its peak period")]
    return []


def _height_key(wavemaker: Any) -> str:
    """The case key that sets the wave's size: what a refusal of its size names."""
    if isinstance(wavemaker, IRREGULAR_WAVEMAKERS):
        return "significant_wave_height"
    return "stroke" if getattr(wavemaker, "stroke", None) is not None else "wave_height"


def _wave_problems(case: Case, profile: FlumeProfile) -> list[Problem]:
    """A wave higher than the water is deep, or beyond the breaking limit, is refused."""
    signal = _signal_problems(case)
    if signal:
        return signal
    try:
        waves = wave_numbers(case, profile)
    except (ValueError, RuntimeError, ArithmeticError):
        return []  # a period the motion cannot be computed for: _size_problems names it
    if waves is None:
        return []
    wavemaker = case.wavemaker
    key = _height_key(wavemaker)
    given = getattr(wavemaker, key)
    implied = "" if key != "stroke" else f" (the stroke makes H = {waves.height:.4g} m)"
    problems = [
        Problem(f"wavemaker.{key}", given, f"H{implied} must be {reason}")
        for reason in limits.refusals(waves)
    ]
    order_reason = limits.order_refusal(waves)
    if order_reason:
        problems.append(Problem("wavemaker.order", waves.order, order_reason))
    return problems


def _size_problems(case: Case, profile: FlumeProfile, H_ref: float) -> list[Problem]:
    """The paddle motion must be computable and fit the flume; particles and steps be bounded.

    Comparisons are written ``not value <= limit`` so that an overflow to inf or nan fails too.
    """
    problems: list[Problem] = []
    dx = case.numerics.particle_spacing
    h = case.numerics.smoothing_ratio * dx
    travel = 0.0
    wavemaker = case.wavemaker
    if not isinstance(wavemaker, NoWavemaker):
        try:
            travel = paddle_travel(case, case_motion(case, profile), profile, h)
        except (ValueError, RuntimeError, ArithmeticError) as error:
            allowed = f"a period for which the paddle motion can be computed ({error})"
            problems.append(Problem("wavemaker.period", wavemaker.period, allowed))
        length = profile.x_end - profile.x_start
        flat = _flat_length(profile)
        if travel - 2.0 * h < length and not travel - h < flat:
            key = _height_key(wavemaker)
            allowed = (
                f"smaller: the paddle would move {travel - 2.0 * h:.4g} m forward, into the "
                f"bed slope that starts {flat:.4g} m from it (allow h = {h:.3g} m of clearance)"
                f"{room_note(case)}"
            )
            problems.append(Problem(f"wavemaker.{key}", getattr(wavemaker, key), allowed))
        if not travel - 2.0 * h < length:
            key = _height_key(wavemaker)
            allowed = (
                f"smaller: the paddle would move {travel - 2.0 * h:.4g} m, "
                f"more than the flume length {length:.4g} m"
            )
            problems.append(Problem(f"wavemaker.{key}", getattr(wavemaker, key), allowed))
            travel = 0.0
    x_lo, x_hi = profile.water_x_range
    z_lo = float(profile.bed[:, 1].min())
    fluid = ((x_hi - x_lo) / dx + 2.0) * ((profile.still_water_level - z_lo) / dx + 2.0)
    segments = np.diff(profile.bed, axis=0)
    outline = float(np.hypot(segments[:, 0], segments[:, 1]).sum())
    outline += 2.0 * max(0.0, profile.wall_top - z_lo) + travel
    estimate = fluid + outline / dx * _wall_layers(case, h, dx)
    if not estimate <= MAX_PARTICLES:
        allowed = (
            f"at least about {dx * math.sqrt(estimate / MAX_PARTICLES):.3g} m: this flume "
            f"would take about {estimate:.3g} particles, the most is {MAX_PARTICLES:,}"
        )
        problems.append(Problem("numerics.particle_spacing", dx, allowed))
        return problems
    g = case.fluid.gravity
    c0 = case.fluid.sound_speed_coefficient * math.sqrt(g * H_ref)
    if not c0 < math.inf:
        problems.append(Problem("fluid.gravity", g, "smaller: the sound speed overflows"))
        return problems
    dt = case.numerics.cfl * min(math.sqrt(h / g), h / c0 if c0 > 0.0 else math.inf)
    steps = case.run.duration / dt if dt > 0.0 else math.inf
    if not steps <= MAX_STEPS:
        allowed = (
            f"at most {MAX_STEPS * dt:.4g} s: with the estimated time step {dt:.3g} s this run "
            f"would take {steps:.3g} steps, the most is {MAX_STEPS:,} (or raise numerics.cfl)"
        )
        problems.append(Problem("run.duration", case.run.duration, allowed))
    return problems


def _flat_length(profile: FlumeProfile) -> float:
    """Length of the level bed in front of the paddle (up to the first change of level)."""
    x, z = profile.bed[:, 0], profile.bed[:, 1]
    rises = np.flatnonzero(z != z[0])
    end = x[rises[0] - 1] if rises.size else x[-1]
    return float(end - x[0])


def _drain_zone(case: Case, profile: FlumeProfile, h: float) -> tuple[float, float] | None:
    """Where a draining basin removes water: landward of the crest's back edge and more than
    the kernel support 2h below the crest, out of reach of the water on the crest."""
    shape = case.flume.shape
    if not getattr(shape, "basin_drains", False):
        return None
    crest_z = profile.still_water_level + shape.crest_freeboard
    return profile.crest_x + shape.crest_width, crest_z - 2.0 * h


def _return_zone(case: Case, profile: FlumeProfile, travel: float) -> tuple[float, float] | None:
    """Where drained water is put back: the surface from beyond the paddle's reach
    (``travel``, :func:`paddle_travel`) and a quarter of the zone out, over a wavelength (at
    most half the seaward water), away from the breaking and overtopping at the structure."""
    if not getattr(case.flume.shape, "basin_returns", False):
        return None
    x_lo, x_hi = profile.water_x_range
    reach = 0.5 * (x_hi - x_lo)
    waves = wave_numbers(case, profile)
    if waves is not None:
        reach = min(reach, waves.wavelength)
    # a quarter out, where the absorbing paddle's gauge does not see each placed particle as
    # an incoming wave
    x_from = profile.x_start + max(travel, 0.25 * reach)
    return x_from, max(x_from + case.numerics.particle_spacing, profile.x_start + reach)


def _overtopping_x(case: Case, profile: FlumeProfile) -> float | None:
    if case.overtopping is None:
        return None
    return case.overtopping.x if case.overtopping.x is not None else profile.crest_x


def absorption_offset_limit(setup: Setup) -> float:
    """The largest offset of an absorbing paddle from its target motion [m] (0 without
    absorption): its room times the target excursion."""
    return absorption_room(setup.case) * setup.motion.excursion


def _wall_set_back(case: Case, dx: float) -> float:
    """Dynamic wall particles sit dx/2 behind the solid surface, so the lattice runs on
    unbroken through the wall (fluid-wall spacing = fluid-fluid spacing) and a fluid at rest
    starts in equilibrium. Repulsive wall particles sit on the surface (SPHysics)."""
    return 0.5 * dx if isinstance(case.walls, WALL_PARTICLE_LAYERS) else 0.0


# the wall models of layers of wall particles taking part in the fluid's sums
WALL_PARTICLE_LAYERS = (DynamicWalls, ModifiedDynamicWalls)


def _wall_layers(case: Case, h: float, dx: float) -> int:
    walls = case.walls
    if isinstance(walls, WALL_PARTICLE_LAYERS):
        return walls.layers or math.ceil(2.0 * h / dx - 1e-9)
    return 1


def make_physics(setup: Setup) -> Physics:
    """The scene's terms: each option of the case becomes the NamedTuple whose type selects it."""
    case, h = setup.case, setup.h
    eta2 = 0.01 * h * h
    viscosity_case = case.viscosity
    viscosity: Any = viscosity_terms.NoViscosity()
    turbulence: Any = viscosity_terms.NoTurbulence()
    if isinstance(viscosity_case, schema.ArtificialViscosity):
        viscosity = viscosity_terms.ArtificialViscosity(viscosity_case.alpha, h, eta2)
    elif isinstance(viscosity_case, schema.LaminarViscosity | schema.LaminarSPSViscosity):
        viscosity = viscosity_terms.LaminarViscosity(case.fluid.kinematic_viscosity, eta2)
    if isinstance(viscosity_case, schema.LaminarSPSViscosity):
        turbulence = viscosity_terms.SPSTurbulence(
            viscosity_case.smagorinsky_constant, viscosity_case.isotropic_constant, setup.dx
        )
    if isinstance(case.walls, DynamicWalls):
        # a dry wall's way back to rho0 takes a sound crossing of the kernel support, 2h / c0:
        # at most a tenth of it per step (dt <= CFL h / c0, CFL <= 0.2 here: stable, no overshoot)
        walls: Any = wall_terms.DynamicWalls(rho0=setup.rho0, dry_rate=setup.c0 / (2.0 * h))
    elif isinstance(case.walls, ModifiedDynamicWalls):
        walls = wall_terms.ModifiedDynamicWalls(rho0=setup.rho0)
    else:
        walls = wall_terms.RepulsiveWalls(
            A=0.01 * setup.c0**2 / h,
            h=h,
            db=setup.dx,
            c0=setup.c0,
            still_water_level=setup.profile.still_water_level,
            h0=setup.H_ref,
        )
    treatment = case.numerics.density_treatment
    diffusion: Any = density_terms.NoDensityDiffusion()
    if isinstance(treatment, schema.DeltaSPH):
        diffusion = density_terms.DeltaSPH(
            treatment.delta, h, setup.c0, setup.rho0 * setup.g / setup.c0**2
        )
    return Physics(
        kernel=make_kernel(case.numerics.kernel, h),
        eos=make_tait_eos(setup.rho0, setup.c0, setup.gamma),
        viscosity=viscosity,
        turbulence=turbulence,
        walls=walls,
        diffusion=diffusion,
        h=h,
        eta2=eta2,
        gx=0.0,
        gz=-setup.g,
    )


def initial_particles(setup: Setup) -> Particles:
    """Particles at rest with the hydrostatic density of their depth below still water."""
    lattice = setup.lattice
    depth = np.maximum(setup.profile.still_water_level - lattice.z, 0.0)
    rho = setup.rho0 * (1.0 + setup.rho0 * setup.g * depth / setup.B) ** (1.0 / setup.gamma)
    n = lattice.x.size
    # modified dynamic walls keep, where the normal is, the way to their ghost node
    mirrors = isinstance(setup.case.walls, ModifiedDynamicWalls)
    return Particles(
        x=lattice.x.copy(),
        z=lattice.z.copy(),
        u=np.zeros(n),
        w=np.zeros(n),
        rho=rho,
        m=np.full(n, setup.m),
        kind=lattice.kind.copy(),
        nx=(lattice.mirror_x if mirrors else lattice.normal_x).copy(),
        nz=(lattice.mirror_z if mirrors else lattice.normal_z).copy(),
    )


def domain_box(setup: Setup) -> tuple[float, float, float, float]:
    """(x_min, x_max, z_min, z_max) that fluid particles must stay in: the walls' extent plus
    2h, and above the wall top by the deepest water depth (room for splash)."""
    x, z = setup.lattice.x, setup.lattice.z
    margin = 2.0 * setup.h
    return (
        float(x.min() - margin),
        float(x.max() + margin),
        float(z.min() - margin),
        float(setup.profile.wall_top + setup.H_ref + margin),
    )
