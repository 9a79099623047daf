"""The `sphflume` command line: validate, init, run, batch, study, report and reanalyse. No
physics lives here."""

from __future__ import annotations

import json
import sys
from pathlib import Path
from typing import Annotated

import tomli_w
import typer
from rich.console import Console
from rich.markup import escape
from rich.table import Table

from sphflume.case.io import CaseError, case_from_data, read_case
from sphflume.output.paths import file_problem, folder_problem
from sphflume.output.streams import SturdyStream
from sphflume.templates import TEMPLATES
from sphflume.threads import usable_cores

app = typer.Typer(
    add_completion=False,
    no_args_is_help=True,
    pretty_exceptions_enable=False,
    help="sphflume: a numerical wave flume (2D weakly-compressible SPH).",
)
# a closed pipe or a hung-up terminal stops the printing, not the run
out = Console(file=SturdyStream("stdout"))
err = Console(file=SturdyStream("stderr"), stderr=True)

EXIT_INVALID_CASE = 2

SetOption = Annotated[
    list[str] | None,
    typer.Option("--set", help="Override a case value by its dotted key, e.g. run.duration=2."),
]


def _fail_invalid(error: CaseError) -> None:
    _print_invalid(error)
    raise typer.Exit(EXIT_INVALID_CASE)


def _load_setup(case_path: Path, overrides: list[str] | None):
    from sphflume.build import build_setup

    try:
        case = read_case(case_path, overrides or [])
        return build_setup(case, str(case_path))
    except CaseError as error:
        _fail_invalid(error)


def _load_checkpoint_setup(checkpoint: Path, overrides: list[str] | None):
    """The setup of the case a checkpoint holds, with ``--set`` overrides applied."""
    from sphflume.build import build_setup
    from sphflume.checkpoint import ResumeError, read_checkpoint_case

    try:
        data = read_checkpoint_case(checkpoint)
    except ResumeError as error:
        _fail_usage(f"cannot resume: {error}")
    try:
        return build_setup(case_from_data(data, str(checkpoint), overrides or []), str(checkpoint))
    except CaseError as error:
        _fail_invalid(error)


@app.command()
def validate(
    case_path: Annotated[Path, typer.Argument(metavar="CASE", help="TOML case file.")],
    as_json: Annotated[bool, typer.Option("--json", help="Print one JSON object.")] = False,
    overrides: SetOption = None,
    calibrate: Annotated[
        bool,
        typer.Option(
            help="Time a few steps of the case now for the wall-time estimate (compiles "
            "first), instead of the speed of the runs recorded on this machine."
        ),
    ] = False,
) -> None:
    """Validate a case, build its particles and report counts, h, c0, the step estimate and a
    wall-time estimate measured on this machine."""
    setup = _load_setup(case_path, overrides)
    info = setup.describe()
    info["wall_time_estimate"] = _wall_time_estimate(setup, info, calibrate)
    if as_json:
        sys.stdout.write(json.dumps(info) + "\n")
        return
    table = Table(title=escape(f"{info['case']} ({case_path})"), show_header=False)
    counts = info["particles"]
    table.add_row(
        "particles",
        f"{counts['total']} = {counts['fluid']} fluid + "
        f"{counts['wall']} wall + {counts['paddle']} paddle",
    )
    d = info["domain"]
    table.add_row("domain x (m)", f"{d['x_min']:.4g} .. {d['x_max']:.4g}")
    table.add_row("domain z (m)", f"{d['z_min']:.4g} .. {d['z_max']:.4g}")
    table.add_row("still-water level (m)", f"{d['still_water_level']:.4g}")
    table.add_row("dx, h (m)", f"{info['particle_spacing']:.4g}, {info['smoothing_length']:.4g}")
    table.add_row("c0 (m/s)", f"{info['sound_speed']:.4g}")
    if info["paddle_stroke"] is not None:
        table.add_row("paddle stroke S (m)", f"{info['paddle_stroke']:.4g}")
    table.add_row("dt estimate (s)", f"{info['dt_estimate']:.3g}")
    table.add_row("steps estimate", f"{info['steps_estimate']:,} for {info['duration']:g} s")
    table.add_row("wall time estimate", escape(_estimate_text(info["wall_time_estimate"])))
    waves = info["waves"]
    if waves is not None:
        for k, fact in enumerate(waves["facts"]):
            table.add_row("wave at the paddle" if k == 0 else "", escape(fact))
    out.print(table)
    _print_wave_warnings(info)


