"""Thread settings: the layer and wait policy chosen at import, the default count, and the
governor that keeps the fastest thread count."""

from __future__ import annotations

import os

import numba

import sphflume  # noqa: F401  (configures threading on import)
from sphflume.runtime import threads


def test_threading_is_chosen_at_import_not_left_to_the_environment() -> None:
    assert os.environ["OMP_WAIT_POLICY"] == "PASSIVE"
    assert numba.config.THREADING_LAYER_PRIORITY[0] == "omp"


def test_small_scenes_get_one_thread() -> None:
    assert threads.default_threads(4_999) == 1
    assert 1 <= threads.default_threads(10**6) <= threads.usable_cores()


def test_scheduled_restores_the_chunk_size() -> None:
    seen = []

    def probe(value):
        seen.append(numba.get_parallel_chunksize())
        return value

    before = numba.get_parallel_chunksize()
    assert threads.scheduled(7, probe)(3) == 3
    assert seen == [7] and numba.get_parallel_chunksize() == before


def test_the_governor_keeps_the_faster_thread_count(monkeypatch) -> None:
    chosen = []
    monkeypatch.setattr(numba, "set_num_threads", chosen.append)
    governor = threads.ThreadGovernor(4, probe=3, interval=5)
    assert governor.candidates == [4, 2, 1]
    cost = {4: 3.0, 2: 1.0, 1: 2.0}  # two threads are the fastest here
    for _ in range(9):
        governor.record(cost[governor.threads])
    assert governor.chosen == 2 and governor.threads == 2
    for _ in range(5):  # after the interval it measures again
        governor.record(1.0)
    assert governor.threads == 4
    assert chosen[:4] == [4, 2, 1, 2]


def test_one_thread_is_never_probed() -> None:
    governor = threads.ThreadGovernor(1)
    governor.record(1.0)
    assert governor.candidates == [1] and governor.threads == 1


def test_the_governor_keeps_more_threads_only_for_a_clear_gain(monkeypatch) -> None:
    """Beside a busy process two threads and one are within noise of each other: a few per
    cent faster in seven steps is no reason to keep a thread that shares a core."""
    monkeypatch.setattr(numba, "set_num_threads", lambda count: None)  # CI runs on 1 thread
    for two, kept in ((0.95, 1), (0.85, 2)):
        governor = threads.ThreadGovernor(2, probe=3, interval=100)
        cost = {2: two, 1: 1.0}
        for _ in range(6):
            governor.record(cost[governor.threads])
        assert governor.chosen == kept and governor.threads == kept
