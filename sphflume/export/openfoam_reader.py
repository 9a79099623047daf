"""An OpenFOAM run of an exported flume read back as a sphflume run folder: ``gauges.csv``,
``overtopping.csv``, ``crest.csv`` and a ``summary.json`` whose overtopping block comes from
the same analysis as sphflume's own runs (the same wave count, window, Q* and per-wave
volumes), so the two codes' figures are computed alike.

What is read from the case folder (written by :func:`sphflume.export.openfoam.export_openfoam`):
``postProcessing/gauge_<name>/<t0>/alpha.water`` (a vertical line of probes per gauge, summed
into the water column's height), ``postProcessing/overtopping/<t0>/surfaceFieldValue.dat``
(the water's volume flux through the overtopping line each time step) and
``postProcessing/crest_line/<t0>/{alpha.water,U}`` (the water over the crest's seaward edge).
A resumed run writes a new ``<t0>`` folder; the pieces are joined in time, the later one
taking over where they overlap.
"""

from __future__ import annotations

import datetime
import json
import re
from pathlib import Path
from typing import Any

import numpy as np

from sphflume.build.setup import build_setup
from sphflume.case.io import case_to_dict, validate_saved_case
from sphflume.export.openfoam import GAUGE_SAMPLE, OPENFOAM_VERSION, THICKNESS
from sphflume.output.series import CsvSeries
from sphflume.output.summary import write_json
from sphflume.probes.recorder import line_summary
from sphflume.runtime.machine import describe
from sphflume.version import __version__

_VECTOR = re.compile(r"\(([^()]*)\)")


class OpenFoamRunError(ValueError):
    """A folder without the OpenFOAM outputs that the reader needs."""


def read_openfoam_run(case_folder: str | Path, out: str | Path) -> dict[str, Any]:
    """Write sphflume's series and summary of the OpenFOAM run in ``case_folder`` into ``out``;
    return the summary."""
    case_folder, out = Path(case_folder), Path(out)
    exported = _exported(case_folder)
    case = validate_saved_case(exported["case"], str(case_folder / "sphflume_case.json"))
    setup = build_setup(case, str(case_folder))
    out.mkdir(parents=True, exist_ok=True)
    t = _sample_times(case_folder, case)
    gauges = _write_gauges(case_folder, case, t, setup.profile.still_water_level, out)
    line = _write_overtopping(case_folder, t, exported["crest_x"], out)
    _write_crest(case_folder, t, exported["crest_x"], out)
    overtopping = line_summary(setup, line, gauges)
    summary = {
        "status": "completed" if t[-1] >= exported["duration"] - 1e-6 else "interrupted",
        "message": "",
        "case": case.case.name,
        "code": OPENFOAM_VERSION + " interFoam",
        "mesh": exported["mesh"],
        "wave": exported["wave"],
        "simulated_time_s": float(t[-1]),
        "steps": _steps(case_folder),
        "wall_time_s": _wall_time(case_folder),
        "machine": _machine(case_folder),
        "threads": 1,  # interFoam in serial
        "overtopping": overtopping,
        "read": {
            "date": datetime.datetime.now(datetime.UTC).strftime("%Y-%m-%d %H:%M UTC"),
            "sphflume_version": __version__,
            "folder": str(case_folder),
        },
        "inputs": case_to_dict(case),
    }
    write_json(out / "summary.json", summary)
    return summary


def _exported(case_folder: Path) -> dict[str, Any]:
    path = case_folder / "sphflume_case.json"
    try:
        return json.loads(path.read_text(encoding="utf-8"))
    except OSError:
        raise OpenFoamRunError(
            f"{path} not found: not a case folder written by sphflume export openfoam"
        ) from None


def _sample_times(case_folder: Path, case) -> np.ndarray:
    """The gauges' sample times (every ``output.probe_interval``), as the probes wrote them."""
    name = case.gauges[0].name if case.gauges else "crest_line"
    rows = _probe_rows(case_folder / "postProcessing" / _gauge_object(name), "alpha.water")
    return rows[:, 0]


def _gauge_object(name: str) -> str:
    return name if name == "crest_line" else f"gauge_{name}"


def _pieces(folder: Path, file: str) -> list[Path]:
    """The files of one function object's output, one per start time, in time order."""
    if not folder.is_dir():
        raise OpenFoamRunError(f"{folder} not found: has the run started?")
    starts = sorted((p for p in folder.iterdir() if p.is_dir()), key=lambda p: float(p.name))
    files = [p / file for p in starts if (p / file).exists()]
    if not files:
        raise OpenFoamRunError(f"no {file} under {folder}")
    return files


def _joined(rows: list[np.ndarray]) -> np.ndarray:
    """Rows of several pieces (first column time): each later piece replaces the overlap."""
    out = rows[0]
    for piece in rows[1:]:
        if len(piece):
            out = np.vstack([out[out[:, 0] < piece[0, 0]], piece])
    return out


