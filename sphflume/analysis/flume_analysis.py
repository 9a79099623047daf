"""What a wave flume run shows beyond its mean discharge: wave heights along the flume, where
and how high each wave breaks, how high it runs up the structure, and how far the fluid keeps
from the walls; with the empirical laws they are judged against.

References
----------
Weggel, J. R. (1972). Maximum breaker height. J. Waterways, Harbors and Coastal Eng. Div., ASCE
98(WW4), 529-548 (Shore Protection Manual 1984, eqs 2-92 to 2-94; Coastal Engineering Manual
II-4, Figure II-4-2).
Hunt, I. A. (1959). Design of seawalls and breakwaters. J. Waterways and Harbors Div., ASCE
85(WW3), 123-152; dimensionless form R/H = xi (Battjes 1974; Coastal Engineering Manual II-4,
eq. II-4-26), for breaking waves on smooth impermeable slopes (xi below about 2-3).
"""

from __future__ import annotations

import math

import numpy as np

from sphflume.probes.overtopping import gauge_wave_heights

FLUID = 0


def period_heights(t: np.ndarray, eta: np.ndarray, period: float, periods: range) -> list[float]:
    """max - min of eta in each window [k T, (k + 1) T) for k in ``periods`` (NaN: dry)."""
    heights = []
    for k in periods:
        inside = (t >= k * period) & (t < (k + 1) * period) & np.isfinite(eta)
        heights.append(float(np.ptp(eta[inside])) if inside.any() else math.nan)
    return heights


def wave_heights(t: np.ndarray, eta: np.ndarray, wave_height: float, period: float) -> list[float]:
    """Height (max - min of eta) of each wave passing a gauge, wave n running from its start
    to the next one's (starts as the overtopping window counts them, at any gauge), the last
    however little of it was sampled."""
    return gauge_wave_heights(t, eta, wave_height, period, partial_last=True)


def weggel_breaker_depth(height: float, period: float, slope: float, g: float = 9.81) -> float:
    """Weggel's (1972) depth at breaking of a wave of breaker height Hb on a plane slope m:
    Hb/db = b - a Hb/(g T^2), a = 43.8 (1 - exp(-19 m)), b = 1.56 / (1 + exp(-19.5 m))."""
    a = 43.8 * (1.0 - math.exp(-19.0 * slope))
    b = 1.56 / (1.0 + math.exp(-19.5 * slope))
    return height / (b - a * height / (g * period * period))


def surf_similarity(height: float, period: float, slope: float, g: float = 9.81) -> float:
    """Iribarren number xi = tan(alpha) / sqrt(H / L0), L0 = g T^2 / (2 pi)."""
    deep_wavelength = g * period * period / (2.0 * math.pi)
    return slope / math.sqrt(height / deep_wavelength)


def hunt_runup(height: float, period: float, slope: float, g: float = 9.81) -> float:
    """Hunt's (1959) run-up of regular waves on a smooth impermeable slope: R = H xi."""
    return height * surf_similarity(height, period, slope, g)


def distance_along(
    x: np.ndarray, z: np.ndarray, a: tuple[float, float], b: tuple[float, float]
) -> tuple[np.ndarray, np.ndarray]:
    """Position along the segment a-b (0 at a, its length at b) and distance to its left
    (the side the fluid is on for a bed traversed seawards to landwards) of each point."""
    ex, ez = b[0] - a[0], b[1] - a[1]
    length = math.hypot(ex, ez)
    tx, tz = ex / length, ez / length
    rx, rz = x - a[0], z - a[1]
    return rx * tx + rz * tz, rz * tx - rx * tz


