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
    # min_a sqrt(h/|F_a|) = sqrt(h/max_a |F_a|) and min_a h/(c_a + mu_a) = h/max_a (c_a + mu_a)
    # exactly (correctly rounded monotone operations): two max reductions, no root or division
    # per particle
    acc2_max = 0.0
    speed_max = 0.0
    for i in range(kind.size):
        if kind[i] == FLUID:
            acc2_max = max(acc2_max, ax[i] * ax[i] + az[i] * az[i])
        if evolves[i]:
            speed_max = max(speed_max, c[i] + mu_max[i])
    dt_f = math.sqrt(h / math.sqrt(acc2_max)) if acc2_max > 0.0 else np.inf
    dt_cv = h / speed_max if speed_max > 0.0 else np.inf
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
