"""Tait equation of state of weakly-compressible water."""

from __future__ import annotations

import math
from typing import NamedTuple

from numba import njit


class TaitEOS(NamedTuple):
    """P = B [(rho/rho0)^gamma - 1], B = c0^2 rho0 / gamma (Monaghan 1994; Batchelor 1974)."""

    rho0: float
    B: float
    gamma: float
    c0: float


def make_tait_eos(rho0: float, c0: float, gamma: float = 7.0) -> TaitEOS:
    return TaitEOS(rho0=rho0, B=c0 * c0 * rho0 / gamma, gamma=gamma, c0=c0)


@njit(cache=True)
def pressure(eos: TaitEOS, rho: float) -> float:
    """Tait pressure (Pa) of density rho (kg/m^3)."""
    return eos.B * ((rho / eos.rho0) ** eos.gamma - 1.0)


@njit(cache=True)
def sound_speed(eos: TaitEOS, rho: float) -> float:
    """Local sound speed c = sqrt(dP/drho) = c0 (rho/rho0)^((gamma-1)/2) (m/s)."""
    return eos.c0 * (rho / eos.rho0) ** (0.5 * (eos.gamma - 1.0))


@njit(cache=True)
def _ratio_power(gamma: float, ratio: float) -> float:
    """ratio^gamma; by square-and-multiply when gamma is a whole number up to 16 (7 for water):
    four products instead of a pow() call, which costs more than the rest of the EOS pass."""
    n = int(gamma)
    if n != gamma or n < 1 or n > 16:
        return ratio**gamma
    result = 1.0
    base = ratio
    while n > 0:
        if n & 1:
            result *= base
        base *= base
        n >>= 1
    return result


@njit(cache=True)
def pressure_and_sound_speed(eos: TaitEOS, rho: float) -> tuple[float, float]:
    """Tait pressure (Pa) and local sound speed (m/s) of density rho, with one power:
    c^2 = dP/drho = c0^2 (rho/rho0)^gamma / (rho/rho0). The same numbers as :func:`pressure`
    and :func:`sound_speed` to rounding."""
    ratio = rho / eos.rho0
    power = _ratio_power(eos.gamma, ratio)
    return eos.B * (power - 1.0), eos.c0 * math.sqrt(power / ratio)


@njit(cache=True)
def density_for_pressure(eos: TaitEOS, p: float) -> float:
    """Inverse of the EOS: rho0 (1 + P/B)^(1/gamma), e.g. for a hydrostatic start."""
    return eos.rho0 * (1.0 + p / eos.B) ** (1.0 / eos.gamma)
