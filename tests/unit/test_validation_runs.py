"""scripts/validation_runs.py: a validation script's run goes on from its checkpoint when a
session stopped it, and starts afresh otherwise."""

from __future__ import annotations

import importlib.util
import json
import sys
from pathlib import Path

import pytest

SCRIPTS = Path(__file__).resolve().parents[2] / "scripts"


@pytest.fixture(scope="module")
def runs():
    sys.path.insert(0, str(SCRIPTS))
    spec = importlib.util.spec_from_file_location("validation_runs", SCRIPTS / "validation_runs.py")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    yield module
    sys.path.remove(str(SCRIPTS))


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
