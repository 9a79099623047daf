"""The resolution study's judgement (sphflume.studies.resolution) and its quantities
(sphflume.studies.quantities), on synthetic series of known order and made-up run folders."""

from __future__ import annotations

import json
import math
from pathlib import Path

import numpy as np
import pytest

from sphflume.case.quantities import QuantityError, parse_quantity
from sphflume.studies.quantities import value_of
from sphflume.studies.resolution import (
    COST_EXPONENT,
    cost_model,
    richardson,
    spacing_for_change,
)


@pytest.mark.parametrize("order", [1.0, 1.5, 2.0, 3.2])
@pytest.mark.parametrize("spacings", [(0.1, 0.075, 0.05), (0.2, 0.1, 0.05), (0.12, 0.1, 0.04)])
def test_known_orders_are_observed_for_any_spacing_ratio(order, spacings) -> None:
    q = [0.06 + 0.4 * dx**order for dx in spacings]
    found = richardson(spacings, q)
    assert found.observed and found.note == "observed order, finest three"
    assert found.order == pytest.approx(order, rel=1e-6)
    assert found.value == pytest.approx(0.06, rel=1e-6)


def test_only_the_finest_three_count() -> None:
    spacings = (0.4, 0.1, 0.075, 0.05)
    q = [5.0, *(1.0 + 2.0 * dx**2 for dx in spacings[1:])]  # a wild coarse run
    assert richardson(spacings, q).order == pytest.approx(2.0, rel=1e-6)


def test_a_non_monotone_series_falls_back_to_the_assumed_order_with_the_finest_two() -> None:
    found = richardson((0.1, 0.075, 0.05), (0.05, 0.06, 0.055), assumed_order=1.0)
    assert not found.observed and found.order == 1.0
    assert "non-monotone in dx" in found.note and "assumed order 1, finest two" in found.note
    # q3 - (q2 - q3) dx3 / (dx2 - dx3)
    assert found.value == pytest.approx(0.055 - 0.005 * 0.05 / 0.025)


def test_two_resolutions_use_the_assumed_order_and_one_gives_nothing() -> None:
    found = richardson((0.1, 0.05), (1.2, 1.1), assumed_order=2.0)
    assert not found.observed and found.order == 2.0 and found.note == "assumed order 2, finest two"
    assert found.value == pytest.approx(1.1 - 0.1 * 0.05**2 / (0.1**2 - 0.05**2))
    assert richardson((0.1,), (1.0,)).value is None
    assert richardson((0.1, 0.05), (1.0, None)).note == "fewer than two resolutions"


def test_an_extrapolation_through_zero_is_refused_for_a_positive_quantity_only() -> None:
    falling = ((0.1, 0.05), (0.05, 0.02))
    assert richardson(*falling).value is None
    assert "not usable" in richardson(*falling).note
    assert richardson(*falling, positive=False).value == pytest.approx(-0.01)


def test_orders_outside_the_trusted_range_are_not_observed() -> None:
    spacings = (0.1, 0.075, 0.05)
    slow = richardson(spacings, [1.0 + dx**0.2 for dx in spacings])
    assert not slow.observed and "not yet in the asymptotic range" in slow.note
    fast = richardson(spacings, [1.0 + dx**6 for dx in spacings])
    assert not fast.observed and "observed order above 4" in fast.note


def test_the_spacing_for_a_change_below_the_limit() -> None:
    found = richardson((0.1, 0.075, 0.05), [1.0 + 2.0 * dx for dx in (0.1, 0.075, 0.05)])
    ratio = 1.5
    needed = spacing_for_change(found, 0.05, 1.1, ratio, limit=0.01)
    # change(s) = 2 (ratio - 1) s / (1 + 2 s) = 0.01
    exact = 0.01 / (2.0 * (ratio - 1.0) - 0.02)
    assert needed == pytest.approx(exact, rel=1e-6)
    assert spacing_for_change(richardson((0.1,), (1.0,)), 0.1, 1.0, 2.0) is None


def test_the_cost_model_follows_the_runs_or_says_it_assumes() -> None:
    spacings = (0.1, 0.075, 0.05)
    model = cost_model(spacings, [5.0 * dx**-2.6 for dx in spacings])
    assert model.fitted and model.exponent == pytest.approx(2.6)
    assert model.wall_time(0.025) == pytest.approx(5.0 * 0.025**-2.6)
    assert "fitted to the runs" in model.note
    one = cost_model((0.1, 0.05), (None, 40.0))
    assert not one.fitted and one.exponent == COST_EXPONENT
    assert one.wall_time(0.025) == pytest.approx(40.0 * 8.0)
    erratic = cost_model(spacings, [10.0, 10.0, 10.0])  # a machine whose load changed
    assert not erratic.fitted and "assumed" in erratic.note
    assert cost_model(spacings, [None, None, 0.0]) is None


def test_quantity_spellings() -> None:
    assert parse_quantity("q_star").kind == "q_star"
    assert parse_quantity("dimensionless_overtopping").kind == "q_star"  # the old name
    gauge = parse_quantity("gauge:toe:height")
    assert (gauge.kind, gauge.name) == ("gauge", "toe")
    assert parse_quantity("probe:wall:max").kind == "probe"
    assert parse_quantity("fluid_extent.x_max_m").kind == "summary"
    for bad in ("gauge:toe", "gauge:toe:max", "probe::max", "a..b", "", "x:y"):
        with pytest.raises(QuantityError):
            parse_quantity(bad)


def test_quantities_are_read_from_a_run_folder(tmp_path: Path) -> None:
    t = np.arange(0.0, 20.0, 0.01)
    eta = 0.3 * np.sin(2 * math.pi * t / 2.0)
    np.savetxt(
        tmp_path / "gauges.csv",
        np.column_stack([t, eta]),
        delimiter=",",
        header="t,toe",
        comments="",
    )
    pressures = np.column_stack([t, 1000.0 + 50.0 * np.sin(t)])
    pressures[5, 1] = np.nan
    np.savetxt(tmp_path / "pressures.csv", pressures, delimiter=",", header="t,wall", comments="")
    summary = {
        "overtopping": {"q_star": 0.05, "window": {"t_start_s": 4.0, "t_end_s": 16.0}},
        "fluid_extent": {"x_max_m": 0.21},
        "flag": True,
    }
    (tmp_path / "summary.json").write_text(json.dumps(summary))
    assert value_of(parse_quantity("q_star"), summary, tmp_path) == 0.05
    assert value_of(parse_quantity("fluid_extent.x_max_m"), summary, tmp_path) == 0.21
    assert value_of(parse_quantity("fluid_extent.nothing"), summary, tmp_path) is None
    assert value_of(parse_quantity("flag"), summary, tmp_path) is None  # not a number
    height = value_of(parse_quantity("gauge:toe:height"), summary, tmp_path)
    assert height == pytest.approx(0.6, rel=1e-3)
    assert value_of(parse_quantity("gauge:other:height"), summary, tmp_path) is None
    assert value_of(parse_quantity("probe:wall:max"), summary, tmp_path) == pytest.approx(
        1050.0, rel=1e-4
    )
