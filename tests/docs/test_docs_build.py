"""The documentation builds with warnings as errors, and its generated references are complete.

The case-file reference is generated from ``sphflume.case.schema`` and the command reference from
the ``sphflume`` command when the site is built (``docs/_ext``); these tests build the site as CI
would and check that every schema key and every command and option is on its page.
"""

from __future__ import annotations

import importlib.util
import re
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]
DOCS = ROOT / "docs"


def _extension(name: str):
    """Load a module of docs/_ext by path (it is not a package)."""
    spec = importlib.util.spec_from_file_location(f"_docs_ext_{name}", DOCS / "_ext" / f"{name}.py")
    module = importlib.util.module_from_spec(spec)
    assert spec.loader is not None
    spec.loader.exec_module(module)
    return module


def test_the_site_builds_with_warnings_as_errors(tmp_path: Path) -> None:
    pytest.importorskip("sphinx")
    pytest.importorskip("myst_parser")
    result = subprocess.run(
        [
            sys.executable,
            "-m",
            "sphinx",
            "-W",
            "--keep-going",
            "-q",
            "-b",
            "html",
            "-d",
            str(tmp_path / "doctrees"),
            str(DOCS),
            str(tmp_path / "html"),
        ],
        cwd=ROOT,
        capture_output=True,
        text=True,
        timeout=600,
    )
    assert result.returncode == 0, result.stdout + result.stderr
    pages = ("index", "reference/case-file", "reference/cli", "reference/outputs", "limitations")
    for page in pages:
        assert (tmp_path / "html" / f"{page}.html").is_file(), page


def test_the_case_reference_has_every_key_of_the_schema() -> None:
    reference = _extension("case_reference")
    text = reference.case_reference_markdown()
    # a key is a row (`key`), or a table's heading ([key], [[key]], [parent.key])
    missing = sorted(
        key
        for key in reference.schema_keys()
        if f"`{key}`" not in text and not re.search(rf"`\[\[?([\w.]+\.)?{key}\]", text)
    )
    assert not missing, f"keys of the schema not in the case-file reference: {missing}"
    # every discriminated choice has its own table
    for heading in (
        '`[wavemaker] kind = "piston_spectrum"`',
        '`[walls] kind = "modified_dynamic"`',
        '`[numerics.density_treatment] kind = "delta_sph"`',
        '`[flume.shape] kind = "beach_structure"`',
        "`[[gauges]]`",
    ):
        assert heading in text, heading


def test_the_case_reference_gives_defaults_and_units() -> None:
    text = _extension("case_reference").case_reference_markdown()
    row = next(line for line in text.splitlines() if line.startswith("| `smoothing_ratio` |"))
    assert "`2.0`" in row and "| - |" in row
    row = next(line for line in text.splitlines() if line.startswith("| `particle_spacing` |"))
    assert "**required**" in row and "| m |" in row


def test_the_command_reference_has_every_command_and_option() -> None:
    cli = _extension("cli_reference")
    text = cli.cli_reference_markdown()
    names = cli.command_names()
    assert {"init", "validate", "run", "batch", "study", "report", "reanalyse"} <= set(names)
    for name in names:
        assert f"`sphflume {name}`" in text, name
    options = ("--out", "--set", "--resume", "--sweep", "--scheduler", "--calibrate", "--waves")
    for option in options:
        assert f"`{option}`" in text, option
