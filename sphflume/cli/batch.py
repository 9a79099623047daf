"""`sphflume batch`: many cases, or one over a sweep, in parallel, with one progress display and one
table.
"""

from __future__ import annotations

from pathlib import Path
from typing import Annotated

import typer

from sphflume.case.io import CaseError
from sphflume.cli.common import (
    EXIT_CASES_FAILED,
    EXIT_INTERRUPTED,
    EXIT_INVALID_CASE,
    JobsOption,
    OverwriteOption,
    SchedulerOption,
    SetOption,
    ThreadsOption,
    check_path,
    err,
    fail_invalid,
    out,
    print_invalid,
)
from sphflume.output.paths import folder_problem
from sphflume.runtime.threads import usable_cores


def batch(
    case_paths: Annotated[list[Path], typer.Argument(metavar="CASE...", help="TOML case files.")],
    out_dir: Annotated[
        Path,
        typer.Option(
            "--out",
            help="Batch folder: a subfolder per case (completed ones are skipped), batch.csv/.md.",
        ),
    ] = Path("runs/batch"),
    overrides: SetOption = None,
    sweeps: Annotated[
        list[str] | None,
        typer.Option(
            "--sweep",
            help="Run every case for each value: KEY=V1,V2,... (several sweeps combine).",
        ),
    ] = None,
    jobs: JobsOption = None,
    threads: ThreadsOption = None,
    scheduler: SchedulerOption = None,
    overwrite: OverwriteOption = False,
) -> None:
    """Run many cases (or one over a sweep) in parallel; gather their summaries into a table."""
    table = run_batch(case_paths, out_dir, overrides, sweeps, jobs, threads, scheduler, overwrite)
    exit_after_batch(table)


def exit_after_batch(table: list[dict]) -> None:
    failed = [row for row in table if row["status"] != "completed"]
    for row in failed:
        err.print(
            f"{row['folder']}: {row['status']}: {row['message']}",
            markup=False,
            highlight=False,
            soft_wrap=True,
        )
    raise typer.Exit(EXIT_CASES_FAILED if failed else 0)


def run_batch(
    case_paths: list[Path],
    out_dir: Path,
    overrides: list[str] | None,
    sweeps: list[str] | None,
    jobs: int | None,
    threads: int | None,
    scheduler: str | None,
    overwrite: bool,
) -> list[dict]:
    """Plan, run and tabulate a batch (what `batch` and `study` share): exits 2 on an invalid
    batch, 130 when interrupted; returns the table it wrote as batch.csv/.md."""

    from rich.progress import BarColumn, Progress, TextColumn, TimeElapsedColumn

    from sphflume import batch as batching
    from sphflume.output.progress_log import progress_log

    check_path(folder_problem(out_dir), "--out")
    try:
        planned = batching.plan(
            case_paths,
            out_dir,
            overrides=overrides or [],
            sweeps=sweeps or [],
            overwrite=overwrite,
        )
    except CaseError as error:
        fail_invalid(error)
    except ExceptionGroup as group:
        for error in group.exceptions:
            print_invalid(error)
        raise typer.Exit(EXIT_INVALID_CASE) from None
    except batching.PlanError as error:
        err.print(f"error: {error}", markup=False, highlight=False, soft_wrap=True)
        raise typer.Exit(EXIT_INVALID_CASE) from None
    to_run = sum(job.action != "skip" for job in planned)
    workers = jobs or max(1, min(to_run, usable_cores()))
    if scheduler is None:
        import numba

        if threads is not None and threads > numba.config.NUMBA_NUM_THREADS:
            err.print(
                f"error: --threads {threads}: at most {numba.config.NUMBA_NUM_THREADS} "
                "(NUMBA_NUM_THREADS, the cores numba may use)",
                markup=False,
                highlight=False,
            )
            raise typer.Exit(EXIT_INVALID_CASE)
        if threads is not None and threads * workers > usable_cores():
            fitted = max(1, usable_cores() // workers)
            err.print(
                f"note: {workers} job(s) x {threads} thread(s) is more than the "
                f"{usable_cores()} usable core(s); {fitted} thread(s) each",
                markup=False,
                highlight=False,
            )
            threads = fitted
        threads = threads or batching.default_threads(workers)
    planned = batching.with_threads(planned, threads)
    where = f"the Dask cluster at {scheduler}" if scheduler else f"{workers} worker process(es)"
    each = f", {threads} thread(s) each" if threads else ""
    done = len(planned) - to_run
    out.print(
        f"{len(planned)} case(s): {done} done earlier, {to_run} to run on {where}{each}",
        highlight=False,
    )
    progress = Progress(
        TextColumn("[bold]{task.description}"),
        BarColumn(),
        TextColumn("{task.percentage:>5.1f}%"),
        TextColumn("{task.fields[info]}"),
        TimeElapsedColumn(),
        console=out,
    )
    tasks = {job.index: progress.add_task(job.label, total=1.0, info="waiting") for job in planned}

    log = progress_log(out)

    def on_event(job, kind, fraction, text) -> None:
        fields = {"info": text}
        if fraction is not None:
            fields["completed"] = fraction
        progress.update(tasks[job.index], **fields)
        if log is None:
            return
        if kind == "done":
            log.line(f"{job.label}: {text}")
        elif fraction is not None:
            log.update(job.label, fraction, text)

    try:
        with progress:
            outcomes = batching.execute(
                planned, workers=workers, scheduler=scheduler, on_event=on_event
            )
    except batching.PlanError as error:
        err.print(f"error: {error}", markup=False, highlight=False, soft_wrap=True)
        raise typer.Exit(EXIT_INVALID_CASE) from None
    except KeyboardInterrupt:
        err.print(
            "interrupted: run the same command again to continue (completed cases are skipped)",
            markup=False,
            highlight=False,
        )
        raise typer.Exit(EXIT_INTERRUPTED) from None
    table = batching.rows(planned, outcomes)
    csv_path, md_path = batching.write_tables(table, out_dir)
    # the Markdown table as text: readable at any terminal width, and greppable
    out.print(batching.markdown_table(table), markup=False, highlight=False, soft_wrap=True)
    out.print(f"wrote {csv_path} and {md_path}", markup=False, highlight=False, soft_wrap=True)
    return table
