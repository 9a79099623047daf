"""Running a batch's jobs: in parallel worker processes or on a Dask cluster, with stop signals
passed on to the running cases.
"""

from __future__ import annotations

import contextlib
import os
import queue
import signal
import threading
import time
import traceback
from collections.abc import Callable, Iterable, Sequence
from pathlib import Path
from typing import Any

from sphflume import api
from sphflume.batch.planning import Job, Outcome, PlanError, parse_sweep, plan, read_summary
from sphflume.batch.table import COLUMNS, read_table, rows, write_tables
from sphflume.output.summary import to_jsonable
from sphflume.runtime.threads import usable_cores
from sphflume.simulation.checkpoint import CHECKPOINT

__all__ = [
    "COLUMNS",
    "Job",
    "Outcome",
    "PlanError",
    "execute",
    "parse_sweep",
    "plan",
    "read_table",
    "rows",
    "run_job",
    "write_tables",
]


POLL_S = 0.2


def run_job(job: Job, channel: Any = None, stop: Any = None) -> Outcome:
    """Run one job (in a worker process or on a Dask worker); never raises.

    Progress goes to ``channel.put((index, t, duration, info))``; the outcome carries the
    summary, so the batch needs no shared file system to build its table.
    """

    def report(t: float, duration: float | None, info: str) -> None:
        if channel is None:
            return
        # the display is best effort: a lost channel must not stop the run
        with contextlib.suppress(Exception):
            channel.put((job.index, t, duration, info))

    if stop is not None and stop.is_set():
        # the batch was interrupted after this job had already been handed to a worker
        return Outcome("interrupted", "not started: the batch was interrupted", None)
    # Ctrl-C reaches a local worker only while it runs a case (the run then stops cleanly and
    # writes an "interrupted" summary); an idle worker ignores it, see _ignore_interrupts.
    in_main_thread = threading.current_thread() is threading.main_thread()
    previous = signal.signal(signal.SIGINT, signal.default_int_handler) if in_main_thread else None
    try:
        # an unfinished run continues from its checkpoint (one killed before writing any
        # starts over)
        resume = job.action == "unfinished" and (Path(job.folder) / CHECKPOINT).exists()
        overwrite = job.action == "rerun" or (job.action == "unfinished" and not resume)
        report(0.0, None, "compiling")
        result = api.run(
            job.case_path,
            job.folder,
            overrides=job.overrides,
            threads=job.threads,
            overwrite=overwrite,
            resume=resume,
            on_progress=report,
        )
        summary = to_jsonable(result.summary)
        return Outcome(summary["status"], summary.get("message", ""), summary)
    except Exception as error:  # a failed case is a row of the table, never a stopped batch
        detail = traceback.format_exc()
        _write_error(job.folder, detail)
        return Outcome("failed", f"{type(error).__name__}: {error}", None, detail=detail)
    finally:
        if previous is not None:
            signal.signal(signal.SIGINT, previous)


def _ignore_interrupts() -> None:
    """Initializer of local workers: Ctrl-C is for the batch, which stops the running cases."""
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    _exit_with_the_batch()


def _exit_with_the_batch() -> None:
    """A helper process (worker, progress queue) whose batch died (killed) exits instead of
    waiting for work forever."""
    parent = os.getppid()

    def exit_with_the_batch() -> None:
        while os.getppid() == parent:
            time.sleep(1.0)
        os._exit(EXIT_ORPHANED)

    threading.Thread(target=exit_with_the_batch, daemon=True).start()


EXIT_ORPHANED = 1


def _write_error(folder: str, detail: str) -> None:
    try:
        Path(folder).mkdir(parents=True, exist_ok=True)
        (Path(folder) / "batch_error.txt").write_text(detail, encoding="utf-8")
    except OSError:
        pass


