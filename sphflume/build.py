"""Case -> runtime objects: the one place where descriptive names meet kernel symbols.

Everything derived from a case (h, c0, B, particle mass, the paddle's motion law, the particle
layout) is computed here once, and every check that needs the geometry is made here, so that an
impossible case fails before any particle moves, with the key to change.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

from sphflume.case.io import CaseError, Problem
from sphflume.case.schema import Case, DynamicWalls, NoWavemaker
from sphflume.geometry.lattice import Lattice, build_lattice
from sphflume.geometry.profile import FlumeProfile, make_profile
from sphflume.wavemaker import FlexiblePistonMotion, NoMotion, make_motion

MIN_PARTICLES_OVER_DEPTH = 4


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
        }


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
    motion = _motion(case, profile)
    lattice = build_lattice(
        profile,
        dx,
        moving_paddle=not isinstance(case.wavemaker, NoWavemaker),
        paddle_travel=_paddle_travel(motion, profile, h),
        wall_layers=_wall_layers(case, h, dx),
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
        value = case.flume.water_extent or case.flume.water_depth
        key = "flume.water_extent" if case.flume.water_extent else "flume.water_depth"
        problems.append(Problem(key, value, "no water: the water region is empty"))
        return problems
    if H_ref / dx < MIN_PARTICLES_OVER_DEPTH:
        allowed = (
            f"at most {H_ref / MIN_PARTICLES_OVER_DEPTH:.4g} m so that the deepest water "
            f"({H_ref:.4g} m) holds {MIN_PARTICLES_OVER_DEPTH} particles"
        )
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
    return problems


def _overtopping_x(case: Case, profile: FlumeProfile) -> float | None:
    if case.overtopping is None:
        return None
    return case.overtopping.x if case.overtopping.x is not None else profile.crest_x


def _motion(case: Case, profile: FlumeProfile) -> Any:
    wavemaker = case.wavemaker
    if isinstance(wavemaker, NoWavemaker):
        return NoMotion()
    depth = profile.water_depth_at(profile.x_start)
    return make_motion(
        wavemaker.kind,
        stroke=getattr(wavemaker, "stroke", None),
        wave_height=wavemaker.wave_height,
        period=wavemaker.period,
        depth=depth,
        ramp_time=wavemaker.ramp_periods * wavemaker.period,
    )


def _paddle_travel(motion: Any, profile: FlumeProfile, h: float) -> float:
    """How far behind its rest position the bed must extend: the largest excursion plus 2h."""
    if isinstance(motion, NoMotion):
        return 0.0
    depth = profile.water_depth_at(profile.x_start)
    if isinstance(motion, FlexiblePistonMotion):
        excursion = float(motion.amplitude(depth))
    else:
        excursion = 0.5 * motion.stroke
    return excursion + 2.0 * h


def _wall_layers(case: Case, h: float, dx: float) -> int:
    walls = case.walls
    if isinstance(walls, DynamicWalls):
        return walls.layers or math.ceil(2.0 * h / dx)
    return 1
