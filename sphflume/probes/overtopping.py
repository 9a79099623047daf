"""Overtopping: the volume that crosses a control line, and its mean over a window of waves.

The overtopped volume per metre of width is the sum of m/rho of the fluid particles that crossed
the line landward, minus those that came back (DESIGN section 2). Each fluid particle's side is
kept by particle id, so a crossing between two samples is counted once and a return cancels it.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from sphflume.geometry.lattice import FLUID, RETIRED

WINDOW_CONVENTION = (
    "waves are counted at the toe gauge from the first one that reaches the structure: wave n "
    "starts at the n-th up-crossing of eta through its running mean over one period that is "
    "followed by a crest above H/4 (an up-crossing within T/2 of a wave's start is the splash "
    "of its front, not a new wave; a dry gauge reads as a trough); the window runs from the "
    "start of wave first_wave to the start of wave last_wave"
)
EVENTS_CONVENTION = (
    "waves are counted by overtopping events (volume rising after a pause of at least T/2; used "
    "when there is no toe gauge or it shows fewer waves than the window needs); the window runs "
    "from the start of event first_wave to the start of event last_wave"
)


class OvertoppingLine:
    """Net volume (m^2 per metre of width) of fluid carried landward across x = line_x."""

    def __init__(self, line_x: float, ids: np.ndarray, x: np.ndarray, kind: np.ndarray):
        self.line_x = float(line_x)
        self.landward = np.zeros(ids.size, dtype=bool)
        self.landward[ids] = (x > self.line_x) & (kind == FLUID)
        self.volume = 0.0

    def sample(self, ids, x, kind, m, rho) -> float:
        """Update with the current particles (any order, identified by ``ids``); returns the
        cumulative overtopped volume."""
        before = self.landward[ids]
        # a retired particle (it left the domain) stays counted on the side it left from
        now = np.where(kind == RETIRED, before, (x > self.line_x) & (kind == FLUID))
        crossed = now & ~before
        returned = before & ~now
        volume = m / rho
        self.volume += float(volume[crossed].sum() - volume[returned].sum())
        self.landward[ids] = now
        return self.volume


def wave_starts(t: np.ndarray, eta: np.ndarray, wave_height: float, period: float) -> list[float]:
    """Times where eta, less its running mean over one period, crosses zero upwards and then
    reaches a crest above H/4.

    The running mean follows the water level in front of the structure, which drops as water
    overtops into the basin and moves with wave set-up: against still-water level alone the
    crests of later waves may never rise above zero. The front of a steep or broken wave can
    cross zero two or three times in a tenth of a second (splash, an overturning jet above the
    gauge); an up-crossing less than T/2 after a wave's start is taken as part of that wave.

    A gauge reads NaN where it is dry: the water is at the bed, in a trough. A wave whose front
    reaches a gauge left dry by the trough before it starts at the first wet sample.
    """
    level = eta - running_mean(t, eta, period)
    level = np.where(np.isfinite(level), level, -np.inf)
    starts: list[float] = []
    candidate = None
    crest = -math.inf
    for k in range(1, t.size):
        if level[k - 1] <= 0.0 < level[k]:
            crossing = t[k]  # from a dry gauge: its first wet sample
            if math.isfinite(level[k - 1]):
                rise = level[k] - level[k - 1]
                crossing = t[k - 1] + (t[k] - t[k - 1]) * (-level[k - 1]) / rise
            if starts and crossing - starts[-1] < 0.5 * period:
                continue  # the splash of the front of the wave that started at starts[-1]
            candidate, crest = crossing, level[k]
        elif candidate is not None:
            crest = max(crest, level[k])
            if level[k - 1] > 0.0 >= level[k]:
                if crest >= 0.25 * wave_height:
                    starts.append(float(candidate))
                candidate = None
    if candidate is not None and crest >= 0.25 * wave_height:
        starts.append(float(candidate))
    return starts


def running_mean(t: np.ndarray, values: np.ndarray, window: float) -> np.ndarray:
    """Centred running mean over ``window`` seconds of a uniformly sampled series (NaN-free:
    gaps take the series' mean); the ends use the samples available."""
    if t.size < 2:
        return np.zeros_like(values)
    filled = np.where(
        np.isfinite(values), values, np.nanmean(values) if np.any(np.isfinite(values)) else 0.0
    )
    # at most the series' length: np.convolve's 'same' output is as long as the longer input
    n = min(t.size, max(1, int(round(window / (t[1] - t[0])))))
    kernel = np.ones(n)
    total = np.convolve(filled, kernel, mode="same")
    count = np.convolve(np.ones_like(filled), kernel, mode="same")
    return total / count


def event_starts(t: np.ndarray, volume: np.ndarray, period: float) -> list[float]:
    """Start times of overtopping events: the volume rises after at least T/2 without rising."""
    starts: list[float] = []
    last_rise = -math.inf
    for k in range(1, t.size):
        if volume[k] > volume[k - 1] + 1e-12:
            if t[k - 1] - last_rise >= 0.5 * period:
                starts.append(float(t[k - 1]))
            last_rise = t[k]
    return starts


def event_volumes(t: np.ndarray, volume: np.ndarray, starts: list[float]) -> list[float]:
    """Volume gained from each start to the next (the last to the end of the series)."""
    bounds = [*starts, float(t[-1])]
    at = np.interp(bounds, t, volume)
    return [float(b - a) for a, b in zip(at[:-1], at[1:], strict=True)]


def eurotop_2018(
    wave_height: float, period: float, slope: float, freeboard: float, g: float = 9.81
) -> float:
    """EurOtop (2018) mean-value q / sqrt(g H^3), the smaller of eqs. 5.10 and 5.11.

    Fitted to irregular waves (Hm0, Tm-1,0): for regular waves an order-of-magnitude check only.
    """
    L0 = g * period**2 / (2.0 * math.pi)
    xi = slope / math.sqrt(wave_height / L0)
    breaking = (
        0.023 / math.sqrt(slope) * xi * math.exp(-((2.7 * freeboard / (xi * wave_height)) ** 1.3))
    )
    maximum = 0.09 * math.exp(-((1.5 * freeboard / wave_height) ** 1.3))
    return min(breaking, maximum)


@dataclass(frozen=True)
class OvertoppingResult:
    """Mean overtopping over the window, dimensionless Q* = Q / (H sqrt(g H))."""

    window_start_s: float | None
    window_end_s: float | None
    mean_discharge_m2_s: float | None
    q_star: float | None
    waves_detected: int
    convention: str
    message: str
    event_volumes_m2: list[float]
    wave_starts_s: list[float] = field(default_factory=list)  # the waves counted, at the toe


def mean_overtopping(
    t: np.ndarray,
    volume: np.ndarray,
    *,
    toe_eta: np.ndarray | None,
    wave_height: float,
    period: float,
    first_wave: int,
    last_wave: int,
    g: float,
) -> OvertoppingResult:
    """Q over the window from wave ``first_wave`` to wave ``last_wave`` at the structure."""
    starts, convention = event_starts(t, volume, period), EVENTS_CONVENTION
    if toe_eta is not None:
        at_toe = wave_starts(t, toe_eta, wave_height, period)
        # broken waves at a shallow toe may not read as waves; then the events count them
        if len(at_toe) >= last_wave or len(at_toe) >= len(starts):
            starts, convention = at_toe, WINDOW_CONVENTION
    events = event_volumes(t, volume, event_starts(t, volume, period)) if t.size > 1 else []
    if len(starts) < last_wave:
        message = (
            f"the run is too short for the window: {len(starts)} waves reached the "
            f"structure, the window needs {last_wave}"
        )
        return OvertoppingResult(
            None, None, None, None, len(starts), convention, message, events, starts
        )
    t0, t1 = starts[first_wave - 1], starts[last_wave - 1]
    v0, v1 = np.interp([t0, t1], t, volume)
    q = float((v1 - v0) / (t1 - t0))
    q_star = q / (wave_height * math.sqrt(g * wave_height))
    return OvertoppingResult(t0, t1, q, q_star, len(starts), convention, "", events, starts)


def per_wave_volumes(
    t: np.ndarray, volume: np.ndarray, starts: list[float]
) -> list[tuple[float, float, float, bool]]:
    """(start, end, overtopped volume, complete) of each wave counted at the structure: from
    its start to the next one's; the last runs to the end of the series and is incomplete."""
    if not starts:
        return []
    ends = [*starts[1:], float(t[-1])]
    at_start, at_end = np.interp(starts, t, volume), np.interp(ends, t, volume)
    return [
        (float(a), float(b), float(v1 - v0), k + 1 < len(starts))
        for k, (a, b, v0, v1) in enumerate(zip(starts, ends, at_start, at_end, strict=True))
    ]


def gauge_wave_heights(
    t: np.ndarray,
    eta: np.ndarray,
    wave_height: float,
    period: float,
    *,
    partial_last: bool = False,
    starts: list[float] | None = None,
) -> list[float]:
    """Height (max - min of eta) of each wave at a gauge, wave n from its n-th start
    (:func:`wave_starts`, or ``starts`` where the caller found them) to the next; the last one
    period long, and only if a period of it was sampled unless ``partial_last``."""
    if starts is None:
        starts = wave_starts(t, eta, wave_height, period)
    ends = starts[1:]
    if starts and (partial_last or t[-1] - starts[-1] >= period):
        ends.append(starts[-1] + period)
    heights = []
    for a, b in zip(starts, ends, strict=False):
        inside = (t >= a) & (t < b) & np.isfinite(eta)
        heights.append(float(np.ptp(eta[inside])) if inside.any() else math.nan)
    return heights
