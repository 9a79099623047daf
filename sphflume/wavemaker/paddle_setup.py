"""The paddle of a case: its motion law (regular, flexible, a JONSWAP sea or a replayed
signal), how far it travels (the bed behind it must reach that far) and the room an absorbing
paddle keeps beyond its target motion; what validate says of a sea."""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from sphflume.case.schema import Case
from sphflume.case.wavemakers import NoWavemaker, SeriesPistonWavemaker
from sphflume.geometry.profile import FlumeProfile
from sphflume.wavemaker.motions import FlexiblePistonMotion, NoMotion, make_motion
from sphflume.wavemaker.sea_state import (
    SeaComponents,
    SpectrumPistonMotion,
    components_for,
    read_signal,
    sea_components,
    series_components,
)


def case_motion(case: Case, profile: FlumeProfile) -> Any:
    """The paddle's motion law of the case (NoMotion without a wavemaker)."""
    wavemaker = case.wavemaker
    if isinstance(wavemaker, NoWavemaker):
        return NoMotion()
    depth = profile.water_depth_at(profile.x_start)
    if wavemaker.kind == "piston_spectrum":
        return _spectrum_motion(case, depth)
    if wavemaker.kind == "piston_series":
        return _series_motion(case, depth)
    return make_motion(
        wavemaker.kind,
        stroke=getattr(wavemaker, "stroke", None),
        wave_height=wavemaker.wave_height,
        period=wavemaker.period,
        depth=depth,
        ramp_time=wavemaker.ramp_periods * wavemaker.period,
        g=case.fluid.gravity,
        **(
            {"periods": wavemaker.periods, "order": wavemaker.order}
            if wavemaker.kind == "piston"
            else {}
        ),
    )


def _series_motion(case: Case, depth: float) -> SpectrumPistonMotion:
    sea = case.wavemaker
    low, high = (f / sea.peak_period for f in sea.frequency_range)
    t, value = read_signal(sea.file)
    components = series_components(t, value, sea.signal, depth, (low, high), case.fluid.gravity)
    return _sea_motion(case, components, depth)


def _spectrum_motion(case: Case, depth: float) -> SpectrumPistonMotion:
    sea = case.wavemaker
    count = sea.components or components_for(
        case.run.duration, sea.peak_period, sea.frequency_range
    )
    components = sea_components(
        sea.significant_wave_height,
        sea.peak_period,
        sea.gamma,
        sea.frequency_range,
        count,
        sea.seed,
    )
    return _sea_motion(case, components, depth)


def _sea_motion(case: Case, components: SeaComponents, depth: float) -> SpectrumPistonMotion:
    sea = case.wavemaker
    return SpectrumPistonMotion(
        components,
        depth=depth,
        ramp_time=sea.ramp_periods * sea.peak_period,
        period=sea.peak_period,
        g=case.fluid.gravity,
    )


# how far an absorbing paddle may move from its target motion, in target excursions
ABSORPTION_ROOM = 1.0


def absorption_room(case: Case) -> float:
    """The absorbing paddle's room beyond its target motion, in target excursions."""
    return ABSORPTION_ROOM if getattr(case.wavemaker, "absorption", "none") == "active" else 0.0


def room_note(case: Case) -> str:
    """What of a paddle's travel is the absorbing paddle's room, for a refusal's message."""
    room = absorption_room(case)
    if room == 0.0:
        return ""
    return (
        f"; {room / (1.0 + room):.0%} of that is the room an absorbing paddle keeps beyond its "
        'target motion (wavemaker.absorption = "none" needs none)'
    )


def paddle_travel(case: Case, motion: Any, profile: FlumeProfile, h: float) -> float:
    """How far behind its rest position the bed must extend: the largest excursion (with an
    absorbing paddle's room) plus 2h."""
    if isinstance(motion, NoMotion):
        return 0.0
    depth = profile.water_depth_at(profile.x_start)
    if isinstance(motion, FlexiblePistonMotion):
        excursion = float(motion.amplitude(depth))
    else:
        excursion = motion.excursion
    return excursion * (1.0 + absorption_room(case)) + 2.0 * h


SIGNAL_HM0_RTOL = 0.1


def sea_warnings(case: Case, motion: SpectrumPistonMotion) -> list[str]:
    """A replayed signal whose Hm0 is not the case's, a sea that repeats within the run."""
    sea, components = case.wavemaker, motion.components
    warnings = []
    made = 4.0 * math.sqrt(float(np.sum(components.amplitude**2)) / 2.0)
    if abs(made / sea.significant_wave_height - 1.0) > SIGNAL_HM0_RTOL:
        warnings.append(
            f"the signal's Hm0 is {made:.4g} m in its band, not wavemaker.significant_wave_"
            f"height = {sea.significant_wave_height:g} m (Q* and the checks take the latter)"
        )
    if components.repeat_time < case.run.duration:
        warnings.append(
            f"the sea repeats after {components.repeat_time:.4g} s, within run.duration = "
            f"{case.run.duration:g} s"
            + ("" if isinstance(sea, SeriesPistonWavemaker) else " (more wavemaker.components)")
        )
    return warnings


def sea_fact(case: Case, motion: SpectrumPistonMotion) -> str:
    """How the sea is made, for validate's facts."""
    sea, components = case.wavemaker, motion.components
    if isinstance(sea, SeriesPistonWavemaker):
        made = f"the {sea.signal} signal of {sea.file}, {components.frequency.size} components"
    else:
        made = f"JONSWAP gamma = {sea.gamma:g}, {components.frequency.size} components"
    return (
        f"an irregular sea: {made} over {sea.frequency_range[0]:g}-{sea.frequency_range[1]:g} "
        f"fp{f', seed {sea.seed}' if hasattr(sea, 'seed') else ''}, repeating after "
        f"{components.repeat_time:.4g} s; the figures below are of Hm0 and Tp as a regular "
        "wave (the highest waves are up to about 2 Hm0)"
    )
