"""What the documentation's generators share: a generated Markdown file written only when its
text changes (so that Sphinx does not rebuild what did not change), as a Sphinx extension."""

from __future__ import annotations

from collections.abc import Callable
from pathlib import Path
from typing import Any


def write_if_changed(path: Path, text: str) -> Path:
    path.parent.mkdir(parents=True, exist_ok=True)
    if not path.exists() or path.read_text() != text:
        path.write_text(text)
    return path


def extension(app: Any, write: Callable[..., Path]) -> dict[str, Any]:
    """Register ``write`` to run when a build starts; the extension's metadata."""
    app.connect("builder-inited", write)
    return {"parallel_read_safe": True, "parallel_write_safe": True, "version": "1"}
