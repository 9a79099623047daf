"""The overtopping block of an irregular sea (diagnostics.sea_overtopping) on synthetic series
in the shipped LNEC irregular case: q over the window, Q* and EurOtop 2018 from the incident
sea at the toe array, per-wave volumes and Pov."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest

from sphflume.analysis.spectral import spectral_statistics, welch_spectrum
from sphflume.build.setup import build_setup
from sphflume.case.io import read_case
from sphflume.output.series import CsvSeries
from sphflume.probes.overtopping import eurotop_2018
from sphflume.probes.recorder import line_summary
from sphflume.wavemaker.sea_state import sea_components
from sphflume.wavemaker.theory import wavenumber

CASE = Path(__file__).resolve().parents[2] / "cases" / "lnec_seawall_irregular.toml"
HM0, TP = 0.2, 3.79


def _gauges(tmp_path: Path, setup, names, reflection=0.3) -> CsvSeries:
    """An incident JONSWAP sea and its reflection at the toe gauges (depth of the array)."""
    x = {g.name: g.x for g in setup.case.gauges}
    depth = float(np.mean([setup.profile.water_depth_at(x[n]) for n in names]))
    sea = sea_components(HM0, TP, 3.3, (0.5, 3.0), 400, 3)
    k = np.array([wavenumber(1 / f, depth) for f in sea.frequency])
    t = np.arange(0.0, 420.0, 0.05)
    theta = np.multiply.outer(t, sea.omega) + sea.phase
    columns = {"t": t}
    for name in names:
        incident = np.cos(theta - k * x[name]) @ sea.amplitude
        reflected = reflection * np.cos(theta + k * x[name] + 0.7) @ sea.amplitude
        columns[name] = incident + reflected
        if name == names[0]:
            first_incident = incident
    series = CsvSeries(tmp_path / "gauges.csv", list(columns), "synthetic")
    series.extend(np.column_stack(list(columns.values())))
    return series, first_incident


def test_a_sea_takes_eurotop_and_q_star_from_the_incident_sea_at_the_toe(tmp_path) -> None:
    setup = build_setup(read_case(CASE, ["run.duration=420.0"]))
    gauges, incident = _gauges(tmp_path, setup, ["toe", "toe_b", "toe_c"])
    t = gauges.column("t")
    volume = 1e-3 * t  # a steady q of 1e-3 m^2/s
    line = np.column_stack([t, volume, np.gradient(volume, t)])
    block = line_summary(setup, line, gauges)
    sea = block["sea"]
    assert sea["source"].startswith("incident sea at the toe array")
    # the incident sea's Hm0 over the window, against that of the incident record alone
    window = block["window"]
    inside = (t >= window["t_start_s"]) & (t <= window["t_end_s"])
    spectrum = welch_spectrum(t[inside], incident[inside], 20 * TP)
    expected = spectral_statistics(spectrum, (0.5 / TP, 3.0 / TP))
    assert sea["hm0_m"] == pytest.approx(expected.hm0, rel=0.02)
    assert sea["tm_minus_1_0_s"] == pytest.approx(expected.tm_minus_1_0, rel=0.02)
    assert block["mean_discharge_m2_s"] == pytest.approx(1e-3, rel=1e-6)
    assert block["q_star"] == pytest.approx(1e-3 / math.sqrt(9.81 * sea["hm0_m"] ** 3))
    shape = setup.case.flume.shape
    assert block["eurotop_2018_q_star"] == pytest.approx(
        eurotop_2018(
            sea["hm0_m"], sea["tm_minus_1_0_s"], shape.structure_slope, shape.crest_freeboard
        )
    )
    assert "eq. 5.10" in block["eurotop_2018_formula"]
    # every wave carries q * its period across the line: all overtop
    assert len(block["waves"]) > 80
    assert block["pov"] == 1.0 and block["overtopping_waves"] == len(block["waves"]) - 1
    complete = [w for w in block["waves"] if w["complete"]]
    wave = complete[10]
    assert wave["overtopped_volume_m2"] == pytest.approx(
        1e-3 * (wave["t_end_s"] - wave["t_start_s"]), rel=1e-6
    )


def test_without_a_toe_analysis_the_target_sea_is_taken_and_said(tmp_path) -> None:
    setup = build_setup(read_case(CASE, ["run.duration=420.0", "wave_analysis=[]"]))
    t = np.arange(0.0, 420.0, 0.1)
    volume = np.where(t > 200.0, 0.05, 0.0)  # one overtopping, within the window
    line = np.column_stack([t, volume, np.gradient(volume, t)])
    block = line_summary(setup, line, None)
    assert block["sea"]["hm0_m"] == 0.40
    assert block["sea"]["tm_minus_1_0_s"] == pytest.approx(3.79 / 1.1)
    assert "the target sea at the paddle" in block["sea"]["source"]
    assert block["pov"] is None
    t0 = block["window"]["t_start_s"]
    assert block["mean_discharge_m2_s"] == pytest.approx(0.05 / (420.0 - 0.1 - t0), rel=1e-3)
    with pytest.raises(ValueError, match="a window of waves is for regular waves"):
        line_summary(setup, line, None, waves=(2, 20))


def test_a_window_of_waves_runs_from_up_crossing_to_up_crossing(tmp_path) -> None:
    from sphflume.analysis.wave_analysis import wave_analysis_block
    from sphflume.analysis.waves import up_crossings

    analysis = 'wave_analysis=[{name="toe", gauges=["toe"], start=20.0, waves=[3, 50]}]'
    setup = build_setup(read_case(CASE, ["run.duration=420.0", analysis]))
    gauges, _ = _gauges(tmp_path, setup, ["toe", "toe_b", "toe_c"])
    (entry,) = wave_analysis_block(setup, gauges)
    t, eta = gauges.column("t"), gauges.column("toe")
    crossings = up_crossings(t[t >= 20.0], eta[t >= 20.0])
    assert entry["window"]["t_start_s"] == pytest.approx(crossings[2])
    assert entry["window"]["t_end_s"] == pytest.approx(crossings[50])
    assert entry["window"]["waves"] == [3, 50]
    assert entry["statistics"]["toe"]["zero_crossing"]["waves"] == 48
    too_many = 'wave_analysis=[{name="toe", gauges=["toe"], waves=[3, 5000]}]'
    setup = build_setup(read_case(CASE, ["run.duration=420.0", too_many]))
    (entry,) = wave_analysis_block(setup, gauges)
    assert "the window needs 5000" in entry["error"]


def test_a_run_stopped_before_the_window_gets_an_error_not_a_traceback(tmp_path) -> None:
    """A run that went unstable at t = 4 s, before the window's start: its summary says so."""
    from sphflume.analysis.wave_analysis import wave_analysis_block

    setup = build_setup(read_case(CASE, ["run.duration=420.0"]))
    early = CsvSeries(tmp_path / "early.csv", ["t", "toe", "toe_b", "toe_c"], "synthetic")
    t = np.arange(0.0, 4.0, 0.05)
    early.extend(np.column_stack([t, 0.01 * np.sin(t), 0.01 * np.cos(t), 0.0 * t]))
    (entry,) = wave_analysis_block(setup, early)
    assert entry["error"].startswith("the record ends at t = 3.95 s, before the window")
    assert "window" not in entry  # no window that ends before it starts
    t = early.column("t")
    volume = 0.0 * t
    block = line_summary(setup, np.column_stack([t, volume, volume]), early)
    assert "target sea" in block["sea"]["source"]
