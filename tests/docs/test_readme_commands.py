"""The commands that the README and the tour of getting started show are run, so they cannot rot.

A fenced ``bash`` (or ``python``) block that follows a line ``<!-- test: run -->`` is run by the
default suite (commands that take seconds: ``validate``, ``init``, ``--help``); one that follows
``<!-- test: slow -->`` only with ``-m slow`` (a coarse Saville run and what reads it), in order,
in one folder. Each block runs in a temporary folder that holds a link to the repository's
``cases/``, with ``sphflume`` replaced by this Python's ``-m sphflume`` and the repository first
on the Python path, so the code under test is this checkout's.
"""

from __future__ import annotations

import importlib.util
import json
import os
import re
import shlex
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]
PAGES = (ROOT / "README.md", ROOT / "docs" / "getting-started.md")
BLOCK = re.compile(
    r"^<!-- test: (?P<mark>run|slow) -->\n```(?P<lang>bash|python)\n(?P<body>.*?)^```$",
    re.MULTILINE | re.DOTALL,
)
SPHFLUME = re.compile(r"(?m)(^|&&\s*|\|\|\s*|;\s*)sphflume(?=\s)")


def blocks(mark: str) -> list[tuple[str, int, str, str]]:
    """(page, line, language, body) of every block marked ``mark``."""
    found = []
    for page in PAGES:
        text = page.read_text(encoding="utf-8")
        for match in BLOCK.finditer(text):
            if match.group("mark") == mark:
                line = text.count("\n", 0, match.start()) + 1
                found.append((page.name, line, match.group("lang"), match.group("body")))
    return found


def _environment() -> dict[str, str]:
    env = dict(os.environ)
    env["PYTHONPATH"] = os.pathsep.join([str(ROOT), env.get("PYTHONPATH", "")]).rstrip(os.pathsep)
    env.setdefault("NUMBA_NUM_THREADS", "1")
    return env


def run_block(lang: str, body: str, folder: Path, timeout: float) -> subprocess.CompletedProcess:
    if not (folder / "cases").exists():
        (folder / "cases").symlink_to(ROOT / "cases", target_is_directory=True)
    if lang == "python":
        command = [sys.executable, "-c", body]
    else:
        python = shlex.quote(sys.executable)
        script = SPHFLUME.sub(lambda m: f"{m.group(1)}{python} -m sphflume", body)
        script = re.sub(r"(?m)^python ", f"{python} ", script)
        command = ["bash", "-euo", "pipefail", "-c", script]
    return subprocess.run(
        command,
        cwd=folder,
        env=_environment(),
        capture_output=True,
        text=True,
        timeout=timeout,
    )


def test_the_pages_mark_blocks_to_run() -> None:
    pages = {page for page, *_ in blocks("run")}
    assert pages == {"README.md", "getting-started.md"}, pages


@pytest.mark.parametrize(
    ("page", "line", "lang", "body"),
    blocks("run"),
    ids=[f"{page}:{line}" for page, line, *_ in blocks("run")],
)
def test_quick_commands_run(page: str, line: int, lang: str, body: str, tmp_path: Path) -> None:
    result = run_block(lang, body, tmp_path, timeout=300)
    assert result.returncode == 0, f"{page}:{line}\n{body}\n{result.stdout}\n{result.stderr}"


@pytest.mark.slow
def test_the_readme_tour_runs(tmp_path: Path) -> None:
    """The README's coarse Saville run, reading its Q* and plotting it (two to three minutes)."""
    readme = [b for b in blocks("slow") if b[0] == "README.md"]
    assert readme, "README.md marks no slow blocks"
    printed = ""
    for page, line, lang, body in readme:
        result = run_block(lang, body, tmp_path, timeout=1800)
        assert result.returncode == 0, f"{page}:{line}\n{body}\n{result.stdout}\n{result.stderr}"
        printed += result.stdout
    assert "Q* " in printed
    run = tmp_path / "runs" / "saville1_coarse"
    assert (run / "report" / "overtopping.png").is_file()
    # and the outputs reference names every key this run wrote
    spec = importlib.util.spec_from_file_location(
        "_outputs", Path(__file__).with_name("test_outputs_reference.py")
    )
    outputs = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(outputs)
    summary = json.loads((run / "summary.json").read_text(encoding="utf-8"))
    assert not outputs.undocumented(summary)
