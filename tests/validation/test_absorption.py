"""Validation: the absorbing piston takes up the waves that come back to it.

Case: tests/data/absorption_flume.toml (flat flume 4 m = 2.06 L long with a vertical end wall,
d = 0.4 m, kd = 1.30, H = 0.04 m, dx = 0.02 m): a train of 5 waves, after which the target is
still water, run to 18.6 s (the last reflection's arrival at the paddle plus 3 L/c_g) with the
paddle held still and with active absorption. Issue 15 asks that the wave energy left be at
most 10 % of the still paddle's. The wave energy is measured from the free surface, as
scripts/wavemaker_absorption.py does for docs/validation/wavemaker_absorption.md (2.5 % there);
the kinetic-energy measure of that page also counts motion that is not waves. And over 20
periods of continuous generation with absorption, the incident wave at x = 1 m (split from the
reflected one over a gauge array) stays within 10 % of the target height after the ramp.
"""

from __future__ import annotations

import pytest

import sphflume
from sphflume.studies.pages.wavemaker_absorption import (
    CONTINUOUS,
    SETTLED_FROM,
    TRAIN,
    gauge_std,
    period_splits,
    surface_wave_energy,
)

# three runs of 5-7 minutes each on one thread: outside the default run
pytestmark = [pytest.mark.validation, pytest.mark.slow]


@pytest.fixture(scope="module")
def trains(tmp_path_factory, data_dir):
    overrides = [value for value in TRAIN if value != "--set"]
    found = {}
    for absorption in ("none", "active"):
        out = tmp_path_factory.mktemp(f"train_{absorption}")
        result = sphflume.run(
            data_dir / "absorption_flume.toml",
            out,
            overrides=[f'wavemaker.absorption="{absorption}"', *overrides],
            threads=1,
        )
        assert result.summary["status"] == "completed"
        found[absorption] = out
    return found


def test_absorption_leaves_at_most_10_percent_of_the_wave_energy(trains) -> None:
    left = surface_wave_energy(trains["active"]) / surface_wave_energy(trains["none"])
    assert left <= 0.10


def test_the_gauge_in_front_of_the_paddle_is_nearly_still(trains) -> None:
    """The same from the gauge at x = 1 m: its standard deviation at most a fifth of the still
    paddle's (the page: 2.1 mm against 21.9), so the surface measure is not an artefact of its
    columns."""
    assert gauge_std(trains["active"]) <= 0.2 * gauge_std(trains["none"])


def test_under_continuous_generation_the_incident_wave_stays_within_10_percent(
    tmp_path, data_dir
) -> None:
    out = tmp_path / "continuous_active"
    overrides = ['wavemaker.absorption="active"', *(v for v in CONTINUOUS if v != "--set")]
    result = sphflume.run(data_dir / "absorption_flume.toml", out, overrides=overrides, threads=1)
    assert result.summary["status"] == "completed"
    incident = [s.incident_height for s in period_splits(out)][SETTLED_FROM:20]
    assert len(incident) == 20 - SETTLED_FROM
    assert max(abs(h / 0.04 - 1.0) for h in incident) <= 0.10
