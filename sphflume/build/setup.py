"""Case -> Setup: the numbers derived from a case (h, c0, B, particle mass, the paddle's motion
law, the particle layout), computed once, after every check that needs the geometry, so that
an impossible case fails before any particle moves, with the key to change.

The build package is the one place where descriptive names meet kernel symbols: checks (the
problems of a case), waves (its wave in numbers), layout (where things lie in the flume),
scene (physics, particles, box), paddle (the paddle motion, with absorption) and model (all of
it assembled into a Model).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

from sphflume.build.checks import geometry_problems
from sphflume.build.layout import drain_zone, overtopping_x, return_zone, wall_layers, wall_set_back
from sphflume.build.waves import array_warnings, wave_numbers
from sphflume.case import limits
from sphflume.case.io import CaseError, Problem
from sphflume.case.schema import Case, ModifiedDynamicWalls
from sphflume.case.wavemakers import NoWavemaker
from sphflume.geometry.lattice import Lattice, build_lattice
from sphflume.geometry.profile import FlumeProfile, make_profile
from sphflume.wavemaker.paddle_setup import (
    absorption_room,
    case_motion,
    paddle_travel,
    sea_fact,
    sea_warnings,
)
from sphflume.wavemaker.sea_state import SpectrumPistonMotion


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
        for analysis in self.case.wave_analysis:
            warnings += array_warnings(self.case, self.profile, analysis)
        return {"facts": facts, "warnings": warnings}


def build_setup(case: Case, source: str = "<case>") -> Setup:
    """Derive the numbers and particles of a case; raise CaseError for impossible geometry."""
    profile = _profile_or_error(case, source)
    dx = case.numerics.particle_spacing
    h = case.numerics.smoothing_ratio * dx
    g = case.fluid.gravity
    H_ref = profile.max_water_depth()
    problems = geometry_problems(case, profile, H_ref)
    if problems:
        raise CaseError(source, problems)
    motion = case_motion(case, profile)
    travel = paddle_travel(case, motion, profile, h)
    lattice = build_lattice(
        profile,
        dx,
        moving_paddle=not isinstance(case.wavemaker, NoWavemaker),
        paddle_travel=travel,
        wall_layers=wall_layers(case, h, dx),
        wall_set_back=wall_set_back(case, dx),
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
        overtopping_x=overtopping_x(case, profile),
        drain_zone=drain_zone(case, profile, h),
        return_zone=return_zone(case, profile, travel),
    )


def _profile_or_error(case: Case, source: str) -> FlumeProfile:
    try:
        return make_profile(case.flume)
    except ValueError as error:
        key = "flume.shape.toe_depth" if "toe_depth" in str(error) else "flume.shape"
        value = getattr(case.flume.shape, "toe_depth", None)
        raise CaseError(source, [Problem(key, value, str(error))]) from None


def absorption_offset_limit(setup: Setup) -> float:
    """The largest offset of an absorbing paddle from its target motion [m] (0 without
    absorption): its room times the target excursion."""
    return absorption_room(setup.case) * setup.motion.excursion
