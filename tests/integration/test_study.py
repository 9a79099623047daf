"""`sphflume study` end to end: the dam break at three coarse spacings to T* = 3, the surge
front (fluid_extent.x_max_m) against the case's Martin & Moyce reference; the page's numbers are
checked against the runs' summaries. And the refusals of a study that cannot be made."""

from __future__ import annotations

import json
import os
import subprocess
import sys
from pathlib import Path

import matplotlib.image
import pytest
from typer.testing import CliRunner

from sphflume.cli import app
from sphflume.studies.resolution import richardson

CASES = Path(__file__).resolve().parents[2] / "cases"
DAM_BREAK = CASES / "dam_break.toml"
SPACINGS = (0.0071, 0.0052, 0.0038)
SWEEP = "numerics.particle_spacing=" + ",".join(map(str, SPACINGS))
REFERENCE = 0.2081  # cases/dam_break.toml [reference]
EXIT_INVALID = 2

runner = CliRunner()


@pytest.fixture(scope="module")
def study(tmp_path_factory):
    out = tmp_path_factory.mktemp("study")
    env = dict(os.environ, NUMBA_NUM_THREADS="1")
    command = [sys.executable, "-m", "sphflume", "study", str(DAM_BREAK), "--sweep", SWEEP]
    command += ["--quantity", "fluid_extent.x_max_m", "--out", str(out), "--jobs", "1"]
    command += ["--set", "output.snapshot_interval=0.05"]
    done = subprocess.run(command, env=env, capture_output=True, text=True, timeout=600)
    assert done.returncode == 0, done.stderr
    return out, done


def summaries(out: Path) -> dict[float, dict]:
    found = {}
    for path in out.glob("*/summary.json"):
        summary = json.loads(path.read_text())
        found[summary["particle_spacing_m"]] = summary
    return found


def test_the_study_writes_its_page_record_and_plot(study) -> None:
    out, done = study
    assert "dam_break: extrapolated fluid_extent.x_max_m = " in done.stdout
    for name in ("STUDY.md", "study.json", "study_error_vs_wall_time.png", "batch.csv"):
        assert (out / name).exists(), name
    assert matplotlib.image.imread(out / "study_error_vs_wall_time.png").shape[0] > 100


def test_the_page_numbers_are_the_runs_numbers(study) -> None:
    out, _ = study
    runs = summaries(out)
    assert sorted(runs) == sorted(SPACINGS)
    data = json.loads((out / "study.json").read_text())
    item = data["cases"]["dam_break"]
    assert item["against"] == "reference" and item["reference"]["value"] == REFERENCE
    page = (out / "STUDY.md").read_text()
    for row in item["runs"]:
        summary = runs[row["dx_m"]]
        front = summary["fluid_extent"]["x_max_m"]
        assert summary["simulated_time_s"] == pytest.approx(0.1619)
        assert row["value"] == front
        assert row["error"] == pytest.approx((front - REFERENCE) / REFERENCE)
        assert row["wall_time_s"] == summary["wall_time_s"]
        line = f"| dam_break | {row['dx_m']:g} | "
        assert f"{line}" in page and f"| {front:.5g} | {row['error']:+.2%} | reference |" in page
    fronts = [runs[dx]["fluid_extent"]["x_max_m"] for dx in SPACINGS]
    expected = richardson(SPACINGS, fronts)
    assert item["extrapolation"]["value"] == pytest.approx(expected.value)
    assert item["extrapolation"]["order"] == pytest.approx(expected.order)
    change = (fronts[2] - fronts[1]) / fronts[2]
    assert item["target"]["change"] == pytest.approx(change)
    assert item["target"]["limit"] == 0.05
    assert "Martin & Moyce (1952)" in page and "surge front position" in page
    beyond = (expected.value - REFERENCE) / REFERENCE
    assert f"the extrapolated value against the reference: {beyond:+.2%}" in page
    assert data["machine"]["cpu"] and data["commit"]


def test_a_second_call_runs_nothing_again(study) -> None:
    out, _ = study
    before = (out / "study.json").read_text()
    result = runner.invoke(
        app,
        [
            "study",
            str(DAM_BREAK),
            "--sweep",
            SWEEP,
            "--quantity",
            "fluid_extent.x_max_m",
            "--out",
            str(out),
            "--set",
            "output.snapshot_interval=0.05",
        ],
    )
    assert result.exit_code == 0, result.output
    assert "3 done earlier, 0 to run" in result.output
    again = json.loads((out / "study.json").read_text())["cases"]["dam_break"]
    first = json.loads(before)["cases"]["dam_break"]
    assert again["extrapolation"] == first["extrapolation"]
    numbers = ("dx_m", "value", "error", "wall_time_s")
    assert [[r[k] for k in numbers] for r in again["runs"]] == [
        [r[k] for k in numbers] for r in first["runs"]
    ]


@pytest.mark.parametrize(
    ("args", "expected"),
    [
        (["--quantity", "gauge:toe:height"], "no gauge named 'toe' (the case's gauges: none)"),
        (["--quantity", "gauge:toe"], "a gauge quantity is gauge:NAME:height"),
        (["--quantity", "q_star"], "the case has no overtopping line"),
        (["--target", "150%"], "--target '150%': a target between 0 and 100 %"),
    ],
)
def test_a_study_that_cannot_be_made_is_refused(tmp_path, args, expected) -> None:
    result = runner.invoke(
        app, ["study", str(DAM_BREAK), "--sweep", SWEEP, "--out", str(tmp_path), *args]
    )
    assert result.exit_code == EXIT_INVALID
    assert expected in result.stderr, result.stderr
    assert not (tmp_path / "STUDY.md").exists()


def test_a_study_sweeps_spacings_and_needs_a_quantity(tmp_path) -> None:
    result = runner.invoke(
        app, ["study", str(DAM_BREAK), "--sweep", "numerics.cfl=0.2,0.1", "--out", str(tmp_path)]
    )
    assert result.exit_code == EXIT_INVALID
    assert "a study sweeps numerics.particle_spacing over two or more values" in result.stderr
    tank = CASES / "hydrostatic_tank.toml"
    result = runner.invoke(app, ["study", str(tank), "--sweep", SWEEP, "--out", str(tmp_path)])
    assert result.exit_code == EXIT_INVALID
    assert "--quantity: give one" in result.stderr
