"""Validation: the absorbing piston takes up the waves that come back to it.

Case: tests/data/absorption_flume.toml (flat flume 4 m = 2.06 L long with a vertical end wall,
d = 0.4 m, kd = 1.30, H = 0.04 m, dx = 0.02 m): a train of 5 waves, after which the target is
still water, run to 18.6 s (the last reflection's arrival at the paddle plus 3 L/c_g) with the
paddle held still and with active absorption. Issue 15 asks that the wave energy left be at
most 10 % of the still paddle's. The wave energy is measured from the free surface, as
scripts/wavemaker_absorption.py does for docs/validation/wavemaker_absorption.md (2.5 % there);
the kinetic-energy measure of that page also counts motion that is not waves.
"""

from __future__ import annotations

import sys
from pathlib import Path

import pytest

import sphflume

ROOT = Path(__file__).resolve().parents[2]
sys.path.insert(0, str(ROOT / "scripts"))

from wavemaker_absorption import TRAIN, gauge_std, surface_wave_energy  # noqa: E402

# two runs of about 5 minutes each on one thread: outside the default run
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
