"""`sphflume validate`: check a case, build its particles and report counts, h, c0 and the step and
wall-time estimates.
"""

from __future__ import annotations

import json
import sys
from pathlib import Path
from typing import Annotated

import typer
from rich.markup import escape
from rich.table import Table

from sphflume.cli.common import SetOption, load_setup, out, print_wave_warnings
from sphflume.runtime.threads import usable_cores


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
    setup = load_setup(case_path, overrides)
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
    print_wave_warnings(info)


def _wall_time_estimate(setup, info: dict, calibrate: bool) -> dict | None:
    from sphflume.runtime import throughput
    from sphflume.runtime.threads import default_threads, threads_by_size
    from sphflume.simulation.calibrate import calibrate as calibrated

    particles, steps = info["particles"]["total"], info["steps_estimate"]
    if calibrate:
        import numba

        threads = default_threads(particles)  # what a run would use now
        numba.set_num_threads(threads)
        return calibrated(setup, steps, threads).as_dict()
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
