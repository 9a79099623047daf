"""sphflume.studies.pages.irregular_resolution (scripts/irregular_resolution.py)'s analysis without
a run: on the target sea itself, made at the gauges with a known loss and a known reflection, it
returns them band by band."""

from __future__ import annotations

import json
import re

import numpy as np
import pytest

from sphflume.studies.pages import irregular_resolution

AMPLITUDE_RATIO, REFLECTION = 0.8, 0.6


@pytest.fixture(scope="module")
def script():
    return irregular_resolution


def test_lossless_sea_is_the_paddle_sea_delayed_behind_its_fronts(script):
    sim = script.target_setup()
    sea = sim.motion.components
    distance = 2.0
    # the fastest component's front (shallow-water speed at most) has not arrived
    assert script.lossless_sea(sim, np.array([0.5]), distance)[0] == 0.0
    # long after the slowest front has passed, every component is there, delayed by k x
    from sphflume.wavemaker.theory import wavenumber

    t = np.array([60.0, 61.3])
    k = np.array([wavenumber(1.0 / f, sim.case.flume.water_depth) for f in sea.frequency])
    expected = np.cos(np.multiply.outer(t, sea.omega) - k * distance + sea.phase) @ sea.amplitude
    np.testing.assert_allclose(script.lossless_sea(sim, t, distance), expected, atol=1e-12)


def test_analysis_returns_a_known_loss_and_reflection(script, tmp_path):
    script.synthetic_gauges(tmp_path / "run", AMPLITUDE_RATIO, REFLECTION)
    result = script.analyse(tmp_path / "run")
    assert set(result["arrays"]) == {"0.5 L", "1 L"}
    for entry in result["arrays"].values():
        # what the split resolves in the runs' 43 s window of 12 s segments: the incident
        # sea's energy within 10 % band by band and its Hm0 within 1 %; the reflected sea's
        # within 20 % (its short components' fronts reach the 1 L array only 14-19 s in)
        np.testing.assert_allclose(entry["incident_over_target"], AMPLITUDE_RATIO**2, rtol=0.10)
        np.testing.assert_allclose(
            entry["reflected_over_target"], (AMPLITUDE_RATIO * REFLECTION) ** 2, rtol=0.20
        )
        assert entry["incident_hm0_m"] == pytest.approx(
            AMPLITUDE_RATIO * entry["target_hm0_m"], rel=0.01
        )


def test_page_lists_runs_not_made(script, tmp_path, monkeypatch):
    monkeypatch.setattr(script, "KEPT", tmp_path / "kept")
    monkeypatch.setattr(script, "OUT", tmp_path / "out")
    script.synthetic_gauges(tmp_path / "long", AMPLITUDE_RATIO, REFLECTION)
    (tmp_path / "long" / "summary.json").write_text(
        json.dumps(
            {
                "status": "completed",
                "particle_spacing_m": 0.02,
                "particles": {"total": 5120},
                "steps": 100,
                "simulated_time_s": 32.0,
                "wall_time_s": 10.0,
                "wave_analysis": [
                    {"window": {"t_start_s": 4.6, "t_end_s": 48.0}, "spectrum": {"segment_s": 14.0}}
                ],
            }
        )
    )
    (tmp_path / "long" / "script_run.json").write_text(json.dumps({"commit": "abc1234"}))
    monkeypatch.setattr(script, "LONG_RUN", tmp_path / "long")
    text = script.page()
    assert "| dx0.015 | not run |" in text
    # the segment table: every length that fits the 43 s window, the summary's own named
    rows = re.findall(
        r"^\| ([\d.]+)( \(the summary's\))? \| .* \| ([\d.]+) \| [\d.]+ \|$", text, re.M
    )
    assert [float(seconds) for seconds, *_ in rows] == [8.0, 12.0, 14.0, 16.0, 20.0, 40.0]
    assert [bool(own) for _, own, _ in rows] == [False, False, True, False, False, False]
    # a lossless flume's sea scaled by 0.8 is 0.8 of its target whatever the segments
    np.testing.assert_allclose([float(ratio) for *_, ratio in rows], AMPLITUDE_RATIO, rtol=0.02)
    assert "| 130 s run, dx 0.02 | 0.02 | 3.0 | 5,120 |" in text
    # the cost row, a row per array, a row per array of the missing energy's shares, the way's
    assert text.count("| 130 s run, dx 0.02 |") == 6
    # 1 - 0.8^2 of the energy lacking, to the split's own error in this window
    (lacking,) = re.findall(r"\| 130 s run, dx 0\.02 \| 1 L \| ([0-9.]+)% \|", text)
    assert float(lacking) / 100 == pytest.approx(1 - AMPLITUDE_RATIO**2, abs=0.03)
    assert "| the analysis on a lossless flume |" in text