def runup_level(
    x: np.ndarray,
    z: np.ndarray,
    kind: np.ndarray,
    face: tuple[tuple[float, float], tuple[float, float]],
    dx: float,
) -> float:
    """Highest point (z) of the water on a structure face: the highest fluid particle within
    3 dx of the face (the particle-scale film that a wetted slope holds) that has two fluid
    neighbours within 1.5 dx (a lone droplet does not wet the slope). NaN when the face is dry."""
    fluid = kind == FLUID
    along, across = distance_along(x[fluid], z[fluid], *face)
    length = math.dist(*face)
    on_face = (along >= 0.0) & (along <= length) & (across >= -dx) & (across <= 3.0 * dx)
    if not on_face.any():
        return math.nan
    fx, fz = x[fluid][on_face], z[fluid][on_face]
    all_x, all_z = x[fluid], z[fluid]
    best = math.nan
    for k in np.argsort(-fz):
        near = np.count_nonzero((all_x - fx[k]) ** 2 + (all_z - fz[k]) ** 2 < (1.5 * dx) ** 2)
        if near >= 3:  # itself and two neighbours
            best = float(fz[k])
            break
    return best


def wall_gap(
    x: np.ndarray,
    z: np.ndarray,
    kind: np.ndarray,
    segment: tuple[tuple[float, float], tuple[float, float]],
    dx: float,
) -> float:
    """The fluid-wall gap over a straight wall (its nominal line from ``segment[0]`` to
    ``segment[1]``, fluid on the left): in bins of 2 dx along it (away from its ends by 2 dx),
    the distance of the nearest fluid particle to the line, less the dx/2 a particle's own
    volume reaches; the median over the bins that hold fluid within 4 dx. 0 means the fluid
    touches the wall as the initial lattice does; NaN where no fluid is near it."""
    fluid = kind == FLUID
    along, across = distance_along(x[fluid], z[fluid], *segment)
    length = math.dist(*segment)
    near = (along > 2.0 * dx) & (along < length - 2.0 * dx) & (across > -dx) & (across < 4.0 * dx)
    if not near.any():
        return math.nan
    bins = np.floor(along[near] / (2.0 * dx)).astype(np.int64)
    nearest = [float(across[near][bins == b].min()) for b in np.unique(bins)]
    return float(np.median(nearest)) - 0.5 * dx


def overturning_x(
    x: np.ndarray,
    z: np.ndarray,
    kind: np.ndarray,
    x_range: tuple[float, float],
    dx: float,
    still_water: float,
) -> float:
    """Most seaward x where the water overturns: a column of width 2 dx holding, above the
    still-water level, fluid over an air gap of more than 3 dx (a plunging jet, the moment a
    wave breaks), the upper part at least three particles (not a droplet). The disordered
    particles of the water body leave no such gaps in a column that wide. NaN where none."""
    width = 2.0 * dx
    fluid = (kind == FLUID) & (x >= x_range[0]) & (x < x_range[1])
    columns = np.floor((x[fluid] - x_range[0]) / width).astype(np.int64)
    heights = z[fluid]
    order = np.lexsort((heights, columns))
    columns, heights = columns[order], heights[order]
    for column in np.unique(columns):
        zs = heights[columns == column]
        for jump in np.flatnonzero(np.diff(zs) > 3.0 * dx):
            if zs[jump + 1] > still_water and zs.size - (jump + 1) >= 3:
                return x_range[0] + (column + 0.5) * width
    return math.nan


def breaking_events(
    times: list[float], xs: list[float], period: float
) -> list[tuple[float, float]]:
    """(t, x) where each wave breaks, from the overturning x of a series of snapshots: an
    event starts at the first snapshot that overturns after T/2 without any; its x is the most
    seaward overturning of its first T/4 (the jet lands further on)."""
    events: list[tuple[float, float]] = []
    last_seen = -math.inf
    for t, x in zip(times, xs, strict=True):
        if not math.isfinite(x):
            continue
        if t - last_seen > 0.5 * period:
            events.append((t, x))
        elif events and t - events[-1][0] < 0.25 * period and x < events[-1][1]:
            events[-1] = (events[-1][0], x)
        last_seen = t
    return events
