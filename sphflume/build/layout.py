"""Where things lie in a case's flume: the flat bed's length, the overtopping line, a draining basin
and where its water returns, and the layers of wall particles.
"""

from __future__ import annotations

import math

import numpy as np

from sphflume.build.waves import wave_numbers
from sphflume.case.schema import (
    Case,
    DynamicWalls,
    ModifiedDynamicWalls,
)
from sphflume.geometry.profile import FlumeProfile


def flat_length(profile: FlumeProfile) -> float:
    """Length of the level bed in front of the paddle (up to the first change of level)."""
    x, z = profile.bed[:, 0], profile.bed[:, 1]
    rises = np.flatnonzero(z != z[0])
    end = x[rises[0] - 1] if rises.size else x[-1]
    return float(end - x[0])


def drain_zone(case: Case, profile: FlumeProfile, h: float) -> tuple[float, float] | None:
    """Where a draining basin removes water: landward of the crest's back edge and more than
    the kernel support 2h below the crest, out of reach of the water on the crest."""
    shape = case.flume.shape
    if not getattr(shape, "basin_drains", False):
        return None
    crest_z = profile.still_water_level + shape.crest_freeboard
    return profile.crest_x + shape.crest_width, crest_z - 2.0 * h


def return_zone(case: Case, profile: FlumeProfile, travel: float) -> tuple[float, float] | None:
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


def overtopping_x(case: Case, profile: FlumeProfile) -> float | None:
    if case.overtopping is None:
        return None
    return case.overtopping.x if case.overtopping.x is not None else profile.crest_x


def wall_set_back(case: Case, dx: float) -> float:
    """Dynamic wall particles sit dx/2 behind the solid surface, so the lattice runs on
    unbroken through the wall (fluid-wall spacing = fluid-fluid spacing) and a fluid at rest
    starts in equilibrium. Repulsive wall particles sit on the surface (SPHysics)."""
    return 0.5 * dx if isinstance(case.walls, WALL_PARTICLE_LAYERS) else 0.0


# the wall models of layers of wall particles taking part in the fluid's sums
WALL_PARTICLE_LAYERS = (DynamicWalls, ModifiedDynamicWalls)


def wall_layers(case: Case, h: float, dx: float) -> int:
    walls = case.walls
    if isinstance(walls, WALL_PARTICLE_LAYERS):
        return walls.layers or math.ceil(2.0 * h / dx - 1e-9)
    return 1
