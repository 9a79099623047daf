"""`sphflume study`: a resolution study (a batch over particle spacings) and its error against wall
time.
"""

from __future__ import annotations

from pathlib import Path
from typing import Annotated

import typer

from sphflume.case.io import CaseError, read_case
from sphflume.cli.batch import exit_after_batch, run_batch
from sphflume.cli.common import (
    JobsOption,
    OverwriteOption,
    SchedulerOption,
    SetOption,
    ThreadsOption,
    fail_invalid,
    fail_usage,
    out,
)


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
        fail_usage(f"--target {error}")
    _check_sweep(sweep)
    table = run_batch(case_paths, out_dir, overrides, [sweep], jobs, threads, scheduler, overwrite)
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
    exit_after_batch(table)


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
        fail_invalid(error)
    if key != SPACING_KEY or len(values) < 2:
        fail_usage(
            f"--sweep {sweep}: a study sweeps {SPACING_KEY} over two or more values, e.g. "
            f"{SPACING_KEY}=0.1,0.075,0.05"
        )


def _study_quantity(case_paths: list[Path], text: str | None, overrides: list[str] | None):
    """The quantity asked for (or each case's default), checked against every case: exit 2
    with the reason where it cannot be measured."""
    from sphflume.case.quantities import QuantityError, default_quantity, parse_quantity

    cases = []
    for path in case_paths:
        try:
            cases.append(read_case(path, overrides or []))
        except CaseError as error:
            fail_invalid(error)
    try:
        chosen = parse_quantity(text) if text else None
    except QuantityError as error:
        fail_usage(f"--quantity {error}")
    if chosen is None:
        defaults = {default_quantity(case) for case in cases}
        if None in defaults or len(defaults) != 1:
            fail_usage(
                "--quantity: give one (q_star is the default only where every case has an "
                "overtopping line; allowed: q_star, gauge:NAME:height, probe:NAME:max, or a "
                "dotted summary.json key such as fluid_extent.x_max_m)"
            )
        chosen = defaults.pop()
    for path, case in zip(case_paths, cases, strict=True):
        problem = _quantity_problem(chosen, case)
        if problem:
            fail_usage(f"--quantity {chosen.text}: {path}: {problem}")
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
