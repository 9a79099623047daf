"""Wave statistics of a gauge record by zero up-crossings (mean height and period)."""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True)
class WaveStatistics:
    """Mean height (m) and period (s) of the individual waves of a record, and their count."""

    height: float
    period: float
    waves: int


def up_crossings(t: np.ndarray, eta: np.ndarray) -> np.ndarray:
    """Times where eta - mean(eta) crosses zero upwards, linearly interpolated."""
    level = eta - np.nanmean(eta)
    k = np.flatnonzero((level[:-1] <= 0.0) & (level[1:] > 0.0))
    fraction = -level[k] / (level[k + 1] - level[k])
    return t[k] + fraction * (t[k + 1] - t[k])


def zero_crossing_statistics(
    t: np.ndarray, eta: np.ndarray, t0: float, t1: float
) -> WaveStatistics:
    """Mean crest-to-trough height and up-crossing period of the full waves in [t0, t1]."""
    inside = (t >= t0) & (t <= t1) & np.isfinite(eta)
    t, eta = t[inside], eta[inside]
    crossings = up_crossings(t, eta)
    if crossings.size < 2:
        return WaveStatistics(math.nan, math.nan, 0)
    heights = [
        float(np.ptp(eta[(t >= a) & (t < b)]))
        for a, b in zip(crossings[:-1], crossings[1:], strict=True)
    ]
    return WaveStatistics(float(np.mean(heights)), float(np.mean(np.diff(crossings))), len(heights))
