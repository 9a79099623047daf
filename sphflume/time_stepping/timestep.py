"""The Monaghan & Kos (1999) variable timestep and the clock that lands on scheduled times."""

from __future__ import annotations

import math

import numpy as np
from numba import njit

FLUID = 0


@njit(cache=True)
def stable_timestep(h: float, cfl: float, kind, ax, az, c, mu_max, evolves) -> float:
    """dt = CFL min(dt_f, dt_cv), dt_f = min_a sqrt(h/|F_a|), dt_cv = min_a h/(c_a + mu_max_a).

    F_a includes gravity and c_a is the local sound speed (as the SPHysics code does). ``evolves``
    marks the particles whose density is integrated (fluid, and dynamic walls).
    """
    dt_f = np.inf
    dt_cv = np.inf
    for i in range(kind.size):
        if kind[i] == FLUID:
            acc = math.sqrt(ax[i] * ax[i] + az[i] * az[i])
            if acc > 0.0:
                dt_f = min(dt_f, math.sqrt(h / acc))
        if evolves[i]:
            dt_cv = min(dt_cv, h / (c[i] + mu_max[i]))
    return cfl * min(dt_f, dt_cv)


def land_on(dt: float, t: float, t_next: float) -> float:
    """Shorten dt to hit t_next exactly; split a remainder below 2 dt into two equal steps
    so that no step becomes vanishingly small."""
    remaining = t_next - t
    if remaining <= dt:
        return remaining
    if remaining < 2.0 * dt:
        return 0.5 * remaining
    return dt
