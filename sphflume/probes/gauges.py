"""Wave gauges and pressure probes, sampled while the run goes at exact times.

A gauge reads the free-surface elevation eta(t) at x: the highest z where the SPH fluid fraction
phi(x, z) = sum_b (m_b / rho_b) W(|r - r_b|) crosses 0.5 along the vertical (DESIGN section 2).
A pressure probe reads the Shepard-interpolated pressure of the fluid near a point.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from sphflume.sph.kernels import kernel_value

FLUID = 0
#: A probe point sees "water" when the fluid fraction there is at least this much.
WET_FRACTION = 0.5
# A probe on a wall has at most half its kernel in the fluid, less the fluid-wall gap (about
# dx/2 with dynamic walls): the fluid fraction of a submerged wall point is 0.3-0.5, so the
# free-surface level 0.5 would call it dry. A dry point reads 0; a point just above the free
# surface that passes this lower threshold reads the near-zero surface pressure.
PROBE_WET_FRACTION = 0.1


@njit(cache=True)
def fluid_fraction_column(kernel, x0, zs, x, z, volume, support) -> np.ndarray:
    """phi(x0, z_k) = sum_b V_b W(|(x0, z_k) - r_b|) for each height z_k of a vertical line of
    evenly spaced heights ``zs``, the kernel being zero beyond ``support``.

    Each particle adds to the heights within its support only (about a tenth of a flume's
    column): the absorbing paddle reads this column at every step. Each phi_k still sums its
    particles in their given order, so the result is that of the sum over every particle and
    height to the bit (the terms left out are exact zeros)."""
    phi = np.zeros(zs.size)
    if zs.size == 0:
        return phi
    spacing = zs[1] - zs[0] if zs.size > 1 else 1.0
    for b in range(x.size):
        dx = x0 - x[b]
        lowest, highest = 0, zs.size
        if math.isfinite(z[b]):  # a NaN position reaches every height, as it would
            # one height more either side than the support: zs need not be exactly arithmetic
            reach_below = (z[b] - support - zs[0]) / spacing
            reach_above = (z[b] + support - zs[0]) / spacing
            lowest = max(0, min(zs.size, int(math.floor(reach_below)) - 1))
            highest = max(0, min(zs.size, int(math.ceil(reach_above)) + 2))
        for k in range(lowest, highest):
            dz = zs[k] - z[b]
            phi[k] += volume[b] * kernel_value(kernel, math.sqrt(dx * dx + dz * dz))
    return phi


@njit(cache=True)
def shepard_at(kernel, x0, z0, x, z, volume, values) -> tuple[float, float]:
    """(sum_b V_b f_b W, sum_b V_b W) at the point (x0, z0)."""
    weighted = 0.0
    weight = 0.0
    for b in range(x.size):
        dx = x0 - x[b]
        dz = z0 - z[b]
        w = volume[b] * kernel_value(kernel, math.sqrt(dx * dx + dz * dz))
        weighted += w * values[b]
        weight += w
    return weighted, weight


def highest_crossing(phi: np.ndarray, zs: np.ndarray, level: float = WET_FRACTION) -> float:
    """The highest z where phi falls through ``level`` (linear between samples); NaN if dry."""
    wet = np.flatnonzero(phi >= level)
    if wet.size == 0:
        return math.nan
    k = int(wet[-1])
    if k + 1 >= zs.size:
        return float(zs[k])
    fraction = (phi[k] - level) / (phi[k] - phi[k + 1])
    return float(zs[k] + fraction * (zs[k + 1] - zs[k]))


class WaveGauges:
    """Free-surface elevation eta = z_surface - still-water level at each gauge's x (m).

    A dry gauge (no water above the bed) reads NaN.
    """

    def __init__(
        self,
        names,
        xs,
        bed_levels,
        top: float,
        still_water_level: float,
        dx: float,
        kernel,
        support: float,
    ):
        self.names = list(names)
        self.kernel = kernel
        self.support = support
        self.still_water_level = still_water_level
        self.columns = [np.arange(bed, top + 0.25 * dx, 0.25 * dx) for bed in bed_levels]
        self.xs = [float(x) for x in xs]

    def sample(self, x, z, volume, kind) -> list[float]:
        fluid = kind == FLUID
        return [
            self.elevation(x0, zs, x, z, volume, fluid)
            for x0, zs in zip(self.xs, self.columns, strict=True)
        ]

    def elevation(self, x0: float, zs: np.ndarray, x, z, volume, fluid) -> float:
        """eta at x0 on the column of heights zs (NaN where dry)."""
        near = fluid & (np.abs(x - x0) < self.support)
        return self._eta(x0, zs, x[near], z[near], volume[near])

    def _eta(self, x0: float, zs: np.ndarray, x, z, volume) -> float:
        phi = fluid_fraction_column(self.kernel, x0, zs, x, z, volume, self.support)
        return highest_crossing(phi, zs) - self.still_water_level

    def at(self, particles, x0: float) -> float:
        """eta at any x0 over the first gauge's bed (a gauge that moves, e.g. with the
        paddle face over a flat bed)."""
        p = particles
        # the few particles near x0 first: this is read at every step of an absorbing paddle
        near = np.flatnonzero((np.abs(p.x - x0) < self.support) & (p.kind == FLUID))
        return self._eta(x0, self.columns[0], p.x[near], p.z[near], p.m[near] / p.rho[near])


class PressureProbes:
    """Shepard-interpolated fluid pressure at points (Pa); 0 (atmospheric) where the fluid
    fraction at the point is below PROBE_WET_FRACTION (a point on a wall is wet at 0.3)."""

    def __init__(self, names, points, kernel, support: float):
        self.names = list(names)
        self.points = [(float(px), float(pz)) for px, pz in points]
        self.kernel = kernel
        self.support = support

    def sample(self, x, z, volume, kind, pressure) -> list[float]:
        readings = []
        fluid = kind == FLUID
        for x0, z0 in self.points:
            near = fluid & (np.abs(x - x0) < self.support) & (np.abs(z - z0) < self.support)
            weighted, weight = shepard_at(
                self.kernel, x0, z0, x[near], z[near], volume[near], pressure[near]
            )
            readings.append(weighted / weight if weight >= PROBE_WET_FRACTION else 0.0)
        return readings
