"""Console streams that a run outlives: a closed pipe or a hung-up terminal stops the printing,
never the run.

``sphflume run ... | head -n 2`` closes the pipe after two lines, and an ssh session that drops
takes the terminal with it; the next write then fails (EPIPE, EIO). A run of hours must not die
of that: :class:`SturdyStream` drops what it cannot write from then on and remembers why, so
that the summary can say the console output stopped.
"""

from __future__ import annotations

import contextlib
import os
import sys
from typing import TextIO

__all__ = ["SturdyStream"]


class SturdyStream:
    """A text stream over ``sys.stdout`` or ``sys.stderr`` (looked up at each write, so that a
    redirection made later, as by a test runner, is followed) whose write errors stop output.

    Parameters
    ----------
    name
        ``"stdout"`` or ``"stderr"``.
    """

    def __init__(self, name: str):
        if name not in ("stdout", "stderr"):
            raise ValueError(f"name must be 'stdout' or 'stderr', got {name!r}")
        self.name = name
        self.lost: str | None = None  # why output stopped, None while it goes through

    @property
    def target(self) -> TextIO:
        return getattr(sys, self.name)

    def write(self, text: str) -> int:
        if self.lost is None:
            try:
                self.target.write(text)
            except OSError as error:
                self._stop(error)
        return len(text)

    def flush(self) -> None:
        if self.lost is None:
            try:
                self.target.flush()
            except OSError as error:
                self._stop(error)

    def isatty(self) -> bool:
        if self.lost is not None:
            return False
        try:
            return self.target.isatty()
        except (OSError, ValueError):
            return False

    def fileno(self) -> int:
        return self.target.fileno()

    @property
    def encoding(self) -> str:
        return getattr(self.target, "encoding", None) or "utf-8"

    def _stop(self, error: OSError) -> None:
        self.lost = f"{self.name} closed ({error.strerror or error})"
        # what Python itself flushes at exit would fail again (and set exit code 120):
        # the descriptor goes to the null device instead
        with contextlib.suppress(OSError, ValueError, AttributeError):
            null = os.open(os.devnull, os.O_WRONLY)
            os.dup2(null, self.target.fileno())
            os.close(null)
