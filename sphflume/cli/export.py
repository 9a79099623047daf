"""`sphflume export`: a case file as another code's case, and that code's run read back.

sphflume export openfoam CASE --out DIR [--wave-height H] [--dx DX] [--duration T]
sphflume export openfoam-results DIR --out RUN_DIR
"""

from __future__ import annotations

from pathlib import Path
from typing import Annotated

import typer

from sphflume.cli.common import SetOption, err, fail_invalid, fail_usage, out

app = typer.Typer(
    no_args_is_help=True,
    help="Write a case for another code (OpenFOAM interFoam) and read its run back.",
)


@app.command("openfoam")
def openfoam(
    case_path: Annotated[Path, typer.Argument(metavar="CASE", help="A sphflume case file.")],
    out_dir: Annotated[Path, typer.Option("--out", help="The OpenFOAM case folder to write.")],
    wave_height: Annotated[
        float | None,
        typer.Option(help="The inlet wave's height (m); default: the case's wave_height."),
    ] = None,
    dx: Annotated[
        float | None, typer.Option(help="Cells along x (m); default: the particle spacing.")
    ] = None,
    dz: Annotated[
        float | None,
        typer.Option(help="Cells in z through the free-surface band (m); default: dx / 2."),
    ] = None,
    duration: Annotated[
        float | None, typer.Option(help="Simulated time (s); default: the case's run.duration.")
    ] = None,
    wave_theory: Annotated[
        str, typer.Option(help="The inlet wave's theory: StokesI, StokesII, StokesV, cnoidal.")
    ] = "StokesII",
    overrides: SetOption = None,
) -> None:
    """Write an OpenFOAM (interFoam, v1912) case of a flume case: the same profile as a
    body-fitted mesh, the still water, an inlet wave with active absorption, the gauges and the
    overtopping line. Run it with DIR/run.sh; read it back with `export openfoam-results`."""
    from sphflume.case.io import CaseError, read_case
    from sphflume.export.openfoam import ExportError, ExportSettings, export_openfoam

    for name, value in (
        ("--wave-height", wave_height),
        ("--dx", dx),
        ("--dz", dz),
        ("--duration", duration),
    ):
        if value is not None and not value > 0.0:
            fail_usage(f"{name} must be positive, not {value}")
    try:
        case = read_case(case_path, overrides or [])
    except CaseError as error:
        fail_invalid(error)
    settings = ExportSettings(
        wave_height=wave_height, wave_theory=wave_theory, dx=dx, dz_fine=dz, duration=duration
    )
    try:
        exported = export_openfoam(case, out_dir, settings)
    except ExportError as error:
        fail_usage(f"{case_path}: {error}")
    except OSError as error:
        fail_usage(f"cannot write {out_dir}: {error}")
    out.print(
        f"{exported.folder}: {exported.cells:,} cells (dx {exported.dx:g} m, dz "
        f"{exported.dz_fine:g} m at the surface), inlet wave H = {exported.wave_height:g} m, "
        f"{exported.duration:g} s."
        f" Run it with {exported.folder}/run.sh, then: sphflume export openfoam-results "
        f"{exported.folder} --out RUN_DIR",
        markup=False,
        highlight=False,
        soft_wrap=True,
    )


@app.command("openfoam-results")
def openfoam_results(
    foam_dir: Annotated[
        Path, typer.Argument(metavar="DIR", help="A case folder written by `export openfoam`.")
    ],
    out_dir: Annotated[Path, typer.Option("--out", help="The sphflume run folder to write.")],
) -> None:
    """Read an OpenFOAM run back as a sphflume run folder: gauges.csv, overtopping.csv,
    crest.csv and summary.json, its Q* and per-wave volumes by sphflume's own analysis."""
    from sphflume.export.openfoam_reader import OpenFoamRunError, read_openfoam_run

    try:
        summary = read_openfoam_run(foam_dir, out_dir)
    except (OpenFoamRunError, OSError) as error:
        fail_usage(f"{foam_dir}: {error}")
    block = summary["overtopping"]
    q_star = block.get("q_star")
    if block.get("message"):
        err.print(f"note: {block['message']}", markup=False, highlight=False, soft_wrap=True)
    out.print(
        f"{out_dir}: {summary['status']} to t = {summary['simulated_time_s']:g} s; Q* "
        f"{'-' if q_star is None else format(q_star, '.4f')}",
        markup=False,
        highlight=False,
        soft_wrap=True,
    )
