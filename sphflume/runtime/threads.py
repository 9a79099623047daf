"""Threads: which threading layer numba uses, how its idle threads wait, and how many a run gets.

A parallel region ends when its slowest thread does. On a machine where another process keeps
a core busy, a thread that spins while it waits steals that core's time from the thread doing
the work, and a static split of the work leaves the whole region waiting for the thread that
shares its core: a 2-thread run then took 6-17 times as long as a 1-thread run. So sphflume
sets, before numba starts its threads, the OpenMP layer with passive waiting (idle threads
sleep at once), and the passes hand out their work in small chunks (dynamic scheduling, see
``CHUNK_BLOCKS``), so that a thread slowed by a neighbour simply takes fewer chunks.
"""

from __future__ import annotations

import os
import time
from collections.abc import Callable
from pathlib import Path
from typing import Any

# Particle blocks (sphflume.sph.rates.BLOCK particles each) per chunk of dynamic scheduling:
# small enough for a thread on a shared core to take a fair share, large enough that taking a
# chunk (an atomic counter) costs nothing against its work.
CHUNK_BLOCKS = 2
# Particles per chunk of the loops over single particles (integrators): their work per particle
# is a few nanoseconds.
CHUNK_PARTICLES = 2048
# Below this many particles a second thread gains less than it costs to wake and join it.
MIN_PARTICLES_PER_THREAD = 2500
# More threads are kept only when their steps are at least this much faster (a fraction).
GAIN_NEEDED = 0.1
# A core counts as free when at least this fraction of it was idle over the sample.
FREE_CORE = 0.6

_ENVIRONMENT = {
    # the OpenMP layer when numba has it, else TBB, else its own work queue
    "NUMBA_THREADING_LAYER": "default",
    "NUMBA_THREADING_LAYER_PRIORITY": "omp tbb workqueue",
    # idle OpenMP threads sleep rather than spin on a core another process needs
    "OMP_WAIT_POLICY": "PASSIVE",
}


def configure_threading() -> None:
    """Choose the threading layer and wait policy (before numba launches its threads).

    Called when sphflume is imported. The user's environment does not decide this: a spinning
    wait policy is what made 2-thread runs collapse beside any busy process.
    """
    os.environ.update(_ENVIRONMENT)
    import numba

    numba.config.THREADING_LAYER = _ENVIRONMENT["NUMBA_THREADING_LAYER"]
    numba.config.THREADING_LAYER_PRIORITY = _ENVIRONMENT["NUMBA_THREADING_LAYER_PRIORITY"].split()


def usable_cores() -> int:
    """The cores this process may run on (its affinity mask), at most numba's thread pool."""
    import numba

    try:
        allowed = len(os.sched_getaffinity(0))
    except (AttributeError, OSError):
        allowed = os.cpu_count() or 1
    return max(1, min(allowed, numba.config.NUMBA_NUM_THREADS))


def free_cores(sample_s: float = 0.2) -> int:
    """How many of the usable cores are idle now (from /proc/stat over ``sample_s``); all of
    them where the system does not say."""
    usable = usable_cores()
    first = _cpu_times()
    if first is None:
        return usable
    time.sleep(sample_s)
    second = _cpu_times()
    if second is None:
        return usable
    try:
        cores = os.sched_getaffinity(0)
    except (AttributeError, OSError):
        cores = set(first) & set(second)
    free = 0
    for core in cores:
        if core in first and core in second:
            busy0, total0 = first[core]
            busy1, total1 = second[core]
            elapsed = total1 - total0
            if elapsed > 0 and 1.0 - (busy1 - busy0) / elapsed >= FREE_CORE:
                free += 1
    return max(1, min(usable, free))


