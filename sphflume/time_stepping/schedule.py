"""Output schedules in simulated time, which the steps are shortened to land on exactly."""

from __future__ import annotations

ROUND_OFF = 1e-9  # relative tolerance of a scheduled time


class Every:
    """A schedule: every ``interval`` seconds of simulated time. The k-th time is k * interval
    (no accumulated round-off), and steps are shortened to land on it exactly."""

    def __init__(self, interval: float):
        self.interval = interval
        self.count = 1

    @property
    def next(self) -> float:
        return self.count * self.interval

    def due(self, t: float) -> bool:
        """Whether t reached the next time; if so the schedule moves past t. A time within
        round-off of k * interval counts as reached: 3 * 0.1 is 0.30000000000000004, and a run
        of 0.3 s must still write its snapshot at 0.3 s."""
        reached = t + ROUND_OFF * self.interval
        if reached < self.next:
            return False
        while self.next <= reached:
            self.count += 1
        return True
