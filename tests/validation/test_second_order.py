"""Validation: second-order generation cancels the paddle's spurious free second harmonic.

Case: tests/data/second_order_flume.toml (flat bed, d = 0.4 m, kd = 0.70, H/d = 0.2, a 1:10
beach at the end, dx = 0.02 m, 14 gauges over 6.5 m), run with the piston at first and at
second order for 20 s; the second harmonic along the gauges is split into its bound and free
parts over t = 12-19.8 s (scripts/second_order_generation.py writes the same analysis as a
page, docs/validation/second_order_generation.md). Issue 15 asks that the free amplitude fall
by at least 70 %.
"""

from __future__ import annotations

import pytest

import sphflume
from sphflume.studies.pages.second_order_generation import analyse, expected, flume

# two runs of about 15 minutes each on one thread: outside the default run
pytestmark = [pytest.mark.validation, pytest.mark.slow]


@pytest.fixture(scope="module")
def splits(tmp_path_factory, data_dir):
    found = {}
    for order in (1, 2):
        out = tmp_path_factory.mktemp(f"order{order}")
        result = sphflume.run(
            data_dir / "second_order_flume.toml",
            out,
            overrides=[f"wavemaker.order={order}"],
            threads=1,
        )
        assert result.summary["status"] == "completed"
        found[order] = analyse(out)
    return found


def test_second_order_removes_at_least_70_percent_of_the_free_harmonic(splits) -> None:
    assert abs(splits[2].free) <= 0.3 * abs(splits[1].free)


def test_the_harmonics_are_those_of_second_order_theory(splits) -> None:
    """The first-order paddle's free wave and both runs' bound harmonic as theory has them
    (within the SPH wave's own losses), so the split measures what it claims to."""
    theory = expected(flume())
    assert abs(splits[1].free) == pytest.approx(theory["free"], rel=0.35)
    for order in (1, 2):
        assert abs(splits[order].bound) == pytest.approx(theory["bound"], rel=0.35)
        assert splits[order].first_amplitude == pytest.approx(0.04, rel=0.15)
