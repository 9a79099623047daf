"""An irregular sea end to end: the piston_spectrum wavemaker and [[wave_analysis]] through
validate (keyed errors, exit 2, warnings) and a short run (the summary's wave_analysis block)."""

from __future__ import annotations

import json
import tomllib
from pathlib import Path

import numpy as np
import pytest
import tomli_w
from typer.testing import CliRunner

import sphflume
from sphflume.analysis.report import write_report
from sphflume.cli import app

DATA = Path(__file__).resolve().parents[1] / "data"
EXIT_INVALID = 2
runner = CliRunner()


def _case(tmp_path: Path, edit=None) -> Path:
    data = tomllib.loads((DATA / "irregular_flume.toml").read_text(encoding="utf-8"))
    if edit is not None:
        edit(data)
    path = tmp_path / "sea.toml"
    path.write_text(tomli_w.dumps(data), encoding="utf-8")
    return path


def _validate(path: Path) -> tuple[int, str, str]:
    result = runner.invoke(app, ["validate", str(path), "--json"])
    assert "Traceback" not in result.output
    return result.exit_code, result.stdout, result.stderr


def test_an_irregular_sea_validates_and_says_what_it_is(tmp_path: Path) -> None:
    code, stdout, stderr = _validate(_case(tmp_path))
    assert code == 0, stderr
    facts = json.loads(stdout)["waves"]["facts"]
    assert facts[0].startswith("an irregular sea: JONSWAP gamma = 3.3")
    assert "seed 0" in facts[0] and "repeating after" in facts[0]


@pytest.mark.parametrize(
    ("edit", "expected"),
    [
        (
            lambda d: d["wavemaker"].update(frequency_range=[1.2, 3.0]),
            "wavemaker.frequency_range = [1.2, 3.0]: low < 1 < high",
        ),
        (
            lambda d: d["wavemaker"].update(gamma=0.5),
            "wavemaker.gamma = 0.5: Input should be greater than or equal to 1",
        ),
        (
            lambda d: d["wave_analysis"][0].update(gauges=["a1", "nowhere"]),
            "wave_analysis.0.gauges = ['a1', 'nowhere']: names of gauges of the case",
        ),
        (
            lambda d: d["wave_analysis"][0].update(gauges=["a1", "a1"]),
            "wave_analysis.0.gauges = ['a1', 'a1']: each gauge once",
        ),
    ],
)
def test_bad_seas_and_analyses_are_refused_with_their_key(tmp_path, edit, expected) -> None:
    code, stdout, stderr = _validate(_case(tmp_path, edit))
    assert code == EXIT_INVALID and stdout == ""
    assert any(line.startswith(f"  - {expected}") for line in stderr.splitlines()), stderr


def test_an_array_at_a_singular_spacing_is_warned_of(tmp_path: Path) -> None:
    def half_wavelength_apart(data: dict) -> None:
        data["gauges"][1]["x"] = data["gauges"][0]["x"] + 0.968  # L / 2 at Tp = 1.2 s
        data["gauges"][2]["x"] = data["gauges"][0]["x"] + 1.936

    code, stdout, stderr = _validate(_case(tmp_path, half_wavelength_apart))
    assert code == 0, stderr
    warnings = json.loads(stdout)["waves"]["warnings"]
    assert any("wave_analysis 'array'" in w and "singular" in w for w in warnings), warnings


def test_a_short_run_reports_the_sea_at_its_gauges(tmp_path: Path) -> None:
    """Eight peak periods at a coarse dx: the block is there with its settings and numbers of
    the right size (the sea itself is checked by tests/validation/test_irregular_flume.py)."""
    path = _case(tmp_path)
    out = tmp_path / "out"
    result = sphflume.run(
        path, out, overrides=["run.duration=9.6", "numerics.particle_spacing=0.05"], threads=1
    )
    assert result.summary["status"] == "completed"
    (entry,) = json.loads((out / "summary.json").read_text())["wave_analysis"]
    assert entry["name"] == "array" and entry["gauges"] == ["a1", "a2", "a3"]
    assert entry["target"] == {"hm0_m": 0.06, "tp_s": 1.2, "gamma": 3.3}
    # the ramp, then c_g's travel to the farthest gauge
    assert entry["window"]["t_start_s"] == pytest.approx(2 * 1.2 + 2.523 / 1.122, rel=0.01)
    # a window shorter than 20 Tp is one segment
    assert entry["spectrum"]["window"] == "hann" and entry["spectrum"]["segments"] == 1
    spectral = entry["statistics"]["a1"]["spectral"]
    assert 0.02 < spectral["hm0"] < 0.1
    assert entry["statistics"]["a1"]["zero_crossing"]["waves"] >= 2
    assert set(entry["split"]) >= {"incident", "reflected", "reflection_coefficient"}
    assert (out / "paddle.csv").exists()  # the sea's paddle absorbs by default
    # reanalyse rewrites the block from gauges.csv (no overtopping line here), the same
    summary_path = out / "summary.json"
    summary = json.loads(summary_path.read_text())
    summary["wave_analysis"] = None
    summary_path.write_text(json.dumps(summary))
    printed = runner.invoke(app, ["reanalyse", str(out)])
    assert printed.exit_code == 0, printed.output
    assert "wave analysis array at a1: Hm0 = " in printed.stdout and "Kr = " in printed.stdout
    assert json.loads(summary_path.read_text())["wave_analysis"] == [entry]
    # and report draws its spectra beside the target sea
    written, _ = write_report(out, snapshots=1)
    assert out / "report" / "spectrum_array.png" in written


def _series_case(tmp_path: Path, file: str) -> Path:
    def replay(data: dict) -> None:
        data["wavemaker"] = {
            "kind": "piston_series",
            "file": file,
            "significant_wave_height": 0.06,
            "peak_period": 1.2,
        }

    return _case(tmp_path, replay)


def test_a_replayed_signal_is_read_from_the_case_files_folder(tmp_path: Path) -> None:
    from sphflume.wavemaker.sea_state import sea_components

    sea = sea_components(0.06, 1.2, 3.3, (0.5, 3.0), 300, 4)
    t = np.arange(0.0, sea.repeat_time, 0.02)
    (tmp_path / "signals").mkdir()
    np.savetxt(
        tmp_path / "signals" / "sea.csv",
        np.column_stack([t, sea.elevation(t)]),
        delimiter=",",
        header="t,eta",
        comments="",
    )
    code, stdout, stderr = _validate(_series_case(tmp_path, "signals/sea.csv"))
    assert code == 0, stderr
    facts = json.loads(stdout)["waves"]["facts"]
    assert "the elevation signal of" in facts[0] and str(tmp_path / "signals") in facts[0]
    code, stdout, stderr = _validate(_series_case(tmp_path, "signals/none.csv"))
    assert code == EXIT_INVALID
    assert any(
        line.startswith(f"  - wavemaker.file = '{tmp_path / 'signals' / 'none.csv'}': a CSV file")
        and "cannot read it" in line
        for line in stderr.splitlines()
    ), stderr
