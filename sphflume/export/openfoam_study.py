"""The Saville configurations in the OpenFOAM flume, one after another: export each case and
mesh, run it (resuming a stopped run), read it back, and keep what the Saville page needs."""

from __future__ import annotations

import json
import subprocess
from collections.abc import Iterable
from pathlib import Path

import numpy as np

from sphflume.case.io import read_case
from sphflume.export.crosscode import keep_run
from sphflume.export.openfoam import ExportSettings, export_openfoam
from sphflume.export.openfoam_reader import OpenFoamRunError, read_openfoam_run

KEPT = Path("docs") / "validation" / "openfoam_runs"
DECIMATED_INTERVAL = 0.1  # s between the kept samples of the gauge and crest series


def run_name(config: int, dx: float) -> str:
    return f"config{config}_dx{dx:g}"


def run_study(
    root: Path,
    work: Path,
    configs: Iterable[int],
    spacings: Iterable[float],
    wave_height: float | None,
    duration: float,
    run: bool = True,
    kept: Path | None = None,
) -> list[Path]:
    """Export, run and read every (configuration, dx); return the kept folders."""
    kept = kept or root / KEPT
    out = []
    for config in configs:
        for dx in spacings:
            folder = work / run_name(config, dx)
            if run:
                _export_once(root, folder, config, dx, wave_height, duration)
                _run(folder)
            try:
                out.append(keep(folder, kept / run_name(config, dx)))
            except OpenFoamRunError as error:
                print(f"{folder}: {error}")
    return out


def _export_once(root, folder, config, dx, wave_height, duration) -> None:
    if (folder / "sphflume_case.json").exists():
        return  # a resumed run keeps its mesh and settings
    case = read_case(root / "cases" / "saville" / f"config{config}.toml")
    settings = ExportSettings(wave_height=wave_height, dx=dx, duration=duration)
    export_openfoam(case, folder, settings)


def _run(folder: Path) -> None:
    with open(folder / "run.out", "a", encoding="utf-8") as log:
        subprocess.run([str(folder / "run.sh")], stdout=log, stderr=subprocess.STDOUT, check=False)


def keep(folder: Path, kept: Path) -> Path:
    """Read the run in ``folder`` and keep its summary, per-wave table and decimated series."""
    read = folder / "sphflume_run"
    summary = read_openfoam_run(folder, read)
    keep_run(read, kept, summary, summary["overtopping"])
    for name in ("gauges.csv", "crest.csv", "overtopping.csv"):
        _decimate(read / name, kept / name)
    return kept


def _decimate(source: Path, target: Path) -> None:
    lines = source.read_text(encoding="utf-8").splitlines()
    comments = [line for line in lines if line.startswith("#")]
    rows = [line for line in lines if not line.startswith("#")]
    header, body = rows[0], rows[1:]
    t = np.array([float(line.split(",", 1)[0]) for line in body])
    keep_rows = [k for k, tk in enumerate(t) if _on_grid(tk)]
    target.write_text(
        "\n".join([*comments, header, *(body[k] for k in keep_rows)]) + "\n", encoding="utf-8"
    )


def _on_grid(t: float) -> bool:
    steps = t / DECIMATED_INTERVAL
    return abs(steps - round(steps)) < 1e-6


def kept_summaries(kept: Path) -> dict[str, dict]:
    """The kept summaries by run name."""
    return {
        path.parent.name: json.loads(path.read_text(encoding="utf-8"))
        for path in sorted(kept.glob("*/summary.json"))
    }
