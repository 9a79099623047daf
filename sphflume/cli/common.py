"""What the subcommands share: the consoles, exit codes, common options, and loading a case or a
checkpoint's case with its errors printed.
"""

from __future__ import annotations

from pathlib import Path
from typing import Annotated

import typer
from rich.console import Console
from rich.markup import escape

from sphflume.case.io import CaseError, case_from_data, read_case
from sphflume.output.streams import SturdyStream

# a closed pipe or a hung-up terminal stops the printing, not the run
out = Console(file=SturdyStream("stdout"))


err = Console(file=SturdyStream("stderr"), stderr=True)


EXIT_INVALID_CASE = 2


SetOption = Annotated[
    list[str] | None,
    typer.Option("--set", help="Override a case value by its dotted key, e.g. run.duration=2."),
]


def fail_invalid(error: CaseError) -> None:
    print_invalid(error)
    raise typer.Exit(EXIT_INVALID_CASE)


def load_setup(case_path: Path, overrides: list[str] | None):
    from sphflume.build.setup import build_setup

    try:
        case = read_case(case_path, overrides or [])
        return build_setup(case, str(case_path))
    except CaseError as error:
        fail_invalid(error)


def load_checkpoint_setup(checkpoint: Path, overrides: list[str] | None):
    """The setup of the case a checkpoint holds, with ``--set`` overrides applied."""
    from sphflume.build.setup import build_setup
    from sphflume.simulation.checkpoint import ResumeError, read_checkpoint_case

    try:
        data = read_checkpoint_case(checkpoint)
    except ResumeError as error:
        fail_usage(f"cannot resume: {error}")
    try:
        return build_setup(case_from_data(data, str(checkpoint), overrides or []), str(checkpoint))
    except CaseError as error:
        fail_invalid(error)


def print_wave_warnings(info: dict) -> None:
    """What the case asks of its waves that is legal but probably not meant."""
    for warning in (info["waves"] or {}).get("warnings", []):
        err.print(f"warning: {warning}", markup=False, highlight=False, soft_wrap=True)


def fail_usage(message: str) -> None:
    err.print(f"error: {message}", markup=False, highlight=False, soft_wrap=True)
    raise typer.Exit(EXIT_INVALID_CASE)


def check_path(problem: str | None, option: str | None = None) -> None:
    """Refuse a path the command could not write (exit 2), before anything is written."""
    if problem is not None:
        fail_usage(f"{option}: {problem}" if option else problem)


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


def print_invalid(error: CaseError) -> None:
    # soft_wrap: a problem stays on one line whatever the terminal width, so it can be grepped
    err.print(
        f"[bold red]error:[/] invalid case [bold]{escape(error.source)}[/]",
        highlight=False,
        soft_wrap=True,
    )
    for problem in error.problems:
        err.print(f"  - {problem.describe()}", markup=False, highlight=False, soft_wrap=True)
