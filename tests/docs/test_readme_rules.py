"""The README is a front door and the CHANGELOG a list of versions (issue 40's rules).

README: at most 300 lines, no commit hashes, no dated entries, a "Known limitations" section
that points to its page, and relative links that lead to files that exist. CHANGELOG: Keep a
Changelog form, an [Unreleased] section first, at most 150 lines for the first version.
"""

from __future__ import annotations

import importlib.util
import re
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
README = ROOT / "README.md"
CHANGELOG = ROOT / "CHANGELOG.md"

COMMIT_IN_BACKTICKS = re.compile(r"`[0-9a-f]{7,40}`")
COMMIT_WORD = re.compile(r"\bcommits?\s+[0-9a-f]{7,40}\b", re.IGNORECASE)
BARE_HASH = re.compile(r"\b(?=[0-9a-f]*[a-f])(?=[0-9a-f]*\d)[0-9a-f]{7,40}\b")
DATE = re.compile(r"\b(19|20)\d\d-[01]\d-[0-3]\d\b")


def test_readme_is_at_most_300_lines() -> None:
    lines = README.read_text(encoding="utf-8").splitlines()
    assert len(lines) <= 300, f"README.md has {len(lines)} lines"


def test_readme_names_no_commit() -> None:
    text = README.read_text(encoding="utf-8")
    found = COMMIT_IN_BACKTICKS.findall(text) + COMMIT_WORD.findall(text) + BARE_HASH.findall(text)
    assert not found, f"commit hashes in README.md: {found}"


def test_readme_has_no_dated_entries() -> None:
    found = [m.group(0) for m in DATE.finditer(README.read_text(encoding="utf-8"))]
    assert not found, f"dates in README.md: {found}"


def test_known_limitations_is_reachable_from_the_readme() -> None:
    text = README.read_text(encoding="utf-8")
    section = text.split("## Known limitations", 1)
    assert len(section) == 2, "README.md has no 'Known limitations' heading"
    assert "docs/limitations.md" in section[1].split("\n## ", 1)[0]
    page = (ROOT / "docs" / "limitations.md").read_text(encoding="utf-8")
    assert re.search(r"^# Known limitations$", page, re.MULTILINE)


def test_readme_links_lead_somewhere() -> None:
    text = README.read_text(encoding="utf-8")
    targets = re.findall(r"\]\(([^)\s]+)\)", text) + re.findall(r'src="([^"]+)"', text)
    local = [t.split("#", 1)[0] for t in targets if "://" not in t and not t.startswith("#")]
    missing = [t for t in local if t and not (ROOT / t).exists()]
    assert not missing, f"README.md links to files that do not exist: {missing}"


def test_changelog_is_by_version() -> None:
    text = CHANGELOG.read_text(encoding="utf-8")
    headings = re.findall(r"^## \[([^\]]+)\]", text, re.MULTILINE)
    assert headings and headings[0] == "Unreleased", headings
    assert "0.1.0" in headings
    first = text.split("## [0.1.0]", 1)[1]
    assert len(first.splitlines()) <= 150, "the 0.1.0 section is longer than 150 lines"
    for line in text.splitlines():
        if line.startswith("### "):
            assert line[4:] in {"Added", "Changed", "Deprecated", "Removed", "Fixed", "Security"}


def test_readme_lists_every_command() -> None:
    spec = importlib.util.spec_from_file_location(
        "_cli_reference", ROOT / "docs" / "_ext" / "cli_reference.py"
    )
    cli = importlib.util.module_from_spec(spec)
    assert spec.loader is not None
    spec.loader.exec_module(cli)
    text = README.read_text(encoding="utf-8")
    missing = [name for name in cli.command_names() if f"| `sphflume {name}" not in text]
    assert not missing, f"commands not in the README's table: {missing}"