def _wall_time_estimate(setup, info: dict, calibrate: bool) -> dict | None:
    from sphflume import throughput
    from sphflume.threads import default_threads, threads_by_size

    particles, steps = info["particles"]["total"], info["steps_estimate"]
    if calibrate:
        import numba

        threads = default_threads(particles)  # what a run would use now
        numba.set_num_threads(threads)
        return throughput.calibrate(setup, steps, threads).as_dict()
    # the threads a run would use on an idle machine: no load sample for a quick validate
    threads = min(usable_cores(), threads_by_size(particles))
    integrator = setup.case.numerics.integrator
    estimate = throughput.from_records(particles, steps, integrator, threads)
    return None if estimate is None else estimate.as_dict()


def _estimate_text(estimate: dict | None) -> str:
    if estimate is None:
        return (
            "none yet: no run of this integrator recorded on this machine (every completed "
            "run records its speed; --calibrate times a few steps of this case now)"
        )
    seconds = estimate["seconds"]
    if seconds < 120:
        size = f"{seconds:.0f} s"
    elif seconds <= 5400:
        size = f"{seconds / 60:.0f} min"
    else:
        size = f"{seconds / 3600:.1f} h"
    rate = estimate["particle_steps_per_s"] / 1e6
    return (
        f"about {size} for the steps estimate at {rate:.2f} M particle-steps/s: {estimate['basis']}"
    )


def _print_wave_warnings(info: dict) -> None:
    """What the case asks of its waves that is legal but probably not meant."""
    for warning in (info["waves"] or {}).get("warnings", []):
        err.print(f"warning: {warning}", markup=False, highlight=False, soft_wrap=True)


@app.command()
def init(
    path: Annotated[Path, typer.Argument(help="Where to write the case file.")],
    template: Annotated[
        str, typer.Option(help=f"Starting case: {', '.join(TEMPLATES)}.")
    ] = "wave_flume",
    force: Annotated[bool, typer.Option(help="Overwrite an existing file.")] = False,
) -> None:
    """Write a valid starting case file."""
    if template not in TEMPLATES:
        err.print(
            f"error: --template {template!r}: allowed are {', '.join(TEMPLATES)}",
            markup=False,
            highlight=False,
        )
        raise typer.Exit(EXIT_INVALID_CASE)
    if path.exists() and not force and not path.is_dir():
        err.print(f"error: {path} exists (use --force to overwrite)", markup=False)
        raise typer.Exit(EXIT_INVALID_CASE)
    _check_path(file_problem(path))
    path.write_text(tomli_w.dumps(TEMPLATES[template]), encoding="utf-8")
    out.print(
        f"wrote {path} (template {template}); check it with: sphflume validate {path}",
        markup=False,
        highlight=False,
    )


@app.command()
def run(
    case_path: Annotated[
        Path | None,
        typer.Argument(
            metavar="CASE",
            help="TOML case file (with --resume it may be left out: the checkpoint's own case).",
        ),
    ] = None,
    out_dir: Annotated[Path, typer.Option("--out", help="Output folder.")] = ...,
    overrides: SetOption = None,
    threads: Annotated[
        int | None,
        typer.Option(
            help="Worker threads (default: the cores that are idle, one for scenes under "
            "5,000 particles).",
            min=1,
        ),
    ] = None,
    overwrite: Annotated[
        bool, typer.Option(help="Replace the outputs of an earlier run in the folder.")
    ] = False,
    resume: Annotated[
        bool,
        typer.Option(
            help="Continue the run in the folder from its last checkpoint, with the "
            "checkpoint's case or the CASE given (either may change run.*, output.*, "
            "stability.* and numerics.cfl, e.g. --set run.duration=60)."
        ),
    ] = False,
) -> None:
    """Run a case and write snapshots, series and summary.json into the output folder.

    Exit codes: 0 completed, 2 invalid case or options, 3 unstable (summary.json has the
    diagnosis), 128 + signal number when stopped by SIGINT/SIGTERM/SIGHUP (a checkpoint is
    written; under nohup SIGHUP is ignored). A closed stdout (`| head`) stops the printing,
    not the run.
    """
    from sphflume.checkpoint import CHECKPOINT, ResumeError
    from sphflume.simulation import holds_run, run_setup

    if resume and overwrite:
        _fail_usage("--resume and --overwrite exclude each other")
    if resume and not (out_dir / CHECKPOINT).exists():
        _fail_usage(f"{out_dir} holds no {CHECKPOINT} to resume from")
    if case_path is not None:
        setup = _load_setup(case_path, overrides)
    elif resume:
        setup = _load_checkpoint_setup(out_dir / CHECKPOINT, overrides)
    else:
        _fail_usage("give a CASE file (or --resume --out DIR to continue the run there)")
    _check_path(folder_problem(out_dir), "--out")
    _print_wave_warnings({"waves": setup.wave_notes()})
    if holds_run(out_dir) and not (overwrite or resume):
        _fail_usage(
            f"{out_dir} already holds a run; choose another --out, add --resume to continue it "
            "or --overwrite to replace it"
        )
    try:
        summary = run_setup(
            setup, out_dir, threads=threads, console=out, overwrite=overwrite, resume=resume
        )
    except ResumeError as error:
        _fail_usage(f"cannot resume: {error}")
    raise typer.Exit(summary.exit_code)


