"""`sphflume batch` end to end: a failed case does not stop the others, the tables parse, a
re-run skips what is done, every case is validated first, and the Dask path runs on a local
cluster. Cases are dam breaks of about 1000 particles for 0.01 s."""

from __future__ import annotations

import json
import os
import subprocess
import sys
import time
from pathlib import Path

import pytest
from typer.testing import CliRunner

from sphflume import batch
from sphflume.case.io import CaseError, case_to_dict, read_case
from sphflume.cli import app

CASES = Path(__file__).resolve().parents[2] / "cases"
DAM_BREAK = CASES / "dam_break.toml"
TINY = [
    "run.duration=0.01",
    "output.snapshot_interval=0.005",
    "numerics.particle_spacing=0.0057",
]
SWEEP = "numerics.cfl=0.2,0.15"
EXIT_INVALID = 2

runner = CliRunner()


def batch_cli(out: Path, *extra: str) -> subprocess.CompletedProcess:
    env = dict(os.environ, NUMBA_NUM_THREADS="1")
    sets = [arg for value in TINY for arg in ("--set", value)]
    command = [sys.executable, "-m", "sphflume", "batch", str(DAM_BREAK), "--out", str(out)]
    command += [*sets, "--sweep", SWEEP, "--jobs", "2", *extra]
    return subprocess.run(command, env=env, capture_output=True, text=True, timeout=300)


def parse_markdown(path: Path) -> list[dict[str, str]]:
    lines = path.read_text(encoding="utf-8").splitlines()
    cells = [[cell.strip() for cell in line.strip().strip("|").split(" | ")] for line in lines]
    header, rule, body = cells[0], lines[1], cells[2:]
    assert set(rule.replace("|", "").replace("-", "")) == set()
    assert all(len(row) == len(header) for row in body)
    return [dict(zip(header, row, strict=True)) for row in body]


@pytest.fixture(scope="module")
def blocked_batch(tmp_path_factory):
    """A batch of two cases whose first output folder is taken by a file: it fails, the other
    runs."""
    out = tmp_path_factory.mktemp("batch")
    (out / "dam_break_cfl-0.2").write_text("not a folder")
    result = batch_cli(out)
    return out, result


def test_a_failed_case_does_not_stop_the_batch(blocked_batch) -> None:
    out, result = blocked_batch
    assert result.returncode == 1, result.stderr
    assert "Traceback" not in result.stdout + result.stderr
    table = batch.read_table(out / "batch.csv")
    assert [row["folder"] for row in table] == ["dam_break_cfl-0.2", "dam_break_cfl-0.15"]
    failed, done = table
    assert failed["status"] == "failed" and "FileExistsError" in failed["message"]
    assert done["status"] == "completed"
    summary = json.loads((out / "dam_break_cfl-0.15" / "summary.json").read_text())
    assert summary["inputs"]["numerics"]["cfl"] == 0.15
    assert "dam_break_cfl-0.2: failed" in result.stderr


def test_the_tables_parse(blocked_batch) -> None:
    out, _ = blocked_batch
    done = batch.read_table(out / "batch.csv")[1]
    assert list(done) == list(batch.COLUMNS)
    assert done["dx_m"] == pytest.approx(0.0057)
    assert isinstance(done["particles"], int) and done["particles"] > 500
    assert done["steps"] > 0 and done["wall_time_s"] > 0
    assert done["q_star"] is None  # a dam break has no overtopping line
    assert done["swept"] == "numerics.cfl=0.15"
    rows = parse_markdown(out / "batch.md")
    assert list(rows[0]) == [title for _, title in batch.MARKDOWN_HEADERS]
    assert rows[1]["case"] == "dam_break (cfl=0.15)"
    assert rows[1]["status"] == "completed"
    assert rows[0]["status"].startswith("failed: FileExistsError")
    assert int(rows[1]["particles"].replace(",", "")) == done["particles"]


def test_a_rerun_skips_completed_cases_and_runs_the_rest(blocked_batch) -> None:
    out, _ = blocked_batch
    (out / "dam_break_cfl-0.2").unlink()
    finished = out / "dam_break_cfl-0.15" / "summary.json"
    before = finished.stat().st_mtime_ns
    result = batch_cli(out)
    assert result.returncode == 0, result.stderr
    assert "1 done earlier, 1 to run" in result.stdout
    assert finished.stat().st_mtime_ns == before  # not run again
    assert [row["status"] for row in batch.read_table(out / "batch.csv")] == ["completed"] * 2


