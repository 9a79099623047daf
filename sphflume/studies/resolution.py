"""A resolution study's judgement: Richardson extrapolation of a quantity to dx -> 0, each
resolution's error, the spacing that brings the change below a target, and what it costs.

A quantity computed at spacings dx_1 > dx_2 > dx_3 is modelled as Q(dx) = Q_0 + C dx^p.
Three resolutions give the observed order p from

    (Q_1 - Q_2) / (Q_2 - Q_3) = (dx_1^p - dx_2^p) / (dx_2^p - dx_3^p),

which holds for any ratio of spacings, and then Q_0 = Q_3 - (Q_2 - Q_3) dx_3^p / (dx_2^p - dx_3^p)
(Roache 1998, ch. 5, generalised to unequal ratios). An order outside ORDER_RANGE, a
non-monotone series or only two resolutions fall back to an assumed order with the finest two,
and say so. The cost of a finer run is extrapolated from the runs' own wall times,
wall ~ dx^-s, s fitted in log-log (in 2D about 3: dx^-2 particles, dx^-1 steps).
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

# The observed order from three resolutions is trusted in this range; outside it (or with two
# resolutions, or non-monotone results) the extrapolation assumes an order.
ORDER_RANGE = (0.5, 4.0)
# wall time ~ dx^-COST_EXPONENT where the runs do not give their own (2D: particles x steps)
COST_EXPONENT = 3.0
COST_EXPONENT_RANGE = (1.0, 5.0)


@dataclass(frozen=True)
class Extrapolation:
    """Richardson's estimate of the dx -> 0 value: Q(dx) = value + C dx^order."""

    value: float | None
    order: float | None
    observed: bool
    note: str


def richardson(
    dx: Sequence[float],
    q: Sequence[float | None],
    assumed_order: float = 1.0,
    positive: bool = True,
) -> Extrapolation:
    """Extrapolate to dx -> 0 from the finest three (or two) resolutions.

    ``positive``: the quantity cannot be negative or zero (a discharge, a height), so an
    extrapolation to such a value says the resolutions are not in range, and is not used.
    """
    pairs = sorted(
        ((d, v) for d, v in zip(dx, q, strict=True) if v is not None and math.isfinite(v)),
        reverse=True,
    )
    if len(pairs) < 2:
        return Extrapolation(None, None, False, "fewer than two resolutions")
    note = ""
    if len(pairs) >= 3:
        (h1, q1), (h2, q2), (h3, q3) = pairs[-3:]
        order, why_not = observed_order(h1, h2, h3, q1, q2, q3)
        if order is not None:
            value = q3 - (q2 - q3) * h3**order / (h2**order - h3**order)
            return Extrapolation(value, order, True, "observed order, finest three")
        note = "no observed order in [{:g}, {:g}] ({}); ".format(*ORDER_RANGE, why_not)
    (h2, q2), (h3, q3) = pairs[-2:]
    p = assumed_order
    value = q3 - (q2 - q3) * h3**p / (h2**p - h3**p)
    note += f"assumed order {p:g}, finest two"
    if positive and value <= 0.0:
        return Extrapolation(None, p, False, note + f" gave {value:.2g}: not usable")
    return Extrapolation(value, p, False, note)


def observed_order(h1, h2, h3, q1, q2, q3) -> tuple[float | None, str]:
    """The order p of Q(dx) = value + C dx^p through three resolutions h1 > h2 > h3, or None
    and why not."""
    if q2 == q3 or (q1 - q2) / (q2 - q3) <= 0.0:
        return None, "non-monotone in dx"
    ratio = (q1 - q2) / (q2 - q3)

    def excess(p: float) -> float:  # increasing in p for h1 > h2 > h3
        return (h1**p - h2**p) / (h2**p - h3**p) - ratio

    low, high = ORDER_RANGE
    if excess(low) > 0.0:
        return None, (
            "the change does not shrink as dx is refined: these resolutions are not yet in "
            "the asymptotic range"
        )
    if excess(high) < 0.0:
        return None, f"observed order above {high:g}"
    for _ in range(100):
        middle = 0.5 * (low + high)
        low, high = (middle, high) if excess(middle) < 0.0 else (low, middle)
    return 0.5 * (low + high), ""


def spacing_for_change(
    extrapolation: Extrapolation, dx: float, q: float, ratio: float, limit: float = 0.10
) -> float | None:
    """The largest spacing at which refining by ``ratio`` changes Q by less than ``limit`` (a
    fraction of the finer value), by the fit Q(dx) = value + C dx^order through the finest
    result (dx, q); None without a usable extrapolation or when no spacing above dx/1000 does."""
    if extrapolation.value is None or extrapolation.order is None:
        return None
    value, order = extrapolation.value, extrapolation.order
    coefficient = (q - value) / dx**order

    def change(spacing: float) -> float:
        fine = coefficient * spacing**order
        return abs(coefficient * (ratio * spacing) ** order - fine) / abs(value + fine)

    low, high = dx * 1e-3, dx  # the change shrinks with the spacing
    if change(low) >= limit:
        return None
    for _ in range(100):
        middle = math.sqrt(low * high)
        low, high = (middle, high) if change(middle) < limit else (low, middle)
    return low


@dataclass(frozen=True)
class CostModel:
    """Wall time against spacing, wall = wall_ref (dx / dx_ref)^-exponent."""

    dx_ref: float
    wall_ref: float
    exponent: float
    fitted: bool  # from the runs' wall times, else assumed (COST_EXPONENT)

    def wall_time(self, dx: float) -> float:
        return self.wall_ref * (dx / self.dx_ref) ** -self.exponent

    @property
    def note(self) -> str:
        how = "fitted to the runs" if self.fitted else "assumed (2D: particles x steps)"
        return f"wall time ~ dx^-{self.exponent:.2g}, {how}"


def cost_model(dx: Sequence[float], wall: Sequence[float | None]) -> CostModel | None:
    """Fit log(wall) = a - s log(dx) to the runs with a wall time; the exponent s is assumed
    (COST_EXPONENT) with one run, or where the fit falls outside COST_EXPONENT_RANGE (runs on a
    machine whose load changed). None without any timed run."""
    timed = sorted(((d, w) for d, w in zip(dx, wall, strict=True) if w and w > 0.0), reverse=True)
    if not timed:
        return None
    finest_dx, finest_wall = timed[-1]
    if len(timed) >= 2:
        xs = [math.log(d) for d, _ in timed]
        ys = [math.log(w) for _, w in timed]
        mean_x, mean_y = sum(xs) / len(xs), sum(ys) / len(ys)
        spread = sum((x - mean_x) ** 2 for x in xs)
        if spread > 0.0:
            slope = sum((x - mean_x) * (y - mean_y) for x, y in zip(xs, ys, strict=True)) / spread
            exponent = -slope
            low, high = COST_EXPONENT_RANGE
            if low <= exponent <= high:
                return CostModel(finest_dx, finest_wall, exponent, True)
    return CostModel(finest_dx, finest_wall, COST_EXPONENT, False)
