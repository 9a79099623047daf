"""Wave statistics of a gauge record by zero up-crossings: the mean height and period of a
regular train, and H1/3, Hmax, Tm and H1/3's period of an irregular sea (Goda 2010, ch. 2)."""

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


def up_crossings(t: np.ndarray, eta: np.ndarray, level: float | None = None) -> np.ndarray:
    """Times where eta crosses ``level`` (default: its mean) upwards, linearly interpolated."""
    level = eta - (np.nanmean(eta) if level is None else level)
    k = np.flatnonzero((level[:-1] <= 0.0) & (level[1:] > 0.0))
    fraction = -level[k] / (level[k + 1] - level[k])
    return t[k] + fraction * (t[k + 1] - t[k])


def _individual_waves(
    t: np.ndarray,
    eta: np.ndarray,
    t0: float,
    t1: float,
    level: float | None = None,
    edges: bool = False,
) -> tuple[np.ndarray, np.ndarray]:
    """Crest-to-trough height and period of each full up-crossing wave in [t0, t1]; with
    ``edges``, a wave that starts or ends on t0 or t1 is in (the samples a step beyond them
    are read), as a window of waves from up-crossing to up-crossing needs."""
    step = float(np.median(np.diff(t))) if edges and t.size > 1 else 0.0
    inside = (t >= t0 - step) & (t <= t1 + step) & np.isfinite(eta)
    t, eta = t[inside], eta[inside]
    crossings = up_crossings(t, eta, level)
    tolerance = 1e-9 * max(1.0, abs(t1))
    crossings = crossings[(crossings >= t0 - tolerance) & (crossings <= t1 + tolerance)]
    if crossings.size < 2:
        return np.empty(0), np.empty(0)
    heights = [
        float(np.ptp(eta[(t >= a) & (t < b)]))
        for a, b in zip(crossings[:-1], crossings[1:], strict=True)
    ]
    return np.array(heights), np.diff(crossings)


def zero_crossing_statistics(
    t: np.ndarray, eta: np.ndarray, t0: float, t1: float
) -> WaveStatistics:
    """Mean crest-to-trough height and up-crossing period of the full waves in [t0, t1]."""
    heights, periods = _individual_waves(t, eta, t0, t1)
    if heights.size == 0:
        return WaveStatistics(math.nan, math.nan, 0)
    return WaveStatistics(float(np.mean(heights)), float(np.mean(periods)), int(heights.size))


@dataclass(frozen=True)
class SeaStatistics:
    """Zero up-crossing statistics of an irregular sea (m, s): the mean of the highest third
    of the waves' heights and of their periods, the highest wave, the mean period."""

    h_one_third: float
    t_one_third: float
    h_max: float
    tm: float
    waves: int

    def as_dict(self) -> dict:
        return {
            "h1_3_m": self.h_one_third,
            "t1_3_s": self.t_one_third,
            "hmax_m": self.h_max,
            "tm_s": self.tm,
            "waves": self.waves,
        }


def sea_statistics(
    t: np.ndarray, eta: np.ndarray, t0: float, t1: float, level: float | None = None
) -> SeaStatistics:
    """H1/3, T1/3, Hmax and Tm of the full up-crossing waves in [t0, t1] (NaN for none), the
    waves by up-crossings of ``level`` (default: the mean over the window)."""
    heights, periods = _individual_waves(t, eta, t0, t1, level, edges=True)
    if heights.size == 0:
        return SeaStatistics(math.nan, math.nan, math.nan, math.nan, 0)
    highest = np.argsort(heights)[::-1][: max(1, heights.size // 3)]
    return SeaStatistics(
        h_one_third=float(np.mean(heights[highest])),
        t_one_third=float(np.mean(periods[highest])),
        h_max=float(np.max(heights)),
        tm=float(np.mean(periods)),
        waves=int(heights.size),
    )
