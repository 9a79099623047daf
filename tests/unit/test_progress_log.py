"""Plain progress lines for a log file: one per step of the total, none when on a terminal."""

from __future__ import annotations

import io

from rich.console import Console

from sphflume.output.progress_log import ProgressLog, progress_log


def test_a_line_each_time_a_task_passes_a_step() -> None:
    buffer = io.StringIO()
    log = ProgressLog(Console(file=buffer, width=200), every=0.25)
    for fraction in (0.0, 0.1, 0.24, 0.25, 0.26, 0.6, 1.0, 1.0):
        log.update("case", fraction, f"t={fraction:g}")
    log.update("other", 0.3)
    lines = buffer.getvalue().splitlines()
    assert [line.split(" ", 1)[1] for line in lines] == [
        "case:   0.0 %  t=0",
        "case:  25.0 %  t=0.25",
        "case:  60.0 %  t=0.6",
        "case: 100.0 %  t=1",
        "other:  30.0 %",
    ]


def test_only_for_output_that_is_not_a_terminal() -> None:
    assert progress_log(None) is None
    assert progress_log(Console(file=io.StringIO(), force_terminal=True)) is None
    assert isinstance(progress_log(Console(file=io.StringIO())), ProgressLog)


def test_the_last_frame_of_the_bar_shows_where_the_run_ended(tmp_path, cases_dir) -> None:
    """Updates come every half second; the final frame must not show a stale time (it showed
    `100.0% t=0.047 s` on a 0.05 s run)."""
    from sphflume.api import setup
    from sphflume.simulation.loop import run_setup

    stream = io.StringIO()
    console = Console(file=stream, force_terminal=True, width=200)
    built = setup(cases_dir / "hydrostatic_tank.toml", ["run.duration=0.05"])
    run_setup(built, tmp_path / "run", threads=1, console=console)
    text = stream.getvalue()
    assert "100.0%" in text
    last_frame = text[text.rindex("100.0%") :]
    assert "t=0.050 s" in last_frame
