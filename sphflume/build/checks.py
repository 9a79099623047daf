"""The checks a case must pass before any particle is made: geometry, gauges and arrays, the wave
and the paddle signal, the run's size; each problem names the key to change.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from sphflume.build.layout import flat_length, overtopping_x, wall_layers
from sphflume.build.waves import OFFSHORE_GAUGE, wave_numbers
from sphflume.case import limits
from sphflume.case.io import Problem
from sphflume.case.schema import Case
from sphflume.case.wavemakers import IRREGULAR_WAVEMAKERS, NoWavemaker, SeriesPistonWavemaker
from sphflume.geometry.profile import FlumeProfile
from sphflume.wavemaker.paddle_setup import (
    case_motion,
    paddle_travel,
    room_note,
)
from sphflume.wavemaker.sea_state import read_signal

MIN_PARTICLES_OVER_DEPTH = 4


MAX_PARTICLES = 10_000_000


"""More particles than a 2D flume run of this code can hold: a too fine dx or a too big flume."""


MAX_STEPS = 1_000_000_000


"""More time steps than any run can take: a too long duration or a too small time step."""


def geometry_problems(case: Case, profile: FlumeProfile, H_ref: float) -> list[Problem]:
    problems: list[Problem] = []
    dx = case.numerics.particle_spacing
    x_lo, x_hi = profile.water_x_range
    if x_hi <= x_lo or H_ref <= 0.0:
        extent = case.flume.water_extent
        if extent is not None and not (
            extent[0] < extent[1] and extent[0] < profile.x_end and extent[1] > profile.x_start
        ):
            flume = f"{profile.x_start:.4g} .. {profile.x_end:.4g} m"
            allowed = f"no water: give [lo, hi], lo < hi, that overlaps the flume {flume}"
            problems.append(Problem("flume.water_extent", extent, allowed))
        else:  # the bed itself leaves no room: no length, or above still water at the paddle
            allowed = "no water: the flume has no length or its bed rises above still water at once"
            problems.append(Problem("flume.shape", case.flume.shape.model_dump(), allowed))
        return problems
    if H_ref / dx < MIN_PARTICLES_OVER_DEPTH:
        allowed = (
            f"at most {H_ref / MIN_PARTICLES_OVER_DEPTH:.4g} m so that the deepest water "
            f"({H_ref:.4g} m) holds {MIN_PARTICLES_OVER_DEPTH} particles"
        )
        problems.append(Problem("numerics.particle_spacing", dx, allowed))
    elif x_hi - x_lo < dx:
        allowed = f"at most {x_hi - x_lo:.4g} m so that a particle fits the water's length"
        problems.append(Problem("numerics.particle_spacing", dx, allowed))
    if profile.wall_top <= profile.still_water_level:
        problems.append(
            Problem(
                "flume.wall_height",
                case.flume.wall_height,
                "the walls must reach above still water",
            )
        )
    inside = f"inside the flume, {profile.x_start:.4g} < x < {profile.x_end:.4g} m"
    for i, gauge in enumerate(case.gauges):
        if not profile.x_start < gauge.x < profile.x_end:
            problems.append(Problem(f"gauges.{i}.x", gauge.x, inside))
    for i, probe in enumerate(case.pressure_probes):
        if not profile.x_start < probe.x < profile.x_end:
            problems.append(Problem(f"pressure_probes.{i}.x", probe.x, inside))
        if not profile.bed[:, 1].min() - dx <= probe.z <= profile.wall_top:
            problems.append(
                Problem(
                    f"pressure_probes.{i}.z",
                    probe.z,
                    f"between the lowest bed point and the wall top {profile.wall_top:.4g} m",
                )
            )
    if case.overtopping is not None:
        line = overtopping_x(case, profile)
        if line is None:
            problems.append(
                Problem("overtopping.x", None, "required for a polyline flume (no crest is known)")
            )
        elif not profile.x_start < line < profile.x_end:
            problems.append(Problem("overtopping.x", line, inside))
        problems += _incident_array_problems(case)
    problems += _wave_analysis_problems(case)
    waves = _wave_problems(case, profile)
    if waves:  # the paddle motion of such a wave means nothing: no size checks on it
        return problems + waves
    return problems + _size_problems(case, profile, H_ref)


def _incident_array_problems(case: Case) -> list[Problem]:
    """The incident/reflected split needs the offshore gauge and others at other x."""
    names = case.overtopping.incident_gauges
    if not names:
        return []
    x = {gauge.name: gauge.x for gauge in case.gauges}
    key = "overtopping.incident_gauges"
    unknown = [name for name in names if name not in x]
    if unknown:
        return [Problem(key, names, f"names of gauges of the case ({sorted(x)}); not {unknown}")]
    if OFFSHORE_GAUGE not in x:
        return [Problem(key, names, f"needs a gauge named {OFFSHORE_GAUGE!r}, where it splits")]
    positions = {x[name] for name in names} | {x[OFFSHORE_GAUGE]}
    if len(positions) < 2 or len(positions) < len(set(names) | {OFFSHORE_GAUGE}):
        allowed = "gauges at distinct x, at least one besides the offshore gauge's"
        return [Problem(key, names, allowed)]
    return []


def _wave_analysis_problems(case: Case) -> list[Problem]:
    """Each analysis names gauges of the case, each once."""
    known = sorted(gauge.name for gauge in case.gauges)
    problems = []
    for k, analysis in enumerate(case.wave_analysis):
        key, names = f"wave_analysis.{k}.gauges", analysis.gauges
        unknown = [name for name in names if name not in known]
        if unknown:
            allowed = f"names of gauges of the case ({known}); not {unknown}"
            problems.append(Problem(key, names, allowed))
        elif len(set(names)) < len(names):
            problems.append(Problem(key, names, "each gauge once"))
    return problems


def _signal_problems(case: Case) -> list[Problem]:
    """A replayed signal's file must be readable, and hold a signal in its band."""
    sea = case.wavemaker
    if not isinstance(sea, SeriesPistonWavemaker):
        return []
    allowed = "a CSV file with a header line and (t, signal) columns, uniformly sampled"
    try:
        t, _ = read_signal(sea.file)
    except ValueError as error:
        return [Problem("wavemaker.file", sea.file, f"{allowed}: {error}")]
    if not 1.0 / (t[-1] - t[0]) < sea.frequency_range[1] / sea.peak_period:
        return [Problem("wavemaker.file", sea.file, f"{allowed}, longer than its peak period")]
    return []


