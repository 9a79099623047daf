"""`sphflume report`: PNG plots of a finished or running case."""

from __future__ import annotations

from pathlib import Path
from typing import Annotated

import typer

from sphflume.cli.common import EXIT_INVALID_CASE, check_path, err, out
from sphflume.output.paths import folder_problem


def report(
    run_dir: Annotated[Path, typer.Argument(metavar="DIR", help="Output folder of a run.")],
    plots_dir: Annotated[
        Path | None, typer.Option("--out", help="Where the PNGs go (default: DIR/report).")
    ] = None,
    snapshots: Annotated[int, typer.Option(help="Particle snapshots shown.", min=1)] = 4,
    color: Annotated[str, typer.Option(help="Colour particles by: pressure or speed.")] = (
        "pressure"
    ),
    x_range: Annotated[
        str | None,
        typer.Option("--x-range", help="Snapshot window X0,X1 in m (default: near the crest)."),
    ] = None,
    times: Annotated[
        str | None,
        typer.Option(
            "--times",
            help="Show the snapshots nearest these times T1,T2,... in s (instead of "
            "--snapshots spread evenly), e.g. the same instants of two runs.",
        ),
    ] = None,
) -> None:
    """Plot a finished or running case: gauges, overtopping, particle snapshots (PNG files)."""
    from sphflume.analysis.report import ReportError, write_report

    if plots_dir is not None:
        check_path(folder_problem(plots_dir), "--out")
    elif run_dir.is_dir():
        check_path(folder_problem(run_dir / "report"))
    if color not in ("pressure", "speed"):
        err.print(f"error: --color {color!r}: allowed are pressure, speed", markup=False)
        raise typer.Exit(EXIT_INVALID_CASE)
    window = None
    if x_range is not None:
        try:
            x0, x1 = (float(part) for part in x_range.split(","))
        except ValueError:
            err.print(f"error: --x-range {x_range!r}: give X0,X1, e.g. 20,30", markup=False)
            raise typer.Exit(EXIT_INVALID_CASE) from None
        window = (min(x0, x1), max(x0, x1))
    instants = None
    if times is not None:
        try:
            instants = [float(part) for part in times.split(",")]
        except ValueError:
            err.print(f"error: --times {times!r}: give T1,T2,... in s, e.g. 14.3,15", markup=False)
            raise typer.Exit(EXIT_INVALID_CASE) from None
    try:
        written, notes = write_report(
            run_dir, plots_dir, snapshots=snapshots, color=color, x_range=window, times=instants
        )
    except ReportError as error:
        err.print(f"error: {error}", markup=False, highlight=False, soft_wrap=True)
        raise typer.Exit(EXIT_INVALID_CASE) from None
    for note in notes:
        out.print(f"note: {note}", markup=False, highlight=False, soft_wrap=True)
    for path in written:
        out.print(f"wrote {path}", markup=False, highlight=False, soft_wrap=True)
