"""The Saville cross-code table: sphflume, the OpenFOAM VOF flume and DualSPHysics, computed
alike from each run's kept figures.

    python scripts/saville_crosscode.py keep-sphflume RUN_FOLDER [RUN_FOLDER ...]
    python scripts/saville_crosscode.py page

``keep-sphflume`` reduces finished sphflume runs of the Saville cases (their full series) to
``docs/validation/saville_runs/config{N}_dx{DX}/`` (summary, per-wave table, the comparison's
figures over waves 2-6); ``page`` writes ``docs/validation/saville_crosscode.md``,
``saville_resolution.md`` and ``saville_error_vs_wall_time.png`` from what is kept there, in
``docs/validation/openfoam_runs/`` (scripts/openfoam_study.py) and in
``docs/validation/dualsphysics_runs/``.
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path

from sphflume.analysis.reanalysis import overtopping_of
from sphflume.export.crosscode import error_plot, keep_run, load_kept, page, resolution_page
from sphflume.runtime.machine import describe

ROOT = Path(__file__).resolve().parents[1]
VALIDATION = ROOT / "docs" / "validation"


def keep_sphflume(folder: Path, commit: str | None = None) -> Path:
    summary = json.loads((folder / "summary.json").read_text(encoding="utf-8"))
    record_path = folder / "script_run.json"
    record = json.loads(record_path.read_text(encoding="utf-8")) if record_path.exists() else {}
    # a run of a page script recorded its CPU and commit; another ran here, at ``commit``
    summary["machine"] = record.get("cpu") or describe()["cpu"]
    summary["commit"] = record.get("commit") or commit
    integrator = summary["inputs"]["numerics"].get("integrator")
    if integrator != "leapfrog":  # the shipped solver's; another is named in the table
        summary["solver"] = integrator.replace("_", "-")
    overtopping, _ = overtopping_of(folder, summary, waves=(2, 6))
    inputs = summary["inputs"]
    config = inputs["case"]["name"].removeprefix("saville_config")
    dx = inputs["numerics"]["particle_spacing"]
    return keep_run(
        folder, VALIDATION / "saville_runs" / f"config{config}_dx{dx:g}", summary, overtopping
    )


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    commands = parser.add_subparsers(dest="command", required=True)
    keep = commands.add_parser("keep-sphflume")
    keep.add_argument("folders", type=Path, nargs="+")
    keep.add_argument("--commit", help="the commit the runs were made at (without a record)")
    commands.add_parser("page")
    args = parser.parse_args()
    if args.command == "keep-sphflume":
        for folder in args.folders:
            print(keep_sphflume(folder, args.commit))
        return
    sphflume = load_kept(VALIDATION / "saville_runs")
    openfoam = load_kept(VALIDATION / "openfoam_runs")
    text = page(sphflume, openfoam, load_kept(VALIDATION / "dualsphysics_runs"))
    (VALIDATION / "saville_crosscode.md").write_text(text, encoding="utf-8")
    resolution = resolution_page(sphflume, openfoam)
    (VALIDATION / "saville_resolution.md").write_text(resolution, encoding="utf-8")
    error_plot(VALIDATION / "saville_error_vs_wall_time.png", sphflume, openfoam)


if __name__ == "__main__":
    main()
