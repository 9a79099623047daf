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
