"""`sphflume reanalyse`: recompute a finished run's overtopping and wave analysis from its CSV
series.
"""

from __future__ import annotations

from pathlib import Path
from typing import Annotated

import typer

from sphflume.cli.common import EXIT_INVALID_CASE, err, fail_usage, out
from sphflume.output.paths import folder_problem


def reanalyse(
    run_dirs: Annotated[
        list[Path], typer.Argument(metavar="DIR...", help="Output folders of finished runs.")
    ],
    waves: Annotated[
        str | None,
        typer.Option(
            help="The window of waves FIRST-LAST (e.g. 2-20) instead of the case's "
            "overtopping.first_wave and last_wave."
        ),
    ] = None,
) -> None:
    """Recompute summary.json's overtopping window, Q* and per-wave volumes, and its
    wave_analysis block, from the run's CSV series with this version's analysis (no rerun);
    the previous overtopping values are kept in the summary."""
    from sphflume.analysis import reanalysis
    from sphflume.analysis.wave_analysis import wave_analysis_line

    window = _wave_window(waves) if waves is not None else None
    failed = False
    for run_dir in run_dirs:
        problem = folder_problem(run_dir, create=False)
        if problem is not None:
            err.print(f"error: {problem}", markup=False, highlight=False, soft_wrap=True)
            failed = True
            continue
        try:
            result = reanalysis.reanalyse(run_dir, window)
        except reanalysis.ReanalysisError as error:
            err.print(f"error: {error}", markup=False, highlight=False, soft_wrap=True)
            failed = True
            continue
        lines = [f"{run_dir}: {wave_analysis_line(e)}" for e in result.wave_analysis or ()]
        if result.overtopping:
            lines.insert(
                0,
                f"{run_dir}: Q* {_q_text(result.previous_q_star)} -> {_q_text(result.q_star)}, "
                f"window {_window_text(result.previous_window)} -> {_window_text(result.window)}",
            )
        for line in lines:
            out.print(line, markup=False, highlight=False, soft_wrap=True)
        if result.warning:
            err.print(
                f"warning: {run_dir}: {result.warning}",
                markup=False,
                highlight=False,
                soft_wrap=True,
            )
    if failed:
        raise typer.Exit(EXIT_INVALID_CASE)


def _wave_window(text: str) -> tuple[int, int]:
    first, sep, last = text.partition("-")
    if sep and first.strip().isdigit() and last.strip().isdigit():
        window = (int(first), int(last))
        if 1 <= window[0] < window[1]:
            return window
    fail_usage(f"--waves {text!r}: give FIRST-LAST with 1 <= FIRST < LAST, e.g. 2-20")


def _q_text(q_star: float | None) -> str:
    return "-" if q_star is None else f"{q_star:.4g}"


def _window_text(window: tuple[float | None, float | None]) -> str:
    start, end = window
    return "-" if start is None or end is None else f"{start:.2f}-{end:.2f} s"
