"""The quantity a resolution study follows, read from a finished run's folder.

Spellings (``sphflume study --quantity``, and a case's ``[reference] quantity``):

- ``q_star``: the mean dimensionless overtopping discharge over the summary's window;
- ``gauge:NAME:height``: the mean zero-crossing wave height at gauge NAME over the summary's
  overtopping window, or over the second half of the run where the case has none;
- ``probe:NAME:max``: the largest pressure recorded by probe NAME (Pa);
- any other text: a dotted path to a number in summary.json (``fluid_extent.x_max_m``).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from sphflume.analysis.waves import zero_crossing_statistics

# the name the [reference] table used before it could name any quantity
LEGACY_NAMES = {"dimensionless_overtopping": "q_star"}


@dataclass(frozen=True)
class Quantity:
    """A parsed quantity spelling."""

    kind: str  # "q_star", "gauge", "probe" or "summary"
    name: str = ""  # the gauge or probe, or the dotted path
    text: str = ""

    @property
    def label(self) -> str:
        if self.kind == "q_star":
            return "Q* = q / (H sqrt(g H))"
        if self.kind == "gauge":
            return f"mean wave height at gauge {self.name} (m)"
        if self.kind == "probe":
            return f"peak pressure at probe {self.name} (Pa)"
        return self.name

    @property
    def positive(self) -> bool:
        """Whether the quantity cannot be negative (a discharge, a height, a peak pressure)."""
        return self.kind in ("q_star", "gauge", "probe")


class QuantityError(ValueError):
    """A quantity spelling that cannot be read, or a run that lacks it."""


def parse_quantity(text: str) -> Quantity:
    """The quantity a spelling names; raises QuantityError with what is allowed."""
    text = LEGACY_NAMES.get(text.strip(), text.strip())
    if text == "q_star":
        return Quantity("q_star", text=text)
    parts = text.split(":")
    if parts[0] in ("gauge", "probe"):
        expected = "height" if parts[0] == "gauge" else "max"
        if len(parts) != 3 or not parts[1] or parts[2] != expected:
            raise QuantityError(f"{text!r}: a {parts[0]} quantity is {parts[0]}:NAME:{expected}")
        return Quantity(parts[0], parts[1], text)
    if not text or ":" in text or any(not part for part in text.split(".")):
        raise QuantityError(
            f"{text!r}: allowed are q_star, gauge:NAME:height, probe:NAME:max or a dotted "
            "path to a number in summary.json (e.g. fluid_extent.x_max_m)"
        )
    return Quantity("summary", text, text)


def default_quantity(case: Any) -> Quantity | None:
    """q_star for a case with an overtopping line, else the reference's quantity, else None."""
    reference = getattr(case, "reference", None)
    if reference is not None:
        return parse_quantity(reference.quantity)
    if getattr(case, "overtopping", None) is not None:
        return parse_quantity("q_star")
    return None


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
