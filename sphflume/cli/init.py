"""`sphflume init`: write a valid starting case file."""

from __future__ import annotations

from pathlib import Path
from typing import Annotated

import tomli_w
import typer

from sphflume.case.templates import TEMPLATES
from sphflume.cli.common import EXIT_INVALID_CASE, check_path, err, out
from sphflume.output.paths import file_problem


def init(
    path: Annotated[Path, typer.Argument(help="Where to write the case file.")],
    template: Annotated[
        str, typer.Option(help=f"Starting case: {', '.join(TEMPLATES)}.")
    ] = "wave_flume",
    force: Annotated[bool, typer.Option(help="Overwrite an existing file.")] = False,
) -> None:
    """Write a valid starting case file."""
    if template not in TEMPLATES:
        err.print(
            f"error: --template {template!r}: allowed are {', '.join(TEMPLATES)}",
            markup=False,
            highlight=False,
        )
        raise typer.Exit(EXIT_INVALID_CASE)
    if path.exists() and not force and not path.is_dir():
        err.print(f"error: {path} exists (use --force to overwrite)", markup=False)
        raise typer.Exit(EXIT_INVALID_CASE)
    check_path(file_problem(path))
    path.write_text(tomli_w.dumps(TEMPLATES[template]), encoding="utf-8")
    out.print(
        f"wrote {path} (template {template}); check it with: sphflume validate {path}",
        markup=False,
        highlight=False,
    )
