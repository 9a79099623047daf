"""Recompute a finished run's overtopping statistics from its CSV series.

The window, Q and Q* of summary.json are derived from ``overtopping.csv`` and the ``toe`` column
of ``gauges.csv`` when the run ends. When that analysis changes (a better wave count), a run of
hours need not be repeated: the series hold everything it needs.
"""

from __future__ import annotations

import datetime
import json
from dataclasses import dataclass
from pathlib import Path

from sphflume import __version__
from sphflume.build import build_setup, incident_array
from sphflume.case.io import CaseError, validate_saved_case
from sphflume.diagnostics.recorder import gauge_columns, overtopping_block
from sphflume.output.series import CsvSeries
from sphflume.output.summary import write_json


class ReanalysisError(ValueError):
    """A folder that cannot be reanalysed (no summary, no overtopping series, bad case)."""


@dataclass(frozen=True)
class Reanalysis:
    """Q* and the window before and after (None where there was none)."""

    folder: Path
    previous_q_star: float | None
    q_star: float | None
    previous_window: tuple[float | None, float | None]
    window: tuple[float | None, float | None]
    warning: str | None = None


def reanalyse(folder: str | Path, waves: tuple[int, int] | None = None) -> Reanalysis:
    """Rewrite ``folder/summary.json``'s overtopping block from the run's series with this
    version's analysis; the previous Q* and window are kept under ``overtopping.reanalysed``.
    ``waves`` = (first, last) sets the window instead of the case's
    ``overtopping.first_wave`` and ``last_wave``."""
    folder = Path(folder)
    summary = _read_summary(folder)
    block, t_last = overtopping_of(folder, summary, waves)
    previous = summary.get("overtopping") or {}
    warning = _unfinished(summary, t_last)
    block["reanalysed"] = {
        "date": datetime.datetime.now(datetime.UTC).strftime("%Y-%m-%d %H:%M UTC"),
        "sphflume_version": __version__,
        "previous_q_star": previous.get("q_star"),
        "previous_window": previous.get("window"),
        "warning": warning,
    }
    summary["overtopping"] = block
    write_json(folder / "summary.json", summary)
    return Reanalysis(
        folder,
        previous.get("q_star"),
        block.get("q_star"),
        _window(previous),
        _window(block),
        warning,
    )


def overtopping_of(
    folder: str | Path, summary: dict | None = None, waves: tuple[int, int] | None = None
) -> tuple[dict, float]:
    """The overtopping block this version computes from a run's series (for the window of
    ``waves``, else the case's), and the series' last time; nothing is written."""
    folder = Path(folder)
    summary = _read_summary(folder) if summary is None else summary
    source = str(folder / "summary.json")
    try:
        setup = build_setup(validate_saved_case(summary["inputs"], source), source)
    except (KeyError, CaseError) as error:
        raise ReanalysisError(f"{source}: no valid case inputs ({error})") from None
    line_path = folder / "overtopping.csv"
    if not line_path.exists():
        raise ReanalysisError(f"{line_path} not found: the case has no overtopping line")
    line = CsvSeries.load(line_path).to_array()
    if line.size == 0:
        raise ReanalysisError(f"{line_path} holds no samples")
    gauges_path = folder / "gauges.csv"
    gauges = CsvSeries.load(gauges_path) if gauges_path.exists() else None
    toe, offshore = gauge_columns(gauges, incident_array(setup.case))
    return overtopping_block(setup, line, toe, offshore, waves), float(line[-1, 0])


def _unfinished(summary: dict, t_last: float) -> str | None:
    """What to say of a run that did not reach its duration: its window may be short."""
    status = summary.get("status", "unknown")
    if status == "completed":
        return None
    return (
        f"the run is {status} (its series end at t = {t_last:.4g} s): the window may miss "
        "waves it would have counted, and Q* is over what there is"
    )


def _read_summary(folder: Path) -> dict:
    path = folder / "summary.json"
    try:
        return json.loads(path.read_text(encoding="utf-8"))
    except OSError:
        raise ReanalysisError(f"{path} not found: not the output folder of a run") from None
    except ValueError as error:
        raise ReanalysisError(f"{path} is not valid JSON ({error})") from None


def _window(block: dict) -> tuple[float | None, float | None]:
    window = block.get("window") or {}
    return window.get("t_start_s"), window.get("t_end_s")
