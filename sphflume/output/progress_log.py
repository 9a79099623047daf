"""Progress as plain lines, for output that is not a terminal (a log file under ``nohup``).

A live progress bar draws nothing into a file until the run ends; a long run in the background
should still say how far it is.
"""

from __future__ import annotations

import math
import time

from rich.console import Console


class ProgressLog:
    """Prints ``HH:MM:SS label: 41.2 % info`` each time a task passes a step of ``every`` (a
    fraction of its total); tasks are told apart by their labels."""

    def __init__(self, console: Console, every: float = 0.05):
        self.console = console
        self.every = every
        self.printed: dict[str, int] = {}

    def update(self, label: str, fraction: float, info: str = "") -> None:
        step = math.floor(min(max(fraction, 0.0), 1.0) / self.every + 1e-9)
        if step <= self.printed.get(label, -1):
            return
        self.printed[label] = step
        self.line(f"{label}: {100.0 * fraction:5.1f} %  {info}".rstrip())

    def line(self, text: str) -> None:
        stamp = time.strftime("%H:%M:%S")
        self.console.print(f"{stamp} {text}", markup=False, highlight=False, soft_wrap=True)


def progress_log(console: Console | None) -> ProgressLog | None:
    """A ProgressLog for a console that is not a terminal, None otherwise (the bar shows it)."""
    if console is None or console.is_terminal:
        return None
    return ProgressLog(console)
