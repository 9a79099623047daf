"""The ``wave_analysis`` block of summary.json: sea-state statistics of the case's analysed
gauges over a window, and the incident and reflected seas of an array.

Each ``[[wave_analysis]]`` entry gets, per gauge, zero up-crossing statistics (H1/3, T1/3,
Hmax, Tm, the number of waves) and spectral ones (Hm0, Tp, Tm-1,0, Tm0,1, Tm0,2) over a band
around the target's peak; with two or more gauges the split of the incident and reflected
spectra at the first gauge (:mod:`sphflume.analysis.spectral_split`).
"""

from __future__ import annotations

from typing import Any

import numpy as np

from sphflume.analysis.spectral import DEFAULT_SEGMENTS, spectral_statistics, welch_spectrum
from sphflume.analysis.spectral_split import split_spectra
from sphflume.analysis.waves import sea_statistics, up_crossings
from sphflume.build.setup import Setup
from sphflume.build.waves import array_depth, array_positions, array_warnings, wave_numbers
from sphflume.case.schema import WaveAnalysis
from sphflume.case.wavemakers import IRREGULAR_WAVEMAKERS
from sphflume.output.series import CsvSeries
from sphflume.wavemaker.theory import group_velocity

# the band of the statistics, in multiples of the target's peak frequency, where the case
# does not set one (a sea's frequency_range): below it the flume's seiches and set-down, above
# it the harmonics a nonlinear wave carries in excess of its linear spectrum
DEFAULT_BAND = (0.5, 3.0)
# the Welch segments' length where the case does not set it: 20 peak periods (a resolution of
# fp / 20), or 8 half-overlapping segments of a longer window, or the whole of a shorter one
SEGMENT_PERIODS = 20.0


def wave_analysis_block(setup: Setup, gauges: CsvSeries | None) -> list[dict[str, Any]] | None:
    """One entry per ``[[wave_analysis]]`` of the case (None for a case without any)."""
    case = setup.case
    if not case.wave_analysis or gauges is None or len(gauges) == 0:
        return None
    t = gauges.column("t")
    return [_analyse(setup, analysis, t, gauges) for analysis in case.wave_analysis]


def wave_analysis_line(entry: dict[str, Any]) -> str:
    """One line of an entry for the end of a run: the first gauge's Hm0 and Tp, and the
    incident sea's with the reflection coefficient where there is a split."""
    if "error" in entry:
        return f"wave analysis {entry['name']}: {entry['error']}"
    first = entry["gauges"][0]
    spectral = entry["statistics"][first]["spectral"]
    text = (
        f"wave analysis {entry['name']} at {first}: Hm0 = {spectral['hm0']:.3g} m, "
        f"Tp = {spectral['tp']:.3g} s"
    )
    split = entry.get("split")
    if split:
        incident = split["incident"]
        text += (
            f"; incident Hm0 = {incident['hm0']:.3g} m, Tm-1,0 = "
            f"{incident['tm_minus_1_0']:.3g} s, Kr = {split['reflection_coefficient']:.2f}"
        )
    return text


def target(setup: Setup) -> dict[str, float] | None:
    """The sea or wave the wavemaker is asked for."""
    waves = wave_numbers(setup.case, setup.profile)
    if waves is None:
        return None
    sea = setup.case.wavemaker
    if isinstance(sea, IRREGULAR_WAVEMAKERS):
        gamma = {"gamma": sea.gamma} if hasattr(sea, "gamma") else {}
        return {"hm0_m": waves.height, "tp_s": waves.period, **gamma}
    return {"height_m": waves.height, "period_s": waves.period}


def band(setup: Setup) -> tuple[float, float] | None:
    """The statistics' band [Hz]: a sea's frequency range, else DEFAULT_BAND, around the
    target's peak; None without a wavemaker (every frequency)."""
    waves = wave_numbers(setup.case, setup.profile)
    if waves is None:
        return None
    wavemaker = setup.case.wavemaker
    low, high = getattr(wavemaker, "frequency_range", DEFAULT_BAND)
    return low / waves.period, high / waves.period


