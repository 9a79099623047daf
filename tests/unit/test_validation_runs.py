"""sphflume.studies.campaign (the runs of scripts/' validation pages): a validation script's run
goes on from its checkpoint when a session stopped it, and starts afresh otherwise."""

from __future__ import annotations

import json
import sys
from pathlib import Path

import pytest

from sphflume.studies import campaign

ROOT = Path(__file__).resolve().parents[2]  # the checkout, whose sphflume the script imports


@pytest.fixture(scope="module")
def runs():
    return campaign


def _summary(folder: Path, status: str) -> None:
    (folder / "summary.json").write_text(json.dumps({"status": status}), encoding="utf-8")


def test_only_an_interrupted_run_with_a_checkpoint_resumes(runs, tmp_path):
    assert not runs.resumes(tmp_path / "never_run")
    (tmp_path / "checkpoint.h5").write_bytes(b"")
    _summary(tmp_path, "interrupted")
    assert runs.resumes(tmp_path)
    _summary(tmp_path, "completed")
    assert not runs.resumes(tmp_path)


def test_run_and_keep_resumes_or_overwrites(runs, tmp_path, monkeypatch):
    calls = []

    def record(command, out, log, root, keep_record=False):
        calls.append((command, log.name, keep_record))
        return 0

    monkeypatch.setattr(runs, "run_recorded", record)
    folders = (tmp_path / "out", tmp_path / "kept")
    run = ("case.toml", "wall", ["a=1"], 1, folders, ("summary.json",), tmp_path)
    runs.run_and_keep(*run)
    (command, log, kept), *_ = calls
    assert "--overwrite" in command and "--resume" not in command
    assert (log, kept) == ("wall.log", False)
    out = folders[0] / "wall"
    out.mkdir(parents=True)
    (out / "checkpoint.h5").write_bytes(b"")
    _summary(out, "interrupted")
    runs.run_and_keep(*run)
    command, log, kept = calls[-1]
    assert "--resume" in command and "--overwrite" not in command
    assert command[-2:] == ["--set", "a=1"]
    assert (log, kept) == ("wall.resumed.log", True)


def test_a_refused_resumption_leaves_the_record_and_the_kept_files_as_they_were(
    runs, tmp_path, monkeypatch
):
    """A resumption ``sphflume run`` refuses (exit 2: the case changed since the checkpoint)
    ran nothing: the record gains no resumption, and the stopped run's files are not kept
    again under it."""
    out_root, kept_root = tmp_path / "out", tmp_path / "kept"
    out = out_root / "sea"
    out.mkdir(parents=True)
    (out / "checkpoint.h5").write_bytes(b"")
    _summary(out, "interrupted")
    record = json.dumps({"commit": "abc1234", "cpu": "CPU", "command": "sphflume run"})
    (out / "script_run.json").write_text(record, encoding="utf-8")
    refuse = "import sys; print('error: cannot resume: the case differs'); sys.exit(2)"

    def refused(command, log, root):
        import subprocess

        with log.open("w") as stream:
            return subprocess.call([sys.executable, "-c", refuse], stdout=stream)

    monkeypatch.setattr(runs, "_run_logged", refused)
    line = runs.run_and_keep(
        "case.toml", "sea", [], 1, (out_root, kept_root), ("summary.json",), tmp_path,
        keep_stopped=True,
    )  # fmt: skip
    assert line.startswith("sea: refused, error: cannot resume: the case differs"), line
    assert (out / "script_run.json").read_text(encoding="utf-8") == record
    assert not (kept_root / "sea").exists()


def test_a_stopped_run_replaces_a_kept_one_only_when_it_reached_further(
    runs, tmp_path, monkeypatch
):
    out_root, kept_root = tmp_path / "out", tmp_path / "kept"
    kept = kept_root / "sea"
    kept.mkdir(parents=True)
    stopped_at = {"value": 86.0}

    def stopped_run(command, out, log, root, keep_record=False):
        out.mkdir(parents=True, exist_ok=True)
        summary = {"status": "stopped", "simulated_time_s": stopped_at["value"]}
        (out / "summary.json").write_text(json.dumps(summary), encoding="utf-8")
        return 130

    monkeypatch.setattr(runs, "run_recorded", stopped_run)
    previous = json.dumps({"status": "stopped", "simulated_time_s": 355.0})
    (kept / "summary.json").write_text(previous, encoding="utf-8")
    run = ("case.toml", "sea", [], 1, (out_root, kept_root), ("summary.json",), tmp_path)
    line = runs.run_and_keep(*run, keep_stopped=True)
    assert "not kept (kept: 355 s)" in line
    assert (kept / "summary.json").read_text(encoding="utf-8") == previous
    stopped_at["value"] = 360.0
    assert runs.run_and_keep(*run, keep_stopped=True) == "sea: exit 130"
    assert json.loads((kept / "summary.json").read_text())["simulated_time_s"] == 360.0


# a stand-in for `sphflume run`: marks that it started, and on SIGINT that it stopped (as a
# run checkpoints), exit 130
_RUN = """
import pathlib, signal, sys, time
out = pathlib.Path(sys.argv[1])
def stop(*_):
    (out / "stopped").write_text("SIGINT")
    sys.exit(130)
signal.signal(signal.SIGINT, stop)
(out / "started").write_text("")
time.sleep(60)
"""

_SCRIPT = """
import sys
from pathlib import Path
sys.path.insert(0, {root!r})
from sphflume.studies import campaign as v
here = Path({here!r})
def run(name, threads):
    out = here / name
    log = here / f"{{name}}.log"
    code = v.run_recorded([sys.executable, "-c", {child!r}, str(out)], out, log, here)
    return f"{{name}}: exit {{code}}"
v.run_then_write("test", ["first", "second"], run, here / "page.md", lambda: "page", here)
"""


@pytest.mark.parametrize("name", ["SIGINT", "SIGTERM"])
def test_a_signal_to_a_background_script_stops_its_running_run_and_starts_no_other(tmp_path, name):
    """``kill -INT`` (or ``-TERM``) of a validation script started with ``nohup ... &``
    (SIGINT ignored), the script alone: the running run gets SIGINT, the next never starts,
    and the page is written from what there is."""
    import os
    import signal
    import subprocess
    import time

    script = tmp_path / "script.py"
    script.write_text(_SCRIPT.format(root=str(ROOT), here=str(tmp_path), child=_RUN))
    process = subprocess.Popen(
        [sys.executable, str(script), "--jobs", "1"], stdout=subprocess.PIPE,
        stderr=subprocess.STDOUT, start_new_session=True,
        preexec_fn=lambda: signal.signal(signal.SIGINT, signal.SIG_IGN),
    )  # fmt: skip
    deadline = time.monotonic() + 60
    while time.monotonic() < deadline and not (tmp_path / "first" / "started").exists():
        time.sleep(0.05)
    os.kill(process.pid, getattr(signal, name))
    output, _ = process.communicate(timeout=60)
    assert process.returncode == 130, output
    assert (tmp_path / "first" / "stopped").read_text() == "SIGINT"
    assert not (tmp_path / "second").exists()
    assert (tmp_path / "page.md").read_text() == "page"
