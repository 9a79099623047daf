"""Checkpoints and resume: an interrupted run continued with --resume ends exactly where an
uninterrupted one does; a killed run leaves files that parse; an unstable run stops with a
diagnosis. All runs single-threaded (bit-identity holds at a fixed thread count)."""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import h5py
import meshio
import numpy as np
import pytest

import sphflume
from sphflume.output.series import CsvSeries
from sphflume.output.vtu import read_pvd
from sphflume.simulation.checkpoint import read_checkpoint

SERIES = ("gauges.csv", "pressure.csv", "overtopping.csv")


def command(case: Path, out: Path, *extra: str) -> list[str]:
    return [sys.executable, "-m", "sphflume", "run", str(case), "--out", str(out), *extra]


def run_cli(case: Path, out: Path, *extra: str) -> subprocess.CompletedProcess:
    env = dict(os.environ, NUMBA_NUM_THREADS="1")
    return subprocess.run(
        command(case, out, *extra), env=env, capture_output=True, text=True, timeout=600
    )


def as_from_a_terminal() -> None:
    """A child's signal dispositions as a terminal gives them: a suite started in the
    background (``nohup``, ``&``) has SIGHUP or SIGINT ignored, and children inherit that."""
    for signum in (signal.SIGINT, signal.SIGHUP):
        signal.signal(signum, signal.SIG_DFL)


def start_and_signal(case: Path, out: Path, signum: int, when, *extra: str) -> int:
    """Start a run, wait until ``when(out)`` holds, send ``signum``; the exit code."""
    env = dict(os.environ, NUMBA_NUM_THREADS="1")
    process = subprocess.Popen(
        command(case, out, *extra),
        env=env,
        stdout=subprocess.DEVNULL,
        stderr=subprocess.DEVNULL,
        preexec_fn=as_from_a_terminal,
    )
    deadline = time.monotonic() + 300
    while not when(out) and process.poll() is None and time.monotonic() < deadline:
        time.sleep(0.05)
    assert process.poll() is None, "the run ended before it could be signalled"
    process.send_signal(signum)
    return process.wait(timeout=300)


def has_checkpoint(out: Path) -> bool:
    return (out / "checkpoint.h5").exists()


def final_particles(out: Path) -> dict[str, np.ndarray]:
    with h5py.File(out / "checkpoint.h5", "r") as f:
        return {name: f["particles"][name][()] for name in f["particles"]}


def assert_same_run(one: Path, two: Path) -> None:
    first, second = final_particles(one), final_particles(two)
    assert first.keys() == second.keys()
    for name in first:
        np.testing.assert_array_equal(first[name], second[name], err_msg=name)
    for name in (*SERIES, "particles.pvd"):
        assert (one / name).read_text() == (two / name).read_text(), name
    snapshots = sorted(p.name for p in (one / "snapshots").glob("*.vtu"))
    assert snapshots == sorted(p.name for p in (two / "snapshots").glob("*.vtu"))
    last = (
        meshio.read(one / "snapshots" / snapshots[-1]),
        meshio.read(two / "snapshots" / snapshots[-1]),
    )
    np.testing.assert_array_equal(last[0].points, last[1].points)
    for name in ("velocity", "pressure", "density"):
        np.testing.assert_array_equal(last[0].point_data[name], last[1].point_data[name])


@pytest.fixture(scope="module")
def probes_case(data_dir) -> Path:
    return data_dir / "dam_break_probes.toml"


@pytest.fixture(scope="module")
def uninterrupted(tmp_path_factory, probes_case) -> Path:
    out = tmp_path_factory.mktemp("resume") / "uninterrupted"
    result = run_cli(probes_case, out)
    assert result.returncode == 0, result.stderr
    return out


@pytest.mark.parametrize("signum", [signal.SIGINT, signal.SIGTERM, signal.SIGHUP])
def test_signalled_run_checkpoints_and_resumes_bit_identically(
    tmp_path, probes_case, uninterrupted, signum
) -> None:
    out = tmp_path / "run"
    code = start_and_signal(probes_case, out, signum, has_checkpoint)
    assert code == 128 + signum
    summary = json.loads((out / "summary.json").read_text())
    assert summary["status"] == "interrupted" and "--resume" in summary["message"]
    stopped_at = read_checkpoint(out / "checkpoint.h5").t
    assert 0.0 < stopped_at < 0.3 and summary["simulated_time_s"] == stopped_at
    result = run_cli(probes_case, out, "--resume")
    assert result.returncode == 0, result.stderr
    summary = json.loads((out / "summary.json").read_text())
    assert summary["status"] == "completed"
    assert summary["resume"] == {"resumes": 1, "resumed_from_s": stopped_at}
    assert_same_run(uninterrupted, out)


