"""The quantity a resolution study follows, and a case's ``[reference]`` names: its spellings,
parsed (the value in a run is :func:`sphflume.studies.quantities.value_of`).

Spellings (``sphflume study --quantity``, and a case's ``[reference] quantity``):

- ``q_star``: the mean dimensionless overtopping discharge over the summary's window;
- ``gauge:NAME:height``: the mean zero-crossing wave height at gauge NAME over the summary's
  overtopping window, or over the second half of the run where the case has none;
- ``probe:NAME:max``: the largest pressure recorded by probe NAME (Pa);
- any other text: a dotted path to a number in summary.json (``fluid_extent.x_max_m``).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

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
