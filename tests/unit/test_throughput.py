"""validate's wall-time estimate: from the speeds of runs recorded on this machine (median,
same integrator, same threads where recorded) or from a short calibration; always labelled."""

from __future__ import annotations

import json
import os
from pathlib import Path

import pytest
from typer.testing import CliRunner

from sphflume.case.io import read_case
from sphflume.cli import app
from sphflume.runtime import throughput
from sphflume.simulation.calibrate import CALIBRATION_STEPS

runner = CliRunner()


@pytest.fixture
def record(tmp_path, monkeypatch) -> Path:
    path = tmp_path / "throughput.json"
    monkeypatch.setenv(throughput.FILE_ENVIRONMENT, str(path))
    return path


def summary(rate: float, threads: int = 1, steps: int = 1000, wall: float = 10.0, **kw) -> dict:
    return {
        "status": "completed",
        "case": "c",
        "steps": steps,
        "wall_time_s": wall,
        "threads": threads,
        "particles": {"total": 1000},
        "particle_steps_per_s": rate,
        **kw,
    }


def test_only_completed_runs_long_enough_to_measure_are_recorded(record) -> None:
    throughput.record_run(summary(1e6, steps=100), "leapfrog")
    throughput.record_run(summary(1e6, wall=1.0), "leapfrog")
    throughput.record_run(summary(1e6, status="unstable"), "leapfrog")
    assert throughput.read_records() == []
    throughput.record_run(summary(1e6), "leapfrog")
    assert [r["particle_steps_per_s"] for r in throughput.read_records()] == [1e6]
    for k in range(throughput.KEPT_RECORDS + 5):
        throughput.record_run(summary(float(k + 1)), "leapfrog")
    assert len(throughput.read_records()) == throughput.KEPT_RECORDS


def test_the_estimate_is_the_median_of_the_same_integrator_and_threads(record) -> None:
    for rate, threads in ((1e6, 1), (2e6, 1), (4e6, 1), (9e6, 2)):
        throughput.record_run(summary(rate, threads), "predictor_corrector")
    throughput.record_run(summary(5e7), "leapfrog")
    estimate = throughput.from_records(10_000, 2_000, "predictor_corrector", threads=1)
    assert estimate.particle_steps_per_s == 2e6
    assert estimate.seconds == pytest.approx(10_000 * 2_000 / 2e6)
    assert "median speed of the last 3 predictor_corrector run(s)" in estimate.basis
    other = throughput.from_records(10_000, 2_000, "predictor_corrector", threads=4)
    assert other.particle_steps_per_s == 3e6  # no 4-thread run: all four
    assert throughput.from_records(10_000, 2_000, "symplectic", threads=1) is None


def test_an_unreadable_record_is_no_record(record) -> None:
    record.write_text("not json")
    assert throughput.read_records() == []
    throughput.record_run(summary(1e6), "leapfrog")
    assert len(throughput.read_records()) == 1


def test_validate_says_what_its_estimate_rests_on(record, cases_dir) -> None:
    tank = str(cases_dir / "hydrostatic_tank.toml")
    result = runner.invoke(app, ["validate", tank, "--json"])
    assert json.loads(result.stdout)["wall_time_estimate"] is None
    assert "none yet" in runner.invoke(app, ["validate", tank]).stdout
    integrator = read_case(tank).numerics.integrator  # the estimate is of runs of the same
    for rate in (1e6, 3e6, 2e6):
        for threads in (1, 2):
            throughput.record_run(summary(rate, threads), integrator)
    info = json.loads(runner.invoke(app, ["validate", tank, "--json"]).stdout)
    estimate = info["wall_time_estimate"]
    assert estimate["particle_steps_per_s"] == 2e6
    expected = info["particles"]["total"] * info["steps_estimate"] / 2e6
    assert estimate["seconds"] == pytest.approx(expected)
    assert "recorded on this machine" in estimate["basis"]
    assert "wall time estimate" in runner.invoke(app, ["validate", tank]).stdout


def test_calibration_times_the_case_itself(record, cases_dir) -> None:
    os.environ.setdefault("NUMBA_NUM_THREADS", "1")
    tank = str(cases_dir / "hydrostatic_tank.toml")
    result = runner.invoke(app, ["validate", tank, "--calibrate", "--json"])
    assert result.exit_code == 0, result.output
    info = json.loads(result.stdout)
    estimate = info["wall_time_estimate"]
    assert estimate["particle_steps_per_s"] > 1e4
    assert f"{CALIBRATION_STEPS} steps of this case" in estimate["basis"]
    assert throughput.read_records() == []  # a calibration is not a run
