"""Stopping a run by signal (SIGINT, SIGTERM, SIGHUP) at its next checkpointable step."""

from __future__ import annotations

import signal
import threading
from typing import Any

_SIGHUP = getattr(signal, "SIGHUP", None)


class StopRequest:
    """SIGINT/SIGTERM/SIGHUP handling for the run: the first signal asks the loop to stop at the
    next checkpointable step (at most REORDER_INTERVAL steps later), a second one stops at once.

    SIGHUP (the terminal or ssh session went away) stops a run as SIGTERM does, unless the run
    was started to ignore it (``nohup``): then it stays ignored and the run goes on."""

    SIGNALS = tuple(
        getattr(signal, name) for name in ("SIGINT", "SIGTERM", "SIGHUP") if hasattr(signal, name)
    )

    def __init__(self) -> None:
        self.signum: int | None = None
        self._previous: dict[int, Any] = {}

    def __enter__(self) -> StopRequest:
        # handlers can only be installed from the main thread (not in a Dask worker thread)
        if threading.current_thread() is threading.main_thread():
            for signum in self.SIGNALS:
                if signum == _SIGHUP and signal.getsignal(signum) is signal.SIG_IGN:
                    continue  # nohup: the user asked for the run to outlive the terminal
                self._previous[signum] = signal.signal(signum, self._handle)
        return self

    def __exit__(self, *exc: object) -> None:
        for signum, handler in self._previous.items():
            signal.signal(signum, handler)

    def _handle(self, signum: int, frame: Any) -> None:
        if self.signum is not None:
            raise KeyboardInterrupt
        self.signum = signum
