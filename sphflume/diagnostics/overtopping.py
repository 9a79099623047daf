"""Overtopping: the volume that crosses a control line, and its mean over a window of waves.

The overtopped volume per metre of width is the sum of m/rho of the fluid particles that crossed
the line landward, minus those that came back (DESIGN section 2). Each fluid particle's side is
kept by particle id, so a crossing between two samples is counted once and a return cancels it.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

FLUID = 0
WINDOW_CONVENTION = (
    "waves are counted at the toe gauge from the first one that reaches the structure: wave n "
    "starts at the n-th zero up-crossing of eta followed by a crest above H/4; the window runs "
    "from the start of wave first_wave to the start of wave last_wave"
)
EVENTS_CONVENTION = (
    "no toe gauge: waves are counted by overtopping events (volume rising after a pause of at "
    "least T/2); the window runs from the start of event first_wave to the start of event "
    "last_wave"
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
        now = (x > self.line_x) & (kind == FLUID)
        before = self.landward[ids]
        crossed = now & ~before
        returned = before & ~now
        volume = m / rho
        self.volume += float(volume[crossed].sum() - volume[returned].sum())
        self.landward[ids] = now
        return self.volume


def wave_starts(t: np.ndarray, eta: np.ndarray, wave_height: float) -> list[float]:
    """Times of zero up-crossings of eta that are followed by a crest above H/4."""
    starts: list[float] = []
    candidate = None
    crest = -math.inf
    for k in range(1, t.size):
        if not (math.isfinite(eta[k - 1]) and math.isfinite(eta[k])):
            continue
        if eta[k - 1] <= 0.0 < eta[k]:
            candidate = t[k - 1] + (t[k] - t[k - 1]) * (-eta[k - 1]) / (eta[k] - eta[k - 1])
            crest = eta[k]
        elif candidate is not None:
            crest = max(crest, eta[k])
            if eta[k - 1] > 0.0 >= eta[k]:
                if crest >= 0.25 * wave_height:
                    starts.append(float(candidate))
                candidate = None
    if candidate is not None and crest >= 0.25 * wave_height:
        starts.append(float(candidate))
    return starts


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
    if toe_eta is not None:
        starts, convention = wave_starts(t, toe_eta, wave_height), WINDOW_CONVENTION
    else:
        starts, convention = event_starts(t, volume, period), EVENTS_CONVENTION
    events = event_volumes(t, volume, event_starts(t, volume, period)) if t.size > 1 else []
    if len(starts) < last_wave:
        message = (
            f"the run is too short for the window: {len(starts)} waves reached the "
            f"structure, the window needs {last_wave}"
        )
        return OvertoppingResult(None, None, None, None, len(starts), convention, message, events)
    t0, t1 = starts[first_wave - 1], starts[last_wave - 1]
    v0, v1 = np.interp([t0, t1], t, volume)
    q = float((v1 - v0) / (t1 - t0))
    q_star = q / (wave_height * math.sqrt(g * wave_height))
    return OvertoppingResult(t0, t1, q, q_star, len(starts), convention, "", events)
