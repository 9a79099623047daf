"""`sphflume run`: run a case (or resume it) into an output folder."""

from __future__ import annotations

from pathlib import Path
from typing import Annotated

import typer

from sphflume.cli.common import (
    SetOption,
    check_path,
    fail_usage,
    load_checkpoint_setup,
    load_setup,
    out,
    print_wave_warnings,
)
from sphflume.output.paths import folder_problem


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
    from sphflume.simulation.checkpoint import CHECKPOINT, ResumeError
    from sphflume.simulation.loop import holds_run, run_setup

    if resume and overwrite:
        fail_usage("--resume and --overwrite exclude each other")
    if resume and not (out_dir / CHECKPOINT).exists():
        fail_usage(f"{out_dir} holds no {CHECKPOINT} to resume from")
    if case_path is not None:
        setup = load_setup(case_path, overrides)
    elif resume:
        setup = load_checkpoint_setup(out_dir / CHECKPOINT, overrides)
    else:
        fail_usage("give a CASE file (or --resume --out DIR to continue the run there)")
    check_path(folder_problem(out_dir), "--out")
    print_wave_warnings({"waves": setup.wave_notes()})
    if holds_run(out_dir) and not (overwrite or resume):
        fail_usage(
            f"{out_dir} already holds a run; choose another --out, add --resume to continue it "
            "or --overwrite to replace it"
        )
    try:
        summary = run_setup(
            setup, out_dir, threads=threads, console=out, overwrite=overwrite, resume=resume
        )
    except ResumeError as error:
        fail_usage(f"cannot resume: {error}")
    raise typer.Exit(summary.exit_code)
