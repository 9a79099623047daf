"""sphflume.studies.pages.irregular_overtopping (scripts/irregular_overtopping.py)'s page from a
sea run's summary, without a run: the toe's incident sea, q, Q*, Pov and EurOtop side by side,
and a row for each run not made yet."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from sphflume.studies.pages import irregular_overtopping


@pytest.fixture(scope="module")
def script():
    return irregular_overtopping


def _summary(status: str = "completed") -> dict:
    waves = [{"wave": n, "complete": n < 100, "overtopped_volume_m2": 0.01} for n in range(101)]
    return {
        "status": status,
        "particle_spacing_m": 0.1,
        "particles": {"total": 6000},
        "simulated_time_s": 460.0 if status == "completed" else 120.0,
        "wall_time_s": 4000.0,
        "wave_analysis": [
            {"name": "offshore", "target": {"hm0_m": 1.0}},
            {
                "name": "toe",
                "target": {"hm0_m": 1.0},
                "split": {"reflection_coefficient": 0.41},
            },
        ],
        "overtopping": {
            "window": {"t_start_s": 20.0, "t_end_s": 460.0},
            "sea": {"hm0_m": 0.8, "tm_minus_1_0_s": 4.3, "source": "incident sea at the toe"},
            "mean_discharge_m2_s": 0.05,
            "q_star": 0.0178,
            "pov": 0.35,
            "eurotop_2018_q_star": 0.0089,
            "waves": waves,
        },
    }


def _write(folder: Path, summary: dict) -> None:
    folder.mkdir(parents=True)
    (folder / "summary.json").write_text(json.dumps(summary), encoding="utf-8")
    (folder / "script_run.json").write_text(json.dumps({"commit": "abc1234"}), encoding="utf-8")


def test_page_sets_q_star_beside_eurotop_from_the_incident_sea_at_the_toe(
    script, tmp_path, monkeypatch
):
    monkeypatch.setattr(script, "KEPT", tmp_path / "kept")
    monkeypatch.setattr(script, "OUT", tmp_path / "out")
    _write(tmp_path / "kept" / "saville1", _summary())
    text = script.page()
    (row,) = [line for line in text.splitlines() if line.startswith("| saville1 |")]
    cells = [cell.strip() for cell in row.strip("|").split("|")]
    assert cells[6:] == [
        "20-460",
        "100",
        "0.800 (-20%)",
        "4.30",
        "0.41",
        "0.05",
        "0.0178",
        "0.35",
        "0.0089",
        "2",
    ]
    assert "| lnec | not run |" in text


def test_page_says_where_an_interrupted_run_stopped(script, tmp_path, monkeypatch):
    monkeypatch.setattr(script, "KEPT", tmp_path / "kept")
    monkeypatch.setattr(script, "OUT", tmp_path / "out")
    early = _summary("interrupted")
    early["overtopping"]["q_star"] = None  # nothing measured yet
    _write(tmp_path / "out" / "lnec", early)
    text = script.page()
    (row,) = [line for line in text.splitlines() if line.startswith("| lnec |")]
    assert "interrupted at t = 120.0 s" in row
    assert "0.800" not in row
    (header,) = [line for line in text.splitlines() if line.startswith("| run |")]
    assert row.count("|") == header.count("|")


def test_a_run_stopped_after_its_waves_shows_them_and_where_it_stopped(
    script, tmp_path, monkeypatch
):
    """A sea stopped with the session, its files kept: the page shows what it measured over
    its window, and that it was stopped, also in a checkout without runs/."""
    monkeypatch.setattr(script, "KEPT", tmp_path / "kept")
    monkeypatch.setattr(script, "OUT", tmp_path / "out")
    _write(tmp_path / "kept" / "lnec", _summary("interrupted"))
    text = script.page()
    (row,) = [line for line in text.splitlines() if line.startswith("| lnec |")]
    cells = [cell.strip() for cell in row.strip("|").split("|")]
    assert cells[6] == "20-460 (interrupted at t = 120.0 s)"
    assert cells[8:10] == ["0.800 (-20%)", "4.30"]
    (header,) = [line for line in text.splitlines() if line.startswith("| run |")]
    assert row.count("|") == header.count("|")


def test_the_page_shows_the_run_that_reached_further(script, tmp_path, monkeypatch):
    """A rerun in runs/ stopped short of a kept stopped run does not take its row."""
    monkeypatch.setattr(script, "KEPT", tmp_path / "kept")
    monkeypatch.setattr(script, "OUT", tmp_path / "out")
    longer = _summary("interrupted") | {"simulated_time_s": 355.0}
    _write(tmp_path / "kept" / "lnec", longer)
    _write(tmp_path / "out" / "lnec", _summary("interrupted") | {"simulated_time_s": 86.0})
    assert script.folder("lnec") == tmp_path / "kept" / "lnec"
    assert "interrupted at t = 355.0 s" in script.page()
    (tmp_path / "out" / "lnec" / "summary.json").write_text(
        json.dumps(_summary("interrupted") | {"simulated_time_s": 360.0}), encoding="utf-8"
    )
    assert script.folder("lnec") == tmp_path / "out" / "lnec"


def test_the_committed_page_has_each_kept_runs_row(script):
    """A kept run's row on the committed page is what its kept summary gives (the page and the
    kept series cannot drift apart)."""
    committed = script.PAGE.read_text(encoding="utf-8").splitlines()
    kept = [name for name in script.RUNS if (script.KEPT / name / "summary.json").exists()]
    assert kept, "no kept run: the page shows nothing measured"
    for name in kept:
        assert script.run_row(name, script.KEPT / name) in committed