def default_threads(jobs: int) -> int:
    """Threads per worker when not given: the cores this process may use (affinity mask,
    numba's pool) shared among jobs."""

    return max(1, usable_cores() // max(1, jobs))


def execute(
    jobs: Sequence[Job],
    *,
    workers: int = 1,
    scheduler: str | None = None,
    on_event: Callable[[Job, str, float | None, str], None] | None = None,
) -> list[Outcome]:
    """Run the jobs, ``workers`` at a time in spawned processes or on the Dask cluster at
    ``scheduler``; skipped jobs are read from their folders. Returns one outcome per job.

    ``on_event(job, kind, fraction, text)`` is told of each job's progress (kind ``"progress"``)
    and end (kind ``"done"``; ``fraction`` 1 or None), for a display.
    """

    def tell(job: Job, kind: str, fraction: float | None, text: str) -> None:
        if on_event is not None:
            on_event(job, kind, fraction, text)

    outcomes: dict[int, Outcome] = {}
    to_run = []
    for job in jobs:
        if job.action == "skip":
            summary = read_summary(job.folder)
            outcomes[job.index] = Outcome("completed", "done in an earlier batch", summary, True)
            tell(job, "done", 1.0, "done (earlier run)")
        else:
            to_run.append(job)
    if to_run:
        runner = _run_on_dask if scheduler else _run_locally
        for job, outcome in runner(to_run, workers, scheduler, tell):
            outcomes[job.index] = outcome
    return [outcomes[job.index] for job in jobs]


def _run_locally(jobs, workers, _scheduler, tell):
    """Spawned worker processes. A worker that dies (killed, out of memory) breaks the whole
    pool and every case then in it: the cases that had not started yet go to a fresh pool, the
    ones that had are reported as failed (a re-run of the batch starts them over)."""
    import multiprocessing
    from concurrent.futures import ProcessPoolExecutor
    from concurrent.futures.process import BrokenProcessPool
    from multiprocessing.managers import SyncManager

    context = multiprocessing.get_context("spawn")  # numba's threads and fork do not mix
    started: set[int] = set()

    def tell_started(job, kind, fraction, text):
        started.add(job.index)
        tell(job, kind, fraction, text)

    def retry(job: Job, error: BaseException) -> bool:
        return isinstance(error, BrokenProcessPool) and job.index not in started

    manager = SyncManager(ctx=context)
    manager.start(initializer=_exit_with_the_batch)
    with manager:
        channel = manager.Queue()
        stop = manager.Event()  # set on Ctrl-C: jobs already queued to a worker do not start

        def drain():
            items = []
            while True:
                try:
                    items.append(channel.get_nowait())
                except queue.Empty:
                    return items

        remaining = list(jobs)
        with stopping_signals() as stopped_by:
            while remaining:
                pool = ProcessPoolExecutor(
                    max_workers=workers, mp_context=context, initializer=_ignore_interrupts
                )
                again: list[Job] = []
                with pool:
                    futures = {pool.submit(run_job, job, channel, stop): job for job in remaining}
                    try:
                        yield from _follow(futures, drain, tell_started, retry, again)
                    except BaseException:
                        stop.set()
                        for future in futures:
                            future.cancel()
                        _stop_the_running_cases(pool, stopped_by)
                        raise
                remaining = again


@contextlib.contextmanager
def stopping_signals():
    """SIGINT and SIGTERM stop the batch (KeyboardInterrupt), also where SIGINT is ignored (a
    batch started in the background, ``&``), as they stop ``sphflume run``; yields a list that
    holds the signal once one came. Handlers need the main thread: elsewhere nothing changes."""
    stopped_by: list[int] = []
    if threading.current_thread() is not threading.main_thread():
        yield stopped_by
        return

    def interrupt(signum: int, _frame: Any) -> None:
        stopped_by.append(signum)
        raise KeyboardInterrupt

    previous = {signum: signal.signal(signum, interrupt) for signum in STOPPING_SIGNALS}
    try:
        yield stopped_by
    finally:
        for signum, handler in previous.items():
            signal.signal(signum, handler)


STOPPING_SIGNALS = (signal.SIGINT, signal.SIGTERM)


def _stop_the_running_cases(pool: Any, stopped_by: list[int]) -> None:
    pass_stop_on([process.pid for process in getattr(pool, "_processes", {}).values()], stopped_by)


def pass_stop_on(pids: Iterable[int], stopped_by: list[int]) -> None:
    """Pass the stop on to the processes ``pids`` running cases (SIGINT: a running case
    checkpoints and stops, an idle worker ignores it), unless they had it already: a
    terminal's Ctrl-C reaches every process of its foreground group, the workers with their
    parent, and a second signal would stop their cases at once, without a checkpoint."""
    if os.name != "posix" or (stopped_by[:1] == [signal.SIGINT] and _in_terminal_foreground()):
        return
    for pid in pids:
        with contextlib.suppress(OSError):
            os.kill(pid, signal.SIGINT)


def _in_terminal_foreground() -> bool:
    """Whether this process's group is the foreground group of its controlling terminal."""
    try:
        tty = os.open("/dev/tty", os.O_RDONLY | os.O_NOCTTY)
    except OSError:
        return False
    try:
        return os.tcgetpgrp(tty) == os.getpgrp()
    except OSError:
        return False
    finally:
        os.close(tty)


def _run_on_dask(jobs, _workers, scheduler, tell):
    try:
        from distributed import Client, Queue
    except ImportError:
        raise PlanError(
            "--scheduler needs the distributed package: pip install 'sphflume[dask]'"
        ) from None
    try:
        client = Client(scheduler)
    except (OSError, ValueError, TypeError) as error:
        raise PlanError(f"cannot reach the Dask scheduler at {scheduler}: {error}") from None
    with client:
        progress = Queue(client=client)
        channel = DaskChannel(progress.name)
        # pure=False: a re-submitted job runs again rather than reusing an earlier result
        futures = {client.submit(run_job, job, channel, pure=False): job for job in jobs}
        try:
            yield from _follow(futures, lambda: progress.get(batch=True), tell)
        except BaseException:
            client.cancel(list(futures))
            raise


class DaskChannel:
    """Progress messages from a Dask worker to the batch: a distributed Queue known by name and
    opened on first use (a Queue object itself cannot travel through the scheduler)."""

    def __init__(self, name: str):
        self.name = name
        self._queue = None

    def __getstate__(self) -> dict[str, Any]:
        return {"name": self.name}

    def __setstate__(self, state: dict[str, Any]) -> None:
        self.name, self._queue = state["name"], None

    def put(self, item: Any) -> None:
        if self._queue is None:
            from distributed import Queue

            self._queue = Queue(self.name)  # the worker's client
        self._queue.put(item)


def _follow(futures, drain, tell, retry=None, again=None):
    """Relay progress messages and yield (job, outcome) as futures finish; a job whose future
    raised and that ``retry(job, error)`` accepts goes to ``again`` instead."""
    by_index = {job.index: job for job in futures.values()}
    pending = dict(futures)

    def relay():
        for index, t, duration, info in drain():
            fraction = t / duration if duration else None
            tell(by_index[index], "progress", fraction, info)

    while pending:
        relay()
        for future in [f for f in pending if f.done()]:
            job = pending.pop(future)
            try:
                outcome = future.result()
            except BaseException as error:  # a worker that died (killed, out of memory)
                relay()  # its last messages say whether it had started
                if retry is not None and retry(job, error):
                    again.append(job)
                    continue
                message = f"worker process lost (killed, out of memory?): {type(error).__name__}"
                outcome = Outcome("failed", f"{message}: {error}" if str(error) else message)
            tell(job, "done", 1.0 if outcome.status == "completed" else None, outcome.status)
            yield job, outcome
        if pending:
            time.sleep(POLL_S)