LEAPFROG_SPS = (
    "--set",
    'numerics.integrator="leapfrog"',
    "--set",
    'viscosity={kind="laminar_sps"}',
    "--set",
    'numerics.density_treatment={kind="shepard",interval=7}',
)


def test_a_run_under_nohup_outlives_its_hang_up(tmp_path, probes_case, uninterrupted) -> None:
    """SIGHUP ignored at the start (what nohup does) stays ignored: the run completes."""
    out = tmp_path / "run"
    env = dict(os.environ, NUMBA_NUM_THREADS="1")
    process = subprocess.Popen(
        command(probes_case, out),
        env=env,
        stdout=subprocess.DEVNULL,
        stderr=subprocess.DEVNULL,
        preexec_fn=lambda: signal.signal(signal.SIGHUP, signal.SIG_IGN),
    )
    deadline = time.monotonic() + 300
    while not has_checkpoint(out) and process.poll() is None and time.monotonic() < deadline:
        time.sleep(0.05)
    process.send_signal(signal.SIGHUP)
    assert process.wait(timeout=300) == 0
    assert json.loads((out / "summary.json").read_text())["status"] == "completed"
    assert_same_run(uninterrupted, out)


def test_a_closed_stdout_stops_the_printing_not_the_run(tmp_path, probes_case, uninterrupted):
    """`sphflume run ... | head -n 2`: the reader goes away after two lines."""
    out = tmp_path / "run"
    env = dict(os.environ, NUMBA_NUM_THREADS="1")
    process = subprocess.Popen(
        command(probes_case, out), env=env, stdout=subprocess.PIPE, stderr=subprocess.PIPE
    )
    for _ in range(2):
        assert process.stdout.readline()
    process.stdout.close()
    assert process.wait(timeout=300) == 0, process.stderr.read().decode()
    assert b"Traceback" not in process.stderr.read()
    summary = json.loads((out / "summary.json").read_text())
    assert summary["status"] == "completed"
    assert "stdout closed" in summary["console_output_lost"]
    assert_same_run(uninterrupted, out)
    assert json.loads((uninterrupted / "summary.json").read_text())["console_output_lost"] is None


def test_leapfrog_with_lagged_sps_resumes_bit_identically(tmp_path, probes_case) -> None:
    """The leapfrog carries its end-of-step rates and SPS its stress from one evaluation to
    the next; a checkpoint is taken where both are evaluated afresh from the state."""
    whole = tmp_path / "whole"
    assert run_cli(probes_case, whole, *LEAPFROG_SPS).returncode == 0
    out = tmp_path / "run"
    code = start_and_signal(probes_case, out, signal.SIGTERM, has_checkpoint, *LEAPFROG_SPS)
    assert code == 128 + signal.SIGTERM
    result = run_cli(probes_case, out, "--resume", *LEAPFROG_SPS)
    assert result.returncode == 0, result.stderr
    summary = json.loads((out / "summary.json").read_text())
    assert summary["resume"]["resumes"] == 1
    evaluations = summary["force_evaluations"] / summary["steps"]
    assert 1.0 < evaluations < 1.2  # one per step, and a fresh one every 50 (and filter) steps
    assert_same_run(whole, out)


def test_an_absorbing_paddle_resumes_bit_identically(tmp_path, data_dir) -> None:
    """The absorbing piston carries state (its offset, rate, slow part and lag) in the
    checkpoint, and its paddle.csv series goes on where it was."""
    case = data_dir / "absorption_flume.toml"
    extra = (
        "--set", "numerics.particle_spacing=0.04",
        "--set", 'wavemaker.absorption="active"',
        "--set", "run.duration=0.6",
        "--set", "output.snapshot_interval=0.1",
    )  # fmt: skip
    whole = tmp_path / "whole"
    assert run_cli(case, whole, *extra).returncode == 0
    out = tmp_path / "run"
    assert start_and_signal(case, out, signal.SIGTERM, has_checkpoint, *extra) == 143
    result = run_cli(case, out, "--resume", *extra)
    assert result.returncode == 0, result.stderr
    first, second = final_particles(whole), final_particles(out)
    for name in first:
        np.testing.assert_array_equal(first[name], second[name], err_msg=name)
    for name in ("gauges.csv", "paddle.csv"):
        assert (whole / name).read_text() == (out / name).read_text(), name
    paddle = CsvSeries.load(out / "paddle.csv")
    assert len(paddle) > 5 and np.any(paddle.column("absorption_offset_m") != 0.0)


