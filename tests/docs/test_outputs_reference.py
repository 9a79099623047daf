"""Every key that a run writes into ``summary.json`` is named on the outputs reference page.

The summaries kept in the repository (validation runs, studies) are read; a key of theirs that
``docs/reference/outputs.md`` does not name in backticks is missing from the page. The case's own
inputs, the series' descriptions and per-gauge names are not keys of the format.
"""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

import pytest

ROOT = Path(__file__).resolve().parents[2]
PAGE = ROOT / "docs" / "reference" / "outputs.md"
# children of these are not keys of the format: the case as run, the CSV files' own blocks,
# a copy of an earlier window; "statistics" is keyed by the case's gauge names
OPAQUE = ("inputs", "series", "previous_window")
BY_NAME = ("statistics",)


def summary_key_names(
    data: Any, parent: str | None = None, out: set[str] | None = None
) -> set[str]:
    """The key names of a summary, at every depth, except those of OPAQUE and BY_NAME blocks."""
    out = set() if out is None else out
    if isinstance(data, dict):
        for key, value in data.items():
            if parent in OPAQUE:
                continue
            if parent not in BY_NAME:
                out.add(key)
            summary_key_names(value, key, out)
    elif isinstance(data, list):
        for item in data:
            summary_key_names(item, parent, out)
    return out


def undocumented(summary: dict[str, Any]) -> list[str]:
    text = PAGE.read_text(encoding="utf-8")
    return sorted(k for k in summary_key_names(summary) if f"`{k}`" not in text)


def kept_summaries() -> list[Path]:
    """The summaries tracked in the repository's folders (not a local runs/ or build)."""
    skip = ("runs", ".ci", ".git", "build")
    found = []
    for path in sorted(ROOT.glob("**/summary.json")):
        parts = path.relative_to(ROOT).parts
        if parts[0] in skip or parts[:2] == ("docs", "_build"):
            continue
        found.append(path)
    return found


def test_every_kept_summary_key_is_on_the_outputs_page() -> None:
    summaries = kept_summaries()
    if not summaries:
        pytest.skip("no summary.json kept in the repository")
    missing: dict[str, str] = {}
    for path in summaries:
        for key in undocumented(json.loads(path.read_text(encoding="utf-8"))):
            missing.setdefault(key, str(path.relative_to(ROOT)))
    assert not missing, f"summary.json keys not on docs/reference/outputs.md: {missing}"
