"""Output paths every command refuses at its start: one line naming the path, exit 2, nothing
written (no traceback from the first write that would fail)."""

from __future__ import annotations

import os
import tempfile
from pathlib import Path

import pytest
from typer.testing import CliRunner

from sphflume.cli import app
from sphflume.output.paths import file_problem, folder_problem

CASES = Path(__file__).resolve().parents[2] / "cases"
TANK = str(CASES / "hydrostatic_tank.toml")
EXIT_INVALID = 2

runner = CliRunner()


def invoke(*args: str):
    result = runner.invoke(app, list(args))
    if result.exception is not None and not isinstance(result.exception, SystemExit):
        raise AssertionError("exception escaped the CLI") from result.exception
    return result


def listing(folder: Path) -> list[str]:
    return sorted(str(p.relative_to(folder)) for p in folder.rglob("*"))


@pytest.fixture
def workdir(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> Path:
    monkeypatch.chdir(tmp_path)
    (tmp_path / "afile").write_text("not a folder\n")
    return tmp_path


def refused(result, *fragments: str) -> None:
    assert result.exit_code == EXIT_INVALID, result.output
    assert "Traceback" not in result.output
    lines = result.stderr.strip().splitlines()
    assert len(lines) == 1, result.stderr
    for fragment in fragments:
        assert fragment in lines[0], lines[0]


@pytest.mark.parametrize(
    ("command", "says"),
    [
        (["run", TANK, "--out", "afile"], "afile is a file, not a folder"),
        (["run", TANK, "--out", "afile/run"], "afile/run cannot be made"),
        (["batch", TANK, "--out", "afile"], "afile is a file, not a folder"),
        (["init", "afile/case.toml"], "afile is a file"),
        (["init", "missing/case.toml"], "missing does not exist"),
        (["init", "."], ". is a folder, not a file"),
        (["reanalyse", "afile"], "afile is a file, not a folder"),
        (["reanalyse", "missing"], "missing does not exist"),
    ],
)
def test_unusable_paths_are_refused_before_anything_is_written(workdir: Path, command, says):
    before = listing(workdir)
    refused(invoke(*command), says)
    assert listing(workdir) == before


def test_report_out_naming_a_file_is_refused(workdir: Path):
    run = workdir / "run"
    run.mkdir()
    (run / "summary.json").write_text("{}")
    before = listing(workdir)
    refused(invoke("report", str(run), "--out", "afile"), "--out", "afile", "not a folder")
    assert listing(workdir) == before


def _deny_writes_in(folder: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    """Make ``folder`` unwritable: by its mode for an ordinary user, and for root (who writes
    anywhere) by refusing the write test there as the kernel would on a read-only mount."""
    folder.chmod(0o555)
    if os.geteuid() != 0:
        return
    real = tempfile.TemporaryFile

    def refusing(*args, dir=None, **kwargs):
        if dir is not None and Path(dir).resolve() == folder.resolve():
            raise PermissionError(13, "Permission denied", str(folder))
        return real(*args, dir=dir, **kwargs)

    monkeypatch.setattr(tempfile, "TemporaryFile", refusing)


@pytest.mark.parametrize(
    "command",
    [
        ["run", TANK, "--out", "locked"],
        ["run", TANK, "--out", "locked/new"],
        ["batch", TANK, "--out", "locked"],
        ["init", "locked/case.toml"],
        ["reanalyse", "locked"],
    ],
)
def test_unwritable_folder_is_refused(workdir: Path, monkeypatch: pytest.MonkeyPatch, command):
    locked = workdir / "locked"
    locked.mkdir()
    _deny_writes_in(locked, monkeypatch)
    try:
        result = invoke(*command)
        refused(result, "locked", "not writable")
        assert listing(locked) == []
    finally:
        locked.chmod(0o755)


def test_path_checks_name_what_is_wrong(tmp_path: Path):
    afile = tmp_path / "afile"
    afile.write_text("x")
    assert folder_problem(tmp_path) is None
    assert folder_problem(tmp_path / "new" / "deeper") is None
    assert "is a file" in folder_problem(afile)
    assert "cannot be made" in folder_problem(afile / "sub")
    assert "does not exist" in folder_problem(tmp_path / "missing", create=False)
    assert file_problem(tmp_path / "case.toml") is None
    assert "does not exist" in file_problem(tmp_path / "missing" / "case.toml")
    assert "is a folder" in file_problem(tmp_path)
    assert list(tmp_path.iterdir()) == [afile]  # the write test left nothing behind