def _fail_usage(message: str) -> None:
    err.print(f"error: {message}", markup=False, highlight=False, soft_wrap=True)
    raise typer.Exit(EXIT_INVALID_CASE)


def _check_path(problem: str | None, option: str | None = None) -> None:
    """Refuse a path the command could not write (exit 2), before anything is written."""
    if problem is not None:
        _fail_usage(f"{option}: {problem}" if option else problem)


# the options a batch and a study share
JobsOption = Annotated[
    int | None, typer.Option(help="Cases run at once (default: cases or cores).", min=1)
]
ThreadsOption = Annotated[
    int | None, typer.Option(help="Threads per case (default: cores / jobs).", min=1)
]
SchedulerOption = Annotated[
    str | None,
    typer.Option(help="Dask scheduler address (tcp://host:8786): run the batch there."),
]
OverwriteOption = Annotated[
    bool, typer.Option(help="Run every case again, replacing earlier runs in its folder.")
]

EXIT_CASES_FAILED = 1
EXIT_INTERRUPTED = 130


def _print_invalid(error: CaseError) -> None:
    # soft_wrap: a problem stays on one line whatever the terminal width, so it can be grepped
    err.print(
        f"[bold red]error:[/] invalid case [bold]{escape(error.source)}[/]",
        highlight=False,
        soft_wrap=True,
    )
    for problem in error.problems:
        err.print(f"  - {problem.describe()}", markup=False, highlight=False, soft_wrap=True)


@app.command()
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
    table = _run_batch(case_paths, out_dir, overrides, sweeps, jobs, threads, scheduler, overwrite)
    _exit_after_batch(table)


def _exit_after_batch(table: list[dict]) -> None:
    failed = [row for row in table if row["status"] != "completed"]
    for row in failed:
        err.print(
            f"{row['folder']}: {row['status']}: {row['message']}",
            markup=False,
            highlight=False,
            soft_wrap=True,
        )
    raise typer.Exit(EXIT_CASES_FAILED if failed else 0)


