"""The value of a study's quantity (:mod:`sphflume.case.quantities`) in a finished run: from its
summary.json and CSV series.
"""

from __future__ import annotations

import math
from pathlib import Path
from typing import Any

import numpy as np

from sphflume.analysis.waves import zero_crossing_statistics
from sphflume.case.quantities import Quantity


def value_of(quantity: Quantity, summary: dict[str, Any], folder: Path) -> float | None:
    """The quantity in a completed run (None where the run does not have it)."""
    if quantity.kind == "q_star":
        return _number((summary.get("overtopping") or {}).get("q_star"))
    if quantity.kind == "summary":
        item: Any = summary
        for key in quantity.name.split("."):
            if not isinstance(item, dict) or key not in item:
                return None
            item = item[key]
        return _number(item)
    if quantity.kind == "gauge":
        return _gauge_height(summary, folder, quantity.name)
    return _probe_max(folder, quantity.name)


def _number(value: Any) -> float | None:
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        return None
    return float(value) if math.isfinite(value) else None


def _columns(path: Path) -> dict[str, np.ndarray] | None:
    if not path.exists():
        return None
    data = np.genfromtxt(path, names=True, delimiter=",")
    if data.size == 0 or data.dtype.names is None:
        return None
    return {name: np.atleast_1d(data[name]) for name in data.dtype.names}


def _gauge_height(summary: dict[str, Any], folder: Path, name: str) -> float | None:
    columns = _columns(folder / "gauges.csv")
    if columns is None or name not in columns:
        return None
    t = columns["t"]
    window = ((summary.get("overtopping") or {}).get("window")) or {}
    start, end = window.get("t_start_s"), window.get("t_end_s")
    if start is None or end is None:
        start, end = 0.5 * float(t[-1]), float(t[-1])
    stats = zero_crossing_statistics(t, columns[name], start, end)
    return stats.height if stats.waves > 0 else None


def _probe_max(folder: Path, name: str) -> float | None:
    columns = _columns(folder / "pressures.csv")
    if columns is None or name not in columns:
        return None
    values = columns[name][np.isfinite(columns[name])]
    return float(values.max()) if values.size else None