def test_killed_run_leaves_parseable_files_and_resumes(tmp_path, probes_case, uninterrupted):
    out = tmp_path / "run"

    def two_checkpoints_in(folder: Path) -> bool:
        return has_checkpoint(folder) and read_checkpoint(folder / "checkpoint.h5").t > 0.05

    assert start_and_signal(probes_case, out, signal.SIGKILL, two_checkpoints_in) == -9
    particles = sphflume.setup(probes_case).lattice.count["total"]
    for entry in read_pvd(out / "particles.pvd"):
        mesh = meshio.read(out / entry.file)
        assert mesh.points.shape[0] == particles
    for path in sorted((out / "snapshots").glob("[!.]*.vtu")):
        meshio.read(path)
    for name in SERIES:
        assert len(CsvSeries.load(out / name)) > 0
    read_checkpoint(out / "checkpoint.h5")
    result = run_cli(probes_case, out, "--resume")
    assert result.returncode == 0, result.stderr
    assert_same_run(uninterrupted, out)


def test_checkpoints_follow_the_wall_clock_too(tmp_path, probes_case, uninterrupted):
    """With simulated-time checkpoints only at the end, the wall-clock bound still writes
    them: a run killed early loses no more than that bound, and resumes exactly."""
    out = tmp_path / "run"
    sparse = ("--set", "output.checkpoint_interval=10.0")
    wall = ("--set", "output.checkpoint_wall_interval=0.2")

    def checkpoint_before_the_end(folder: Path) -> bool:
        return has_checkpoint(folder) and read_checkpoint(folder / "checkpoint.h5").t < 0.15

    assert (
        start_and_signal(
            probes_case, out, signal.SIGKILL, checkpoint_before_the_end, *sparse, *wall
        )
        == -9
    )
    assert 0.0 < read_checkpoint(out / "checkpoint.h5").t < 0.3  # the end is at 0.3
    result = run_cli(probes_case, out, "--resume", *sparse, *wall)
    assert result.returncode == 0, result.stderr
    assert_same_run(uninterrupted, out)


def test_series_files_read_with_default_arguments(uninterrupted) -> None:
    """The CSV files start with their header (what each column means is in the summary), so
    numpy's and the csv module's default readers find the columns."""
    import csv

    summary = json.loads((uninterrupted / "summary.json").read_text())
    for name in SERIES:
        path = uninterrupted / name
        named = np.genfromtxt(path, names=True, delimiter=",")
        with path.open(newline="") as stream:
            rows = list(csv.DictReader(stream))
        columns = CsvSeries.load(path).columns
        assert named.dtype.names == columns == tuple(rows[0])
        assert np.isfinite(named["t"]).all() and len(rows) == named.shape[0]
        assert summary["series"][name]["units"]["t"] == "s"
        assert set(summary["series"][name]["units"]) == set(columns)
    assert summary["series"]["pressure.csv"]["units"]["wall"] == "Pa"


def test_resume_extends_a_finished_run(tmp_path, probes_case, uninterrupted) -> None:
    out = tmp_path / "run"
    result = run_cli(probes_case, out, "--set", "run.duration=0.1")
    assert result.returncode == 0, result.stderr
    result = run_cli(probes_case, out, "--resume", "--set", "run.duration=0.14")
    assert result.returncode == 0, result.stderr
    times = CsvSeries.load(out / "gauges.csv").column("t")
    assert np.all(np.diff(times) > 0) and times[-1] == pytest.approx(0.14)
    assert np.allclose(np.diff(times), 0.005)  # no gap, no duplicate at the resume time


def test_resume_without_a_case_file_continues_the_checkpoints_case(tmp_path, probes_case):
    """`sphflume run --resume --out DIR`: the case comes from the checkpoint, a --set is
    checked against it as a case file would be, and the run continues exactly as a resume
    given the case file does."""
    env = dict(os.environ, NUMBA_NUM_THREADS="1")
    with_file, bare_out = tmp_path / "with_file", tmp_path / "bare"
    for out in (with_file, bare_out):
        assert run_cli(probes_case, out, "--set", "run.duration=0.05").returncode == 0
    bare = [sys.executable, "-m", "sphflume", "run", "--resume", "--out", str(bare_out)]
    refused = subprocess.run(
        [*bare, "--set", "numerics.cfl=0.1", "--set", "numerics.kernel=quadratic"],
        env=env, capture_output=True, text=True, timeout=600,
    )  # fmt: skip
    assert refused.returncode == 2 and "numerics.kernel" in refused.stderr
    assert "Traceback" not in refused.stderr
    longer = ("--set", "run.duration=0.1")
    result = subprocess.run([*bare, *longer], env=env, capture_output=True, text=True, timeout=600)
    assert result.returncode == 0, result.stderr
    assert run_cli(probes_case, with_file, "--resume", *longer).returncode == 0
    summary = json.loads((bare_out / "summary.json").read_text())
    assert summary["resume"]["resumes"] == 1 and summary["simulated_time_s"] == pytest.approx(0.1)
    assert_same_run(with_file, bare_out)