def test_a_folder_holding_another_case_is_refused(blocked_batch, tmp_path) -> None:
    out, _ = blocked_batch
    result = runner.invoke(
        app,
        ["batch", str(DAM_BREAK), "--out", str(out), "--set", "fluid.gamma=7.5"]
        + [arg for value in TINY for arg in ("--set", value)]
        + ["--sweep", SWEEP],
    )
    assert result.exit_code == EXIT_INVALID
    assert "holds a run of a different case" in result.stderr
    assert "fluid.gamma" in result.stderr


def test_every_case_is_validated_before_any_runs(tmp_path) -> None:
    bad = tmp_path / "bad.toml"
    bad.write_text(DAM_BREAK.read_text().replace("cfl = 0.2", "cfl = -1.0"))
    out = tmp_path / "out"
    result = runner.invoke(
        app, ["batch", str(DAM_BREAK), str(bad), str(tmp_path / "missing.toml"), "--out", str(out)]
    )
    assert result.exit_code == EXIT_INVALID
    assert "numerics.cfl = -1.0" in result.stderr
    assert "missing.toml" in result.stderr and "cannot read file" in result.stderr
    assert not out.exists()


@pytest.mark.parametrize(
    ("sweep", "expected"),
    [
        ("numerics.particle_spacing", "an override looks like KEY=VALUE"),
        ("numerics.particle_spacing=0.1,,0.05", "a sweep lists values separated by commas"),
        ("numerics.particle_spacing=abc", "numerics.particle_spacing = 'abc'"),
    ],
)
def test_a_bad_sweep_exits_2_with_a_message(tmp_path, sweep, expected) -> None:
    result = runner.invoke(app, ["batch", str(DAM_BREAK), "--out", str(tmp_path), "--sweep", sweep])
    assert result.exit_code == EXIT_INVALID
    assert expected in result.stderr
    assert "Traceback" not in result.output


def test_sweeps_combine_and_name_their_folders(tmp_path) -> None:
    jobs = batch.plan(
        [DAM_BREAK],
        tmp_path,
        overrides=TINY,
        sweeps=["numerics.cfl=0.1,0.2", "flume.water_extent=[0.0, 0.05],[0.0,0.04]"],
    )
    assert [job.label for job in jobs] == [
        "dam_break_cfl-0.1_water_extent-_0.0_0.05",
        "dam_break_cfl-0.1_water_extent-_0.0_0.04",
        "dam_break_cfl-0.2_water_extent-_0.0_0.05",
        "dam_break_cfl-0.2_water_extent-_0.0_0.04",
    ]
    assert jobs[1].overrides[-2:] == ("numerics.cfl=0.1", "flume.water_extent=[0.0,0.04]")
    assert {job.action for job in jobs} == {"run"}
    with pytest.raises(CaseError):
        batch.parse_sweep("=1,2")


def test_the_same_case_twice_gets_two_folders(tmp_path) -> None:
    jobs = batch.plan([DAM_BREAK, DAM_BREAK], tmp_path, overrides=TINY)
    assert [job.label for job in jobs] == ["dam_break", "dam_break_2"]


def test_the_dask_path_runs_on_a_local_cluster(tmp_path) -> None:
    distributed = pytest.importorskip("distributed")
    jobs = batch.plan([DAM_BREAK], tmp_path, overrides=TINY, sweeps=[SWEEP])
    jobs = batch.with_threads(jobs, 1)
    events = []
    with distributed.LocalCluster(
        processes=False, n_workers=1, threads_per_worker=1, dashboard_address=None
    ) as cluster:
        outcomes = batch.execute(
            jobs,
            scheduler=cluster.scheduler_address,
            on_event=lambda job, kind, fraction, text: events.append((job.index, kind, text)),
        )
    assert [outcome.status for outcome in outcomes] == ["completed", "completed"]
    assert all(outcome.summary["steps"] > 0 for outcome in outcomes)
    assert (0, "progress", "compiling") in events  # progress came back through the queue
    assert {(index, kind) for index, kind, _ in events if kind == "done"} == {
        (0, "done"),
        (1, "done"),
    }
    table = batch.rows(jobs, outcomes)
    assert [row["status"] for row in table] == ["completed", "completed"]
    assert (tmp_path / "dam_break_cfl-0.15" / "summary.json").exists()