def _height_key(wavemaker: Any) -> str:
    """The case key that sets the wave's size: what a refusal of its size names."""
    if isinstance(wavemaker, IRREGULAR_WAVEMAKERS):
        return "significant_wave_height"
    return "stroke" if getattr(wavemaker, "stroke", None) is not None else "wave_height"


def _wave_problems(case: Case, profile: FlumeProfile) -> list[Problem]:
    """A wave higher than the water is deep, or beyond the breaking limit, is refused."""
    signal = _signal_problems(case)
    if signal:
        return signal
    try:
        waves = wave_numbers(case, profile)
    except (ValueError, RuntimeError, ArithmeticError):
        return []  # a period the motion cannot be computed for: _size_problems names it
    if waves is None:
        return []
    wavemaker = case.wavemaker
    key = _height_key(wavemaker)
    given = getattr(wavemaker, key)
    implied = "" if key != "stroke" else f" (the stroke makes H = {waves.height:.4g} m)"
    problems = [
        Problem(f"wavemaker.{key}", given, f"H{implied} must be {reason}")
        for reason in limits.refusals(waves)
    ]
    order_reason = limits.order_refusal(waves)
    if order_reason:
        problems.append(Problem("wavemaker.order", waves.order, order_reason))
    return problems


def _size_problems(case: Case, profile: FlumeProfile, H_ref: float) -> list[Problem]:
    """The paddle motion must be computable and fit the flume; particles and steps be bounded.

    Comparisons are written ``not value <= limit`` so that an overflow to inf or nan fails too.
    """
    problems: list[Problem] = []
    dx = case.numerics.particle_spacing
    h = case.numerics.smoothing_ratio * dx
    travel = 0.0
    wavemaker = case.wavemaker
    if not isinstance(wavemaker, NoWavemaker):
        try:
            travel = paddle_travel(case, case_motion(case, profile), profile, h)
        except (ValueError, RuntimeError, ArithmeticError) as error:
            allowed = f"a period for which the paddle motion can be computed ({error})"
            problems.append(Problem("wavemaker.period", wavemaker.period, allowed))
        length = profile.x_end - profile.x_start
        flat = flat_length(profile)
        if travel - 2.0 * h < length and not travel - h < flat:
            key = _height_key(wavemaker)
            allowed = (
                f"smaller: the paddle would move {travel - 2.0 * h:.4g} m forward, into the "
                f"bed slope that starts {flat:.4g} m from it (allow h = {h:.3g} m of clearance)"
                f"{room_note(case)}"
            )
            problems.append(Problem(f"wavemaker.{key}", getattr(wavemaker, key), allowed))
        if not travel - 2.0 * h < length:
            key = _height_key(wavemaker)
            allowed = (
                f"smaller: the paddle would move {travel - 2.0 * h:.4g} m, "
                f"more than the flume length {length:.4g} m"
            )
            problems.append(Problem(f"wavemaker.{key}", getattr(wavemaker, key), allowed))
            travel = 0.0
    x_lo, x_hi = profile.water_x_range
    z_lo = float(profile.bed[:, 1].min())
    fluid = ((x_hi - x_lo) / dx + 2.0) * ((profile.still_water_level - z_lo) / dx + 2.0)
    segments = np.diff(profile.bed, axis=0)
    outline = float(np.hypot(segments[:, 0], segments[:, 1]).sum())
    outline += 2.0 * max(0.0, profile.wall_top - z_lo) + travel
    estimate = fluid + outline / dx * wall_layers(case, h, dx)
    if not estimate <= MAX_PARTICLES:
        allowed = (
            f"at least about {dx * math.sqrt(estimate / MAX_PARTICLES):.3g} m: this flume "
            f"would take about {estimate:.3g} particles, the most is {MAX_PARTICLES:,}"
        )
        problems.append(Problem("numerics.particle_spacing", dx, allowed))
        return problems
    g = case.fluid.gravity
    c0 = case.fluid.sound_speed_coefficient * math.sqrt(g * H_ref)
    if not c0 < math.inf:
        problems.append(Problem("fluid.gravity", g, "smaller: the sound speed overflows"))
        return problems
    dt = case.numerics.cfl * min(math.sqrt(h / g), h / c0 if c0 > 0.0 else math.inf)
    steps = case.run.duration / dt if dt > 0.0 else math.inf
    if not steps <= MAX_STEPS:
        allowed = (
            f"at most {MAX_STEPS * dt:.4g} s: with the estimated time step {dt:.3g} s this run "
            f"would take {steps:.3g} steps, the most is {MAX_STEPS:,} (or raise numerics.cfl)"
        )
        problems.append(Problem("run.duration", case.run.duration, allowed))
    return problems