def _cpu_times() -> dict[int, tuple[int, int]] | None:
    """Busy and total jiffies of each CPU, from /proc/stat (None where there is none)."""
    try:
        lines = Path("/proc/stat").read_text(encoding="ascii").splitlines()
    except OSError:
        return None
    times = {}
    for line in lines:
        name, *fields = line.split()
        if name.startswith("cpu") and name != "cpu":
            values = [int(f) for f in fields]
            idle = values[3] + (values[4] if len(values) > 4 else 0)  # idle + iowait
            times[int(name[3:])] = (sum(values) - idle, sum(values))
    return times


def default_threads(particles: int) -> int:
    """Threads for a run when none are asked for: the free cores, but one thread per
    MIN_PARTICLES_PER_THREAD particles at most (a small scene gains nothing from more)."""
    return min(free_cores(), threads_by_size(particles))


def threads_by_size(particles: int) -> int:
    """One thread per MIN_PARTICLES_PER_THREAD particles, at least one."""
    return max(1, particles // MIN_PARTICLES_PER_THREAD)


def scheduled(chunk: int, function: Callable[..., Any]) -> Callable[..., Any]:
    """``function`` (a parallel jitted function) with its parallel loops handed out in chunks
    of ``chunk`` iterations to whichever thread is free (dynamic scheduling). numba's chunk size
    is a setting of the calling thread, and a jitted function that sets it cannot be cached, so
    it is set here around the call."""
    import numba

    def call(*args: Any) -> Any:
        previous = numba.set_parallel_chunksize(chunk)
        try:
            return function(*args)
        finally:
            numba.set_parallel_chunksize(previous)

    call.__wrapped__ = function
    call.__name__ = getattr(function, "__name__", "scheduled")
    return call


class ThreadGovernor:
    """Runs on up to ``most`` threads, and on fewer where fewer are faster.

    A parallel region ends when its slowest thread does; a thread that shares its core with
    another busy process is descheduled for whole time slices, and every region then waits for
    it. Whether that costs more than the thread brings depends on the machine's load at the
    moment, so it is measured: every ``interval`` steps the governor times ``probe`` steps on
    each candidate count (``most``, halved down to 1) and keeps the fastest (median step time),
    or fewer threads where those are within ``GAIN_NEEDED`` of it.
    Results do not depend on the thread count (every sum is gathered by one thread in a fixed
    order), so switching changes only the speed.
    """

    def __init__(self, most: int, probe: int = 7, interval: int = 2000):
        self.candidates = []
        count = most
        while count >= 1:
            self.candidates.append(count)
            count //= 2
        self.probe, self.interval = probe, interval
        self.chosen = most
        self._trial = 0  # index into candidates while probing; len(candidates): running
        self._times: list[float] = []
        self._medians: dict[int, float] = {}
        self._steps_since = 0
        self._set(self.candidates[0])

    def _choose(self) -> int:
        """The fewest threads whose median step is within GAIN_NEEDED of the fastest count's:
        beside a busy process two threads and one are often within a few per cent of each
        other, and seven steps cannot tell which is faster; one thread is then the safe pick
        (it never waits for a thread that shares its core)."""
        fastest = min(self._medians.values())
        return min(c for c, t in self._medians.items() if t <= fastest * (1.0 + GAIN_NEEDED))

    @property
    def threads(self) -> int:
        return self._current

    def _set(self, count: int) -> None:
        import numba

        self._current = count
        numba.set_num_threads(count)

    def record(self, step_seconds: float) -> None:
        """The wall time of the step just made."""
        if len(self.candidates) == 1:
            return
        if self._trial < len(self.candidates):
            self._times.append(step_seconds)
            if len(self._times) >= self.probe:
                self._medians[self._current] = sorted(self._times)[len(self._times) // 2]
                self._times = []
                self._trial += 1
                if self._trial < len(self.candidates):
                    self._set(self.candidates[self._trial])
                else:
                    self.chosen = self._choose()
                    self._set(self.chosen)
                    self._steps_since = 0
            return
        self._steps_since += 1
        if self._steps_since >= self.interval:
            self._trial, self._medians = 0, {}
            self._set(self.candidates[0])