@pytest.mark.parametrize(
    ("status", "action"),
    [
        ("completed", "skip"),
        ("interrupted", "unfinished"),
        ("unstable", "rerun"),
        (None, "unfinished"),
    ],
)
def test_what_a_folder_needs(tmp_path, status, action) -> None:
    folder = tmp_path / "dam_break"
    folder.mkdir()
    (folder / "particles.pvd").write_text("<VTKFile/>")
    if status is not None:
        inputs = case_to_dict(read_case(DAM_BREAK, TINY))
        (folder / "summary.json").write_text(json.dumps({"status": status, "inputs": inputs}))
    (job,) = batch.plan([DAM_BREAK], tmp_path, overrides=TINY)
    assert job.action == action
    (job,) = batch.plan([DAM_BREAK], tmp_path, overrides=TINY, overwrite=True)
    assert job.action == "rerun"


def test_a_killed_worker_fails_its_case_and_the_rest_still_run(tmp_path) -> None:
    psutil = pytest.importorskip("psutil")
    env = dict(os.environ, NUMBA_NUM_THREADS="1")
    command = [sys.executable, "-m", "sphflume", "batch", str(DAM_BREAK), "--out", str(tmp_path)]
    command += ["--set", TINY[2], "--sweep", "run.duration=1.0,0.01,0.011", "--jobs", "1"]
    batch_process = subprocess.Popen(
        command, env=env, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True
    )
    try:
        started = tmp_path / "dam_break_duration-1.0" / "particles.pvd"
        deadline = time.monotonic() + 120
        while not started.exists() and time.monotonic() < deadline:
            time.sleep(0.05)
        assert started.exists()
        children = psutil.Process(batch_process.pid).children()
        # the pool worker (it has loaded numba), not the queue manager or resource tracker
        max(children, key=lambda child: child.memory_info().rss).kill()
        output, _ = batch_process.communicate(timeout=120)
    finally:
        batch_process.kill()
    assert batch_process.returncode == 1, output
    table = batch.read_table(tmp_path / "batch.csv")
    assert [row["status"] for row in table] == ["failed", "completed", "completed"]
    assert "worker process lost" in table[0]["message"]


def test_an_unreachable_scheduler_is_a_clear_error(tmp_path) -> None:
    pytest.importorskip("distributed")
    import dask

    jobs = batch.plan([DAM_BREAK], tmp_path, overrides=TINY)
    with (
        dask.config.set({"distributed.comm.timeouts.connect": "1s"}),
        pytest.raises(batch.PlanError, match="cannot reach the Dask scheduler"),
    ):
        batch.execute(jobs, scheduler="tcp://127.0.0.1:1")
    assert not (tmp_path / "dam_break").exists()


def _children(pid: int) -> list[int]:
    found = []
    for stat in Path("/proc").glob("[0-9]*/stat"):
        try:
            fields = stat.read_text().rsplit(")", 1)[1].split()
        except OSError:
            continue
        if int(fields[1]) == pid:
            found.append(int(stat.parent.name))
    return found


def _alive(pid: int) -> bool:
    try:
        state = Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()[0]
    except OSError:
        return False
    return state != "Z"


@pytest.mark.skipif(not Path("/proc").is_dir(), reason="reads the process table from /proc")
def test_a_killed_batch_leaves_no_process_behind(tmp_path) -> None:
    env = dict(os.environ, NUMBA_NUM_THREADS="1")
    sets = [arg for value in TINY for arg in ("--set", value)]
    sets += ["--set", "run.duration=0.2"]
    command = [sys.executable, "-m", "sphflume", "batch", str(DAM_BREAK), "--out", str(tmp_path)]
    command += [*sets, "--sweep", SWEEP, "--jobs", "2"]
    process = subprocess.Popen(
        command, env=env, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL
    )
    deadline = time.monotonic() + 120
    while time.monotonic() < deadline and not list(tmp_path.glob("*/particles.pvd")):
        time.sleep(0.1)
    helpers = _children(process.pid)
    assert len(helpers) >= 3  # the progress queue's manager and two workers
    process.kill()
    process.wait()
    deadline = time.monotonic() + 30
    while time.monotonic() < deadline and any(_alive(pid) for pid in helpers):
        time.sleep(0.2)
    assert not [pid for pid in helpers if _alive(pid)]


def test_ctrl_c_stops_the_running_case_and_starts_no_other(tmp_path) -> None:
    """A job already handed to a worker's queue must not start after Ctrl-C either."""
    import signal

    # as from a terminal: a suite started in the background has SIGINT ignored
    process = _batch_at_its_first_checkpoint(tmp_path, "0.2,0.15,0.1", signal.SIG_DFL)
    os.killpg(process.pid, signal.SIGINT)  # as a terminal's Ctrl-C: the whole group
    assert process.wait(timeout=120) == 130
    started = sorted(p.parent.name for p in tmp_path.glob("*/summary.json"))
    assert started == ["dam_break_cfl-0.2"]
    summary = json.loads((tmp_path / started[0] / "summary.json").read_text())
    assert summary["status"] == "interrupted"


