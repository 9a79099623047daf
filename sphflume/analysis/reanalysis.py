"""Recompute a finished run's overtopping statistics and wave analysis from its CSV series.

The window, Q and Q* of summary.json are derived from ``overtopping.csv`` and the ``toe`` column
of ``gauges.csv`` when the run ends, and the ``wave_analysis`` block from ``gauges.csv``. When
that analysis changes (a better wave count), a run of hours need not be repeated: the series
hold everything it needs.
"""

from __future__ import annotations

import datetime
import json
from dataclasses import dataclass
from pathlib import Path

from sphflume.analysis.wave_analysis import wave_analysis_block
from sphflume.build.setup import Setup, build_setup
from sphflume.case.io import CaseError, validate_saved_case
from sphflume.output.series import CsvSeries
from sphflume.output.summary import write_json
from sphflume.probes.recorder import line_summary
from sphflume.version import __version__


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
    wave_analysis: list[dict] | None = None
    overtopping: bool = True  # False: a run without an overtopping line, waves analysed only


def reanalyse(folder: str | Path, waves: tuple[int, int] | None = None) -> Reanalysis:
    """Rewrite ``folder/summary.json``'s overtopping block from the run's series with this
    version's analysis; the previous Q* and window are kept under ``overtopping.reanalysed``.
    ``waves`` = (first, last) sets the window instead of the case's
    ``overtopping.first_wave`` and ``last_wave``. A case with ``[[wave_analysis]]`` gets its
    ``wave_analysis`` block rewritten too (a case without an overtopping line: that alone)."""
    folder = Path(folder)
    summary = _read_summary(folder)
    setup = _setup_of(folder, summary)
    gauges = _gauges(folder)
    analysed = wave_analysis_block(setup, gauges) if setup.case.wave_analysis else None
    if analysed is not None:
        summary["wave_analysis"] = analysed
    if analysed is not None and not (folder / "overtopping.csv").exists():
        write_json(folder / "summary.json", summary)
        return Reanalysis(folder, None, None, (None, None), (None, None), None, analysed, False)
    block, t_last = _overtopping(folder, setup, gauges, waves)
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
        analysed,
    )


def overtopping_of(
    folder: str | Path, summary: dict | None = None, waves: tuple[int, int] | None = None
) -> tuple[dict, float]:
    """The overtopping block this version computes from a run's series (for the window of
    ``waves``, else the case's), and the series' last time; nothing is written."""
    folder = Path(folder)
    summary = _read_summary(folder) if summary is None else summary
    return _overtopping(folder, _setup_of(folder, summary), _gauges(folder), waves)


def _setup_of(folder: Path, summary: dict) -> Setup:
    source = str(folder / "summary.json")
    try:
        return build_setup(validate_saved_case(summary["inputs"], source), source)
    except (KeyError, CaseError) as error:
        raise ReanalysisError(f"{source}: no valid case inputs ({error})") from None


def _gauges(folder: Path) -> CsvSeries | None:
    path = folder / "gauges.csv"
    return CsvSeries.load(path) if path.exists() else None


def _overtopping(
    folder: Path, setup: Setup, gauges: CsvSeries | None, waves: tuple[int, int] | None
) -> tuple[dict, float]:
    line_path = folder / "overtopping.csv"
    if not line_path.exists():
        raise ReanalysisError(
            f"{line_path} not found: the case has no overtopping line (and no wave_analysis)"
        )
    line = CsvSeries.load(line_path).to_array()
    if line.size == 0:
        raise ReanalysisError(f"{line_path} holds no samples")
    try:
        return line_summary(setup, line, gauges, waves), float(line[-1, 0])
    except ValueError as error:
        raise ReanalysisError(f"{folder}: {error}") from None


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