def default_start(setup: Setup, x: list[float]) -> float:
    """The ramp, then the group velocity's travel at the peak period from the paddle to the
    farthest gauge (at the paddle's depth); 0 without a wavemaker."""
    waves = wave_numbers(setup.case, setup.profile)
    if waves is None:
        return 0.0
    speed = group_velocity(waves.period, waves.depth, setup.case.fluid.gravity)
    travel = (max(x) - setup.profile.x_start) / speed
    return setup.case.wavemaker.ramp_periods * waves.period + max(travel, 0.0)


def segment_seconds(setup: Setup, analysis: WaveAnalysis, window: float) -> float:
    """The Welch segment's length for a window of ``window`` seconds (SEGMENT_PERIODS)."""
    if analysis.segment_seconds is not None:
        return analysis.segment_seconds
    waves = wave_numbers(setup.case, setup.profile)
    shortest = window if waves is None else min(window, SEGMENT_PERIODS * waves.period)
    return max(window * 2.0 / (DEFAULT_SEGMENTS + 1), shortest)


def _finite(t: np.ndarray, eta: np.ndarray, t0: float) -> tuple[np.ndarray, np.ndarray]:
    keep = (t >= t0) & np.isfinite(eta)
    return t[keep], eta[keep]


def _analyse(setup: Setup, analysis: WaveAnalysis, t: np.ndarray, gauges: CsvSeries) -> dict:
    x = array_positions(setup.case, analysis)
    t0 = analysis.start if analysis.start is not None else default_start(setup, x)
    t1 = analysis.end if analysis.end is not None else float(t[-1])
    entry: dict[str, Any] = {"name": analysis.name, "gauges": list(analysis.gauges), "x_m": x}
    level = None  # the up-crossings' level at the first gauge: a window of waves fixes it
    if analysis.waves is not None:
        t_first, eta_first = _finite(t, gauges.column(analysis.gauges[0]), t0)
        level = float(np.mean(eta_first)) if eta_first.size else 0.0
        crossings = up_crossings(t_first, eta_first, level)
        first, last = analysis.waves
        if crossings.size < last + 1:
            entry["error"] = (
                f"the record holds {max(crossings.size - 1, 0)} whole waves at "
                f"{analysis.gauges[0]} after t = {t0:.4g} s; the window needs {last}"
            )
            return entry
        t0, t1 = float(crossings[first - 1]), float(crossings[last])
    inside = (t >= t0) & (t <= t1)
    if np.count_nonzero(inside) < 2:  # a run stopped before the window: nothing to analyse
        entry["error"] = (
            f"the record ends at t = {float(t[-1]) if t.size else 0.0:.4g} s, before the "
            f"window from t = {t0:.4g} s holds two samples"
        )
        return entry
    entry["window"] = {"t_start_s": t0, "t_end_s": min(t1, float(t[-1]))}
    if analysis.waves is not None:
        entry["window"]["waves"] = list(analysis.waves)
    entry["target"] = target(setup)
    records = np.array([gauges.column(name)[inside] for name in analysis.gauges])
    frequencies = band(setup)
    segment = segment_seconds(setup, analysis, float(np.ptp(t[inside])))
    try:
        spectra = [welch_spectrum(t[inside], r, segment) for r in records]
    except ValueError as error:
        entry["error"] = f"the window [{t0:.4g}, {t1:.4g}] s is too short: {error}"
        return entry
    entry["spectrum"] = spectra[0].settings() | {"band_hz": frequencies}
    entry["statistics"] = {
        name: {
            "zero_crossing": sea_statistics(  # the whole record: waves that start at t0 count
                t, gauges.column(name), t0, t1, level if name == analysis.gauges[0] else None
            ).as_dict(),
            "spectral": spectral_statistics(spectrum, frequencies).as_dict(),
        }
        for name, spectrum in zip(analysis.gauges, spectra, strict=True)
    }
    if len(x) > 1:
        split = split_spectra(
            t[inside],
            records,
            x,
            array_depth(setup.profile, x),
            segment,
            frequencies,
            setup.case.fluid.gravity,
        )
        entry["split"] = split.summary() | {
            "at_gauge": analysis.gauges[0],
            "depth_m": array_depth(setup.profile, x),
            "spacing_warnings": array_warnings(setup.case, setup.profile, analysis),
        }
    return entry