def _run_batch(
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

    _check_path(folder_problem(out_dir), "--out")
    try:
        planned = batching.plan(
            case_paths,
            out_dir,
            overrides=overrides or [],
            sweeps=sweeps or [],
            overwrite=overwrite,
        )
    except CaseError as error:
        _fail_invalid(error)
    except ExceptionGroup as group:
        for error in group.exceptions:
            _print_invalid(error)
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


@app.command()
def study(
    case_paths: Annotated[list[Path], typer.Argument(metavar="CASE...", help="TOML case files.")],
    sweep: Annotated[
        str,
        typer.Option(
            "--sweep",
            help="The spacings: numerics.particle_spacing=DX1,DX2,... (two or more, coarse to "
            "fine in any order).",
        ),
    ],
    out_dir: Annotated[
        Path,
        typer.Option(
            "--out", help="Study folder: the batch's run folders, STUDY.md, study.json, a PNG."
        ),
    ] = Path("runs/study"),
    quantity: Annotated[
        str | None,
        typer.Option(
            help="What to follow: q_star (default with an overtopping line), gauge:NAME:height, "
            "probe:NAME:max, or a dotted summary.json key (fluid_extent.x_max_m)."
        ),
    ] = None,
    target: Annotated[
        str, typer.Option(help="Change from one refinement to the next to aim below, e.g. 5%.")
    ] = "5%",
    assumed_order: Annotated[
        float, typer.Option(help="Richardson order where the runs show none.", min=0.1)
    ] = 1.0,
    overrides: SetOption = None,
    jobs: JobsOption = None,
    threads: ThreadsOption = None,
    scheduler: SchedulerOption = None,
    overwrite: OverwriteOption = False,
) -> None:
    """How fine must dx be? Run the cases over the spacings, extrapolate the quantity to
    dx -> 0 and write its error against wall time (DIR/STUDY.md, study.json, PNG)."""
    from sphflume.studies import study as studying

    chosen = _study_quantity(case_paths, quantity, overrides)
    try:
        limit = studying.parse_target(target)
    except ValueError as error:
        _fail_usage(f"--target {error}")
    _check_sweep(sweep)
    table = _run_batch(case_paths, out_dir, overrides, [sweep], jobs, threads, scheduler, overwrite)
    command = _study_command(case_paths, sweep, out_dir, chosen.text, target, overrides)
    data = studying.write_study(table, out_dir, chosen, limit, command, assumed_order)
    for case, item in data["cases"].items():
        value = item["extrapolation"]["value"]
        shown = "none" if value is None else f"{value:.5g}"
        out.print(f"{case}: extrapolated {chosen.text} = {shown}", markup=False, highlight=False)
    out.print(
        f"wrote {out_dir / studying.PAGE}, {out_dir / studying.RECORD} and "
        f"{out_dir / studying.PLOT}",
        markup=False,
        highlight=False,
        soft_wrap=True,
    )
    _exit_after_batch(table)


def _study_command(case_paths, sweep, out_dir, quantity, target, overrides) -> str:
    """The command as the page shows it (what reruns the same study)."""
    import shlex

    words = ["sphflume", "study", *map(str, case_paths), "--sweep", sweep]
    words += ["--quantity", quantity, "--target", target, "--out", str(out_dir)]
    for override in overrides or []:
        words += ["--set", override]
    return shlex.join(words)


def _check_sweep(sweep: str) -> None:
    from sphflume import batch as batching
    from sphflume.studies.study import SPACING_KEY

    try:
        key, values = batching.parse_sweep(sweep)
    except CaseError as error:
        _fail_invalid(error)
    if key != SPACING_KEY or len(values) < 2:
        _fail_usage(
            f"--sweep {sweep}: a study sweeps {SPACING_KEY} over two or more values, e.g. "
            f"{SPACING_KEY}=0.1,0.075,0.05"
        )


def _study_quantity(case_paths: list[Path], text: str | None, overrides: list[str] | None):
    """The quantity asked for (or each case's default), checked against every case: exit 2
    with the reason where it cannot be measured."""
    from sphflume.studies.quantities import QuantityError, default_quantity, parse_quantity

    cases = []
    for path in case_paths:
        try:
            cases.append(read_case(path, overrides or []))
        except CaseError as error:
            _fail_invalid(error)
    try:
        chosen = parse_quantity(text) if text else None
    except QuantityError as error:
        _fail_usage(f"--quantity {error}")
    if chosen is None:
        defaults = {default_quantity(case) for case in cases}
        if None in defaults or len(defaults) != 1:
            _fail_usage(
                "--quantity: give one (q_star is the default only where every case has an "
                "overtopping line; allowed: q_star, gauge:NAME:height, probe:NAME:max, or a "
                "dotted summary.json key such as fluid_extent.x_max_m)"
            )
        chosen = defaults.pop()
    for path, case in zip(case_paths, cases, strict=True):
        problem = _quantity_problem(chosen, case)
        if problem:
            _fail_usage(f"--quantity {chosen.text}: {path}: {problem}")
    return chosen


def _quantity_problem(quantity, case) -> str | None:
    if quantity.kind == "q_star" and case.overtopping is None:
        return "the case has no overtopping line ([overtopping])"
    if quantity.kind == "gauge" and quantity.name not in {g.name for g in case.gauges}:
        known = ", ".join(g.name for g in case.gauges) or "none"
        return f"no gauge named {quantity.name!r} (the case's gauges: {known})"
    if quantity.kind == "probe" and quantity.name not in {p.name for p in case.pressure_probes}:
        known = ", ".join(p.name for p in case.pressure_probes) or "none"
        return f"no pressure probe named {quantity.name!r} (the case's probes: {known})"
    return None


@app.command()
def report(
    run_dir: Annotated[Path, typer.Argument(metavar="DIR", help="Output folder of a run.")],
    plots_dir: Annotated[
        Path | None, typer.Option("--out", help="Where the PNGs go (default: DIR/report).")
    ] = None,
    snapshots: Annotated[int, typer.Option(help="Particle snapshots shown.", min=1)] = 4,
    color: Annotated[str, typer.Option(help="Colour particles by: pressure or speed.")] = (
        "pressure"
    ),
    x_range: Annotated[
        str | None,
        typer.Option("--x-range", help="Snapshot window X0,X1 in m (default: near the crest)."),
    ] = None,
    times: Annotated[
        str | None,
        typer.Option(
            "--times",
            help="Show the snapshots nearest these times T1,T2,... in s (instead of "
            "--snapshots spread evenly), e.g. the same instants of two runs.",
        ),
    ] = None,
) -> None:
    """Plot a finished or running case: gauges, overtopping, particle snapshots (PNG files)."""
    from sphflume.report import ReportError, write_report

    if plots_dir is not None:
        _check_path(folder_problem(plots_dir), "--out")
    elif run_dir.is_dir():
        _check_path(folder_problem(run_dir / "report"))
    if color not in ("pressure", "speed"):
        err.print(f"error: --color {color!r}: allowed are pressure, speed", markup=False)
        raise typer.Exit(EXIT_INVALID_CASE)
    window = None
    if x_range is not None:
        try:
            x0, x1 = (float(part) for part in x_range.split(","))
        except ValueError:
            err.print(f"error: --x-range {x_range!r}: give X0,X1, e.g. 20,30", markup=False)
            raise typer.Exit(EXIT_INVALID_CASE) from None
        window = (min(x0, x1), max(x0, x1))
    instants = None
    if times is not None:
        try:
            instants = [float(part) for part in times.split(",")]
        except ValueError:
            err.print(f"error: --times {times!r}: give T1,T2,... in s, e.g. 14.3,15", markup=False)
            raise typer.Exit(EXIT_INVALID_CASE) from None
    try:
        written, notes = write_report(
            run_dir, plots_dir, snapshots=snapshots, color=color, x_range=window, times=instants
        )
    except ReportError as error:
        err.print(f"error: {error}", markup=False, highlight=False, soft_wrap=True)
        raise typer.Exit(EXIT_INVALID_CASE) from None
    for note in notes:
        out.print(f"note: {note}", markup=False, highlight=False, soft_wrap=True)
    for path in written:
        out.print(f"wrote {path}", markup=False, highlight=False, soft_wrap=True)


@app.command()
def reanalyse(
    run_dirs: Annotated[
        list[Path], typer.Argument(metavar="DIR...", help="Output folders of finished runs.")
    ],
    waves: Annotated[
        str | None,
        typer.Option(
            help="The window of waves FIRST-LAST (e.g. 2-20) instead of the case's "
            "overtopping.first_wave and last_wave."
        ),
    ] = None,
) -> None:
    """Recompute summary.json's overtopping window, Q* and per-wave volumes, and its
    wave_analysis block, from the run's CSV series with this version's analysis (no rerun);
    the previous overtopping values are kept in the summary."""
    from sphflume.diagnostics import reanalysis
    from sphflume.diagnostics.wave_analysis import wave_analysis_line

    window = _wave_window(waves) if waves is not None else None
    failed = False
    for run_dir in run_dirs:
        problem = folder_problem(run_dir, create=False)
        if problem is not None:
            err.print(f"error: {problem}", markup=False, highlight=False, soft_wrap=True)
            failed = True
            continue
        try:
            result = reanalysis.reanalyse(run_dir, window)
        except reanalysis.ReanalysisError as error:
            err.print(f"error: {error}", markup=False, highlight=False, soft_wrap=True)
            failed = True
            continue
        lines = [f"{run_dir}: {wave_analysis_line(e)}" for e in result.wave_analysis or ()]
        if result.overtopping:
            lines.insert(
                0,
                f"{run_dir}: Q* {_q_text(result.previous_q_star)} -> {_q_text(result.q_star)}, "
                f"window {_window_text(result.previous_window)} -> {_window_text(result.window)}",
            )
        for line in lines:
            out.print(line, markup=False, highlight=False, soft_wrap=True)
        if result.warning:
            err.print(
                f"warning: {run_dir}: {result.warning}",
                markup=False,
                highlight=False,
                soft_wrap=True,
            )
    if failed:
        raise typer.Exit(EXIT_INVALID_CASE)


def _wave_window(text: str) -> tuple[int, int]:
    first, sep, last = text.partition("-")
    if sep and first.strip().isdigit() and last.strip().isdigit():
        window = (int(first), int(last))
        if 1 <= window[0] < window[1]:
            return window
    _fail_usage(f"--waves {text!r}: give FIRST-LAST with 1 <= FIRST < LAST, e.g. 2-20")


def _q_text(q_star: float | None) -> str:
    return "-" if q_star is None else f"{q_star:.4g}"


def _window_text(window: tuple[float | None, float | None]) -> str:
    start, end = window
    return "-" if start is None or end is None else f"{start:.2f}-{end:.2f} s"


def main() -> None:  # pragma: no cover - console entry point
    app()