def test_resume_refuses_a_changed_case(tmp_path, probes_case, uninterrupted) -> None:
    out = tmp_path / "run"
    result = run_cli(probes_case, out, "--set", "run.duration=0.01")
    assert result.returncode == 0, result.stderr
    result = run_cli(probes_case, out, "--resume", "--set", "numerics.kernel=quadratic")
    assert result.returncode == 2
    assert "numerics.kernel" in result.stderr and "Traceback" not in result.stderr


def test_resume_needs_a_checkpoint_and_excludes_overwrite(tmp_path, probes_case) -> None:
    result = run_cli(probes_case, tmp_path / "empty", "--resume")
    assert result.returncode == 2 and "no checkpoint.h5" in result.stderr
    result = run_cli(probes_case, tmp_path / "empty", "--resume", "--overwrite")
    assert result.returncode == 2 and "exclude" in result.stderr


def test_an_existing_run_is_not_overwritten_without_the_option(
    tmp_path, probes_case, uninterrupted
) -> None:
    result = run_cli(probes_case, uninterrupted, "--set", "run.duration=0.01")
    assert result.returncode == 2 and "--overwrite" in result.stderr
    assert json.loads((uninterrupted / "summary.json").read_text())["status"] == "completed"


def test_unstable_run_stops_with_a_diagnosis(tmp_path, cases_dir) -> None:
    out = tmp_path / "cfl3"
    # the largest legal Courant number with no density treatment
    unstable = ("--set", "numerics.cfl=1.0", "--set", 'numerics.density_treatment={kind="none"}')
    result = run_cli(cases_dir / "dam_break.toml", out, *unstable)
    assert result.returncode == 3, result.stderr
    summary = json.loads((out / "summary.json").read_text())
    assert summary["status"] == "unstable"
    diagnosis = summary["stability"]["diagnosis"]
    checks = {
        "density blow-up",
        "time step collapse",
        "non-finite values",
        "energy growth in a closed tank",
    }
    assert diagnosis["check"] in checks
    assert diagnosis["particle_ids"] and "numerics.cfl" in diagnosis["advice"]
    assert "Try:" in summary["message"] and summary["simulated_time_s"] < 0.17
    last = read_pvd(out / "particles.pvd")[-1]
    assert last.time == pytest.approx(summary["simulated_time_s"])
    mesh = meshio.read(out / last.file)
    assert np.isfinite(mesh.points).all() and np.isfinite(mesh.point_data["density"]).all()
    assert (out / "checkpoint_unstable.h5").exists()


def test_a_batch_continues_an_interrupted_case_from_its_checkpoint(
    tmp_path, probes_case, uninterrupted
) -> None:
    """The batch folder of the case holds an interrupted run: the batch resumes it, and the
    result is the uninterrupted run's."""
    folder = tmp_path / "batch" / "dam_break_probes"
    assert start_and_signal(probes_case, folder, signal.SIGINT, has_checkpoint) == 130
    env = dict(os.environ, NUMBA_NUM_THREADS="1")
    command = [sys.executable, "-m", "sphflume", "batch", str(probes_case)]
    command += ["--out", str(tmp_path / "batch"), "--jobs", "1", "--threads", "1"]
    result = subprocess.run(command, env=env, capture_output=True, text=True, timeout=600)
    assert result.returncode == 0, result.stdout + result.stderr
    summary = json.loads((folder / "summary.json").read_text())
    assert summary["status"] == "completed" and summary["resume"]["resumes"] == 1
    assert_same_run(uninterrupted, folder)


def test_a_first_run_with_an_empty_cache_computes_what_its_rerun_does(tmp_path, data_dir) -> None:
    """numba's freshly compiled parallel code and the same code loaded from its cache can
    differ in round-off (numba issue 10617); a run compiles the rates driver in a child
    process and loads it, so the run that filled the cache and the one that read it agree
    bit for bit (and a killed first run resumes exactly)."""
    case = data_dir / "absorption_flume.toml"
    extra = (
        "--set", "numerics.particle_spacing=0.04",
        "--set", "run.duration=0.3",
        "--set", "output.snapshot_interval=0.3",
    )  # fmt: skip
    env = {k: v for k, v in os.environ.items() if k != "NUMBA_CACHE_DIR"}
    env |= {"SPHFLUME_CACHE_DIR": str(tmp_path / "cache"), "NUMBA_NUM_THREADS": "1"}
    for name in ("first", "rerun"):
        done = subprocess.run(
            command(case, tmp_path / name, *extra), env=env, capture_output=True, text=True
        )
        assert done.returncode == 0, done.stderr
    first, rerun = final_particles(tmp_path / "first"), final_particles(tmp_path / "rerun")
    for name in first:
        np.testing.assert_array_equal(first[name], rerun[name], err_msg=name)
    compiled = json.loads((tmp_path / "first" / "summary.json").read_text())["compile_time_s"]
    loaded = json.loads((tmp_path / "rerun" / "summary.json").read_text())["compile_time_s"]
    assert loaded < compiled
