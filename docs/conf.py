"""Sphinx configuration of the sphflume documentation (MyST Markdown).

Build: ``python -m sphinx -W --keep-going -b html docs docs/_build/html``.
The case-file and command references are generated at build time from the package itself
(``docs/_ext/case_reference.py``, ``docs/_ext/cli_reference.py``), so they cannot drift.
"""

from __future__ import annotations

import sys
from pathlib import Path

DOCS = Path(__file__).resolve().parent
ROOT = DOCS.parent
sys.path.insert(0, str(DOCS / "_ext"))
sys.path.insert(0, str(ROOT))

try:  # the installed version, else the source tree's pyproject.toml
    from importlib.metadata import version as _version

    release = _version("sphflume")
except Exception:  # pragma: no cover - docs built without installing the package
    import tomllib

    release = tomllib.loads((ROOT / "pyproject.toml").read_text())["project"]["version"]

project = "sphflume"
author = "the sphflume developers"
copyright = "the sphflume developers"
version = release

extensions = [
    "myst_parser",
    "sphinx.ext.mathjax",
    "case_reference",
    "cli_reference",
    "module_table",
]

source_suffix = {".md": "markdown"}
root_doc = "index"

myst_enable_extensions = ["dollarmath", "colon_fence", "deflist"]
myst_heading_anchors = 3

# Run records kept beside the pages (summaries, series, logs, patches, experiment scripts) are not
# pages. The record pages under validation/ and studies/ are pages, reached from the validation
# pages; the benchmark and profile records under benchmarks/ are a dated diary that the
# performance page distils and names by path, so they are left out of the site. The generated
# references are included by their pages, not pages of their own.
exclude_patterns = [
    "_build",
    "**/*_runs",
    "benchmarks",
    "reference/_generated",
    "developer/_generated",
    # generated, included by validation/saville.md
    "validation/saville_crosscode.md",
    "validation/saville_resolution.md",
]

html_theme = "alabaster"
html_title = f"sphflume {release}"
html_static_path: list[str] = []
html_theme_options = {
    "description": "A 2D WCSPH numerical wave flume",
    "fixed_sidebar": True,
}
