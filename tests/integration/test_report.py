"""`sphflume report` on a tiny Saville run: every plot is a PNG, a running case (no summary yet)
still gets its plots, an empty folder is a clear error."""

from __future__ import annotations

import shutil
from pathlib import Path

import matplotlib.image
import pytest
from typer.testing import CliRunner

import sphflume
from sphflume.analysis.report import ReportError, write_report
from sphflume.cli import app

CASES = Path(__file__).resolve().parents[2] / "cases"
TINY = [
    "numerics.particle_spacing=0.2",
    "run.duration=0.3",
    "output.snapshot_interval=0.1",
    "output.probe_interval=0.01",
    "pressure_probes=[{name = 'crest', x = 28.4, z = 3.55}]",
]

runner = CliRunner()


@pytest.fixture(scope="module")
def tiny_run(tmp_path_factory) -> Path:
    out = tmp_path_factory.mktemp("saville")
    result = sphflume.run(CASES / "saville" / "config1.toml", out, overrides=TINY, threads=1)
    assert result.summary["status"] == "completed"
    return out


def assert_png(path: Path) -> None:
    image = matplotlib.image.imread(path)
    assert image.ndim == 3 and image.shape[0] > 200 and image.shape[1] > 400


def test_report_plots_every_output(tiny_run, tmp_path) -> None:
    result = runner.invoke(
        app, ["report", str(tiny_run), "--out", str(tmp_path), "--color", "speed"]
    )
    assert result.exit_code == 0, result.output
    names = {"gauges.png", "pressure.png", "overtopping.png", "snapshots_speed.png"}
    assert {path.name for path in tmp_path.iterdir()} == names
    for name in names:
        assert_png(tmp_path / name)
        assert f"wrote {tmp_path / name}" in result.stdout


def test_a_running_case_gets_its_plots_and_a_note(tiny_run, tmp_path) -> None:
    running = tmp_path / "running"
    shutil.copytree(tiny_run, running, ignore=shutil.ignore_patterns("summary.json", "report"))
    written, notes = write_report(running, snapshots=2, x_range=(20.0, 30.0))
    assert {path.name for path in written} == {
        "gauges.png",
        "pressure.png",
        "overtopping.png",
        "snapshots_pressure.png",
    }
    assert all(path.parent == running / "report" for path in written)
    assert any("no summary.json" in note for note in notes)


def test_an_empty_folder_is_a_clear_error(tmp_path) -> None:
    with pytest.raises(ReportError, match="holds no run outputs"):
        write_report(tmp_path)
    result = runner.invoke(app, ["report", str(tmp_path)])
    assert result.exit_code == 2
    assert "holds no run outputs" in result.stderr
    result = runner.invoke(app, ["report", str(tmp_path), "--x-range", "1"])
    assert result.exit_code == 2 and "--x-range" in result.stderr


def test_snapshots_at_chosen_instants(tiny_run, tmp_path, monkeypatch) -> None:
    from sphflume.analysis import report as report_module

    picked = []
    original = report_module._read_snapshot
    monkeypatch.setattr(
        report_module, "_read_snapshot", lambda path: picked.append(path.name) or original(path)
    )
    result = runner.invoke(
        app, ["report", str(tiny_run), "--out", str(tmp_path), "--times", "0.12,0.29"]
    )
    assert result.exit_code == 0, result.output
    assert picked == ["particles_000001.vtu", "particles_000003.vtu"]
    result = runner.invoke(app, ["report", str(tiny_run), "--times", "a,b"])
    assert result.exit_code == 2 and "--times" in result.stderr
