"""The CLI's run with each of the thread governor's choices printed (an experiment)."""

import sys
import time

from sphflume import threads

original = threads.ThreadGovernor._choose


def logged(self):
    chosen = original(self)
    medians = ", ".join(f"{c} threads {1e3 * t:.2f} ms" for c, t in sorted(self._medians.items()))
    print(
        f"{time.strftime('%H:%M:%S')} governor: {medians} -> {chosen}", file=sys.stderr, flush=True
    )
    return chosen


threads.ThreadGovernor._choose = logged
from sphflume.cli import app  # noqa: E402

sys.argv = ["sphflume", *sys.argv[1:]]
app()