@pytest.mark.parametrize("name", ["SIGINT", "SIGTERM"])
def test_a_signal_to_a_background_batch_stops_its_running_case_at_a_checkpoint(
    tmp_path, name
) -> None:
    """``kill -INT`` (or ``-TERM``) of a batch started in the background: SIGINT was ignored
    there, and the signal reaches the batch alone, which passes it on to the running case."""
    import signal

    process = _batch_at_its_first_checkpoint(tmp_path, "0.2,0.15", signal.SIG_IGN)  # after `&`
    os.kill(process.pid, getattr(signal, name))  # the batch alone
    assert process.wait(timeout=120) == 130
    started = sorted(p.parent.name for p in tmp_path.glob("*/summary.json"))
    assert started == ["dam_break_cfl-0.2"]
    summary = json.loads((tmp_path / started[0] / "summary.json").read_text())
    assert summary["status"] == "interrupted"
    assert summary["message"].startswith("stopped by SIGINT")  # at a checkpoint, resumable


def _batch_at_its_first_checkpoint(tmp_path: Path, cfls: str, sigint) -> subprocess.Popen:
    """A batch of the tiny dam break over ``numerics.cfl=cfls``, one job at a time, in a
    session of its own (no terminal) with SIGINT's disposition ``sigint``, once its first case
    has written a checkpoint."""
    import signal

    env = dict(os.environ, NUMBA_NUM_THREADS="1")
    sets = [arg for value in TINY for arg in ("--set", value)]
    sets += ["--set", "run.duration=0.3"]
    command = [sys.executable, "-m", "sphflume", "batch", str(DAM_BREAK), "--out", str(tmp_path)]
    command += [*sets, "--sweep", f"numerics.cfl={cfls}", "--jobs", "1"]
    process = subprocess.Popen(
        command, env=env, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL,
        start_new_session=True, preexec_fn=lambda: signal.signal(signal.SIGINT, sigint),
    )  # fmt: skip
    deadline = time.monotonic() + 120
    while time.monotonic() < deadline and not list(tmp_path.glob("*/checkpoint.h5")):
        time.sleep(0.1)
    return process


def _folder_with(tmp_path: Path, status: str, changes: list[str], checkpoint: bool) -> Path:
    """A folder whose summary records a run of the tiny dam break with ``changes`` applied."""
    folder = tmp_path / "dam_break"
    folder.mkdir()
    (folder / "particles.pvd").write_text("<VTKFile/>")
    inputs = case_to_dict(read_case(DAM_BREAK, [*TINY, *changes]))
    (folder / "summary.json").write_text(json.dumps({"status": status, "inputs": inputs}))
    if checkpoint:
        (folder / "checkpoint.h5").write_bytes(b"")
    return folder


@pytest.mark.parametrize(
    ("status", "saved_with", "checkpoint", "action"),
    [
        # a stricter stability limit, other output, or a shorter run: the run stands
        ("completed", ["stability.density_error_limit=0.1"], True, "skip"),
        ("completed", ["output.snapshot_interval=0.002"], True, "skip"),
        # the case now asks for a longer run: extend the completed one
        ("completed", ["run.duration=0.005"], True, "unfinished"),
        # stopped by the monitor, limit since relaxed: continue from the last good checkpoint
        ("unstable", ["stability.density_error_limit=0.1"], True, "unfinished"),
        ("unstable", ["numerics.cfl=0.3"], True, "unfinished"),
        ("unstable", ["stability.density_error_limit=0.1"], False, "rerun"),
        ("unstable", ["output.snapshot_interval=0.002"], True, "rerun"),
    ],
)
def test_keys_a_resume_may_change_keep_the_folder(
    tmp_path, status, saved_with, checkpoint, action
) -> None:
    _folder_with(tmp_path, status, saved_with, checkpoint)
    (job,) = batch.plan([DAM_BREAK], tmp_path, overrides=TINY)
    assert job.action == action


def test_a_changed_physical_key_is_named_in_the_refusal(tmp_path) -> None:
    _folder_with(tmp_path, "completed", ["fluid.gamma=7.5"], checkpoint=True)
    with pytest.raises(batch.PlanError, match=r"differ in fluid\.gamma"):
        batch.plan([DAM_BREAK], tmp_path, overrides=TINY)