def _probe_rows(folder: Path, field: str) -> np.ndarray:
    """Rows (t, value of each probe) of a probes function object's scalar field; a vector
    field gives its x component."""
    pieces = []
    for path in _pieces(folder, field):
        rows = []
        for line in path.read_text(encoding="ascii").splitlines():
            if not line or line.startswith("#"):
                continue
            if "(" in line:
                time = float(line.split(None, 1)[0])
                values = [float(v.split()[0]) for v in _VECTOR.findall(line)]
                rows.append([time, *values])
            else:
                rows.append([float(v) for v in line.split()])
        pieces.append(np.array(rows, dtype=float).reshape(len(rows), -1))
    return _joined(pieces)


def _column_height(rows: np.ndarray) -> np.ndarray:
    """The water column's height on a line of probes GAUGE_SAMPLE apart (sum of alpha)."""
    return np.clip(rows[:, 1:], 0.0, 1.0).sum(axis=1) * GAUGE_SAMPLE


def _on(t: np.ndarray, rows: np.ndarray, values: np.ndarray) -> np.ndarray:
    return np.interp(t, rows[:, 0], values)


def _write_gauges(case_folder: Path, case, t: np.ndarray, level: float, out: Path) -> CsvSeries:
    names = [g.name for g in case.gauges]
    series = CsvSeries(
        out / "gauges.csv",
        ["t", *names],
        "free-surface elevation above still water (m), OpenFOAM water column",
    )
    columns = []
    for gauge in case.gauges:
        rows = _probe_rows(
            case_folder / "postProcessing" / _gauge_object(gauge.name), "alpha.water"
        )
        bed = _first_probe_z(case_folder, gauge.name) - 0.5 * GAUGE_SAMPLE
        columns.append(_on(t, rows, bed + _column_height(rows) - level))
    for k, time in enumerate(t):
        series.append([time, *(c[k] for c in columns)])
    series.flush()
    return series


def _first_probe_z(case_folder: Path, name: str) -> float:
    path = _pieces(case_folder / "postProcessing" / _gauge_object(name), "alpha.water")[0]
    for line in path.read_text(encoding="ascii").splitlines():
        if line.startswith("# Probe 0"):
            return float(_VECTOR.search(line).group(1).split()[2])
    raise OpenFoamRunError(f"{path}: no probe positions in its header")


def _write_overtopping(case_folder: Path, t: np.ndarray, crest_x: float, out: Path) -> np.ndarray:
    """The overtopped volume per metre of width: the water's flux through the line each time
    step (m^3/s over the mesh's thickness) times the step, summed."""
    pieces = []
    for path in _pieces(case_folder / "postProcessing" / "overtopping", "surfaceFieldValue.dat"):
        rows = np.loadtxt(path, comments="#", ndmin=2)
        pieces.append(rows)
    rows = _joined(pieces)
    time, flux = rows[:, 0], rows[:, 1] / THICKNESS
    steps = np.diff(np.concatenate([[0.0], time]))
    volume = np.cumsum(flux * steps)
    sampled = np.interp(t, time, volume, left=0.0)
    discharge = np.gradient(sampled, t) if len(t) > 1 else np.zeros_like(t)
    series = CsvSeries(
        out / "overtopping.csv",
        ["t", "volume_m2", "discharge_m2_s"],
        f"overtopped volume per metre of width across x = {crest_x:g} m (OpenFOAM)",
    )
    for row in zip(t, sampled, discharge, strict=True):
        series.append(list(row))
    series.flush()
    return series.to_array()


def _write_crest(case_folder: Path, t: np.ndarray, crest_x: float, out: Path) -> None:
    """Depth of water over the crest's seaward edge and its depth-averaged velocity."""
    folder = case_folder / "postProcessing" / "crest_line"
    alpha = _probe_rows(folder, "alpha.water")
    u = _probe_rows(folder, "U")
    n = min(len(alpha), len(u))
    alpha, u = alpha[:n], u[:n]
    depth = _column_height(alpha)
    water_u = (np.clip(alpha[:, 1:], 0.0, 1.0) * u[:, 1:]).sum(axis=1) * GAUGE_SAMPLE
    velocity = np.where(depth > 1e-3, water_u / np.maximum(depth, 1e-12), 0.0)
    series = CsvSeries(
        out / "crest.csv",
        ["t", "depth_m", "velocity_m_s"],
        f"water over the crest at x = {crest_x:g} m (OpenFOAM)",
    )
    for row in zip(t, _on(t, alpha, depth), _on(t, alpha, velocity), strict=True):
        series.append(list(row))
    series.flush()


def _machine(case_folder: Path) -> str:
    """The CPU the run recorded at its start (run.sh), else this machine's."""
    path = case_folder / "machine.txt"
    if path.exists() and path.read_text(encoding="utf-8").strip():
        return path.read_text(encoding="utf-8").strip()
    return describe()["cpu"]


def _log_lines(case_folder: Path) -> list[str]:
    path = case_folder / "log.interFoam"
    return path.read_text(encoding="ascii", errors="replace").splitlines() if path.exists() else []


def _steps(case_folder: Path) -> int:
    return sum(1 for line in _log_lines(case_folder) if line.startswith("Time = "))


def _wall_time(case_folder: Path) -> float:
    """Wall time of the run, summed over its restarts (each restart's clock starts at 0)."""
    total, last = 0.0, 0.0
    for line in _log_lines(case_folder):
        if line.startswith("ExecutionTime"):
            clock = float(line.split("ClockTime =")[1].split()[0])
            if clock < last:
                total += last
            last = clock
    return total + last
