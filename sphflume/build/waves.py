"""The case's wave in numbers (period, depth, wavenumber, wavelength, stroke) and its gauge arrays:
the offshore gauge, the incident array and what is wrong with an array's spacing.
"""

from __future__ import annotations

import numpy as np

from sphflume.analysis.spectral_split import spacing_warnings
from sphflume.case import limits
from sphflume.case.schema import Case, WaveAnalysis
from sphflume.case.wavemakers import IRREGULAR_WAVEMAKERS, NoWavemaker
from sphflume.geometry.profile import FlumeProfile
from sphflume.wavemaker.theory import piston_height_to_stroke, wavelength, wavenumber


def incident_array(case: Case) -> tuple[str, ...]:
    """The gauges of the incident/reflected split, the offshore one first; () without one."""
    names = case.overtopping.incident_gauges if case.overtopping else []
    if not names:
        return ()
    return (OFFSHORE_GAUGE, *(name for name in names if name != OFFSHORE_GAUGE))


OFFSHORE_GAUGE = "offshore"


def wave_numbers(case: Case, profile: FlumeProfile) -> limits.WaveNumbers | None:
    """The regular wave the wavemaker is asked for, at the paddle (None without one)."""
    wavemaker = case.wavemaker
    if isinstance(wavemaker, NoWavemaker):
        return None
    depth = profile.water_depth_at(profile.x_start)
    period, g = wavemaker.period, case.fluid.gravity
    height_over_stroke = piston_height_to_stroke(wavenumber(period, depth, g), depth)
    stroke = getattr(wavemaker, "stroke", None)
    if wavemaker.wave_height is not None:
        height = wavemaker.wave_height
        if wavemaker.kind.startswith("piston"):  # a sea's: the peak's stroke
            stroke = height / height_over_stroke
    else:
        height = stroke * height_over_stroke
    order = getattr(wavemaker, "order", 1)
    irregular = isinstance(wavemaker, IRREGULAR_WAVEMAKERS)
    length = wavelength(period, depth, g)
    return limits.WaveNumbers(height, period, depth, length, stroke, order, irregular)


def array_positions(case: Case, analysis: WaveAnalysis) -> list[float]:
    """The x of each gauge of a wave analysis's array, in the array's order."""
    where = {gauge.name: gauge.x for gauge in case.gauges}
    return [where[name] for name in analysis.gauges]


def array_depth(profile: FlumeProfile, x: list[float]) -> float:
    """The still-water depth the split takes for the array: the mean over its gauges."""
    return float(np.mean([profile.water_depth_at(xj) for xj in x]))


def array_warnings(case: Case, profile: FlumeProfile, analysis: WaveAnalysis) -> list[str]:
    """What is wrong with an array's spacing for the target's peak period (validate)."""
    waves = wave_numbers(case, profile)
    if waves is None or len(analysis.gauges) < 2:
        return []
    x = array_positions(case, analysis)
    depth = array_depth(profile, x)
    found = spacing_warnings(x, waves.period, depth, case.fluid.gravity)
    return [f"wave_analysis {analysis.name!r}: {text}" for text in found]
