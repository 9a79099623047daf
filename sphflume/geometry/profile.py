"""Flume profiles: the bed and structure as a polyline from the paddle to the end wall."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from sphflume.case.schema import BeachStructureShape, Flume, PolylineShape


@dataclass(frozen=True)
class FlumeProfile:
    """The solid outline of a flume and its still water.

    Attributes
    ----------
    bed : (n, 2) array
        Bed and structure points (x, z) from the paddle's rest position to the foot of the end wall.
    still_water_level : float
        z of the still-water surface (m).
    wall_top : float
        z of the top of the paddle and end walls (m).
    water_x_range : (float, float)
        x interval that is filled with water below still water (m).
    crest_x : float or None
        x of the seaward edge of the structure crest, where overtopping is counted (m).
    """

    bed: np.ndarray
    still_water_level: float
    wall_top: float
    water_x_range: tuple[float, float]
    crest_x: float | None = None

    @property
    def x_start(self) -> float:
        return float(self.bed[0, 0])

    @property
    def x_end(self) -> float:
        return float(self.bed[-1, 0])

    def water_depth_at(self, x: float) -> float:
        """Still-water depth above the bed at x (0 where the bed is above still water)."""
        return max(0.0, self.still_water_level - self.bed_level_at(x))

    def bed_level_at(self, x: float) -> float:
        """Highest solid z at x (a vertical step takes its upper value)."""
        return float(self.bed_levels(np.array([x]))[0])

    def bed_levels(self, x: np.ndarray) -> np.ndarray:
        """Highest solid z at each x; beyond the ends the end points' levels."""
        xs, zs = self.bed[:, 0], self.bed[:, 1]
        level = np.full(np.shape(x), -np.inf)
        level[x <= xs[0]] = zs[0]
        level[x >= xs[-1]] = np.maximum(level[x >= xs[-1]], zs[-1])
        for x0, x1, z0, z1 in zip(xs[:-1], xs[1:], zs[:-1], zs[1:], strict=True):
            on = (x >= x0) & (x <= x1)
            if x1 == x0:
                level[on] = np.maximum(level[on], max(z0, z1))
            else:
                level[on] = np.maximum(level[on], z0 + (z1 - z0) * (x[on] - x0) / (x1 - x0))
        return level

    def max_water_depth(self) -> float:
        x0, x1 = self.water_x_range
        levels = [self.bed_level_at(x) for x in self.bed[:, 0] if x0 <= x <= x1]
        levels += [self.bed_level_at(x0), self.bed_level_at(x1)]
        return self.still_water_level - min(levels)


def beach_structure_points(
    shape: BeachStructureShape, water_depth: float
) -> tuple[np.ndarray, float]:
    """Bed points of flat bed + 1:m beach + structure slope + crest + basin, and the crest edge x.

    The beach rises from z = 0 to the toe (still-water depth ``toe_depth``), the structure from
    the toe to the crest at ``crest_freeboard`` above still water; the basin floor lies
    ``basin_depth`` below the crest.
    """
    toe_z = water_depth - shape.toe_depth
    if toe_z < 0.0:
        raise ValueError(f"toe_depth must be at most the water depth {water_depth:.4g} m")
    x_beach = shape.flat_length
    x_toe = x_beach + toe_z / shape.beach_slope
    crest_z = water_depth + shape.crest_freeboard
    x_crest = x_toe + (crest_z - toe_z) / shape.structure_slope
    x_back = x_crest + shape.crest_width
    basin_z = crest_z - shape.basin_depth
    x_end = x_back + shape.basin_length
    points = [
        (0.0, 0.0),
        (x_beach, 0.0),
        (x_toe, toe_z),
        (x_crest, crest_z),
        (x_back, crest_z),
        (x_back, basin_z),
        (x_end, basin_z),
    ]
    return np.array(points, dtype=float), x_crest


def make_profile(flume: Flume) -> FlumeProfile:
    """Build the profile of a flume section of a case."""
    shape = flume.shape
    crest_x: float | None = None
    if isinstance(shape, BeachStructureShape):
        bed, crest_x = beach_structure_points(shape, flume.water_depth)
    elif isinstance(shape, PolylineShape):
        bed = np.array(shape.points, dtype=float)
    else:  # pragma: no cover - the schema admits no other shape
        raise TypeError(f"unknown flume shape {shape!r}")
    bed = _drop_repeated_points(bed)
    still_water_level = float(bed[0, 1] + flume.water_depth)
    wall_top = _wall_top(flume, bed, still_water_level)
    water_x_range = _water_x_range(flume, bed, still_water_level)
    return FlumeProfile(bed, still_water_level, wall_top, water_x_range, crest_x)


def _drop_repeated_points(bed: np.ndarray) -> np.ndarray:
    keep = np.ones(len(bed), dtype=bool)
    keep[1:] = np.any(np.diff(bed, axis=0) != 0.0, axis=1)
    return bed[keep]


def _wall_top(flume: Flume, bed: np.ndarray, still_water_level: float) -> float:
    if flume.wall_height is not None:
        return float(bed[0, 1] + flume.wall_height)
    return float(max(bed[:, 1].max(), still_water_level) + 0.5 * flume.water_depth)


def _water_x_range(flume: Flume, bed: np.ndarray, still_water_level: float) -> tuple[float, float]:
    """From the paddle to where the bed first reaches still water (or the end wall)."""
    x_wet_end = float(bed[-1, 0])
    for (x0, z0), (x1, z1) in zip(bed[:-1], bed[1:], strict=True):
        if z1 >= still_water_level > z0 or z0 >= still_water_level:
            if z0 >= still_water_level:
                x_wet_end = float(x0)
            else:
                x_wet_end = float(x0 + (x1 - x0) * (still_water_level - z0) / (z1 - z0))
            break
    x_range = (float(bed[0, 0]), x_wet_end)
    if flume.water_extent is not None:
        lo, hi = flume.water_extent
        x_range = (max(x_range[0], lo), min(x_range[1], hi))
    return x_range
