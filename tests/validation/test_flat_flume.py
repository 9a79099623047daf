"""Validation: a piston paddle in a flat flume makes the wave linear theory predicts.

Case: tests/data/flat_flume.toml (d = 0.4 m, T = 1.2 s, L = 1.94 m, H = 0.08 m, so Biesel's
stroke S = 0.0645 m; dx = 0.02 m, H/dx = 4; the default physics). The height and period at a
gauge are the mean zero-crossing values of the waves that pass it after the wave train's front
(x / c_g) and two more periods, and before the wave reflected at the end wall returns.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

import sphflume
from sphflume.analysis.waves import zero_crossing_statistics
from sphflume.wavemaker.theory import wavenumber

# 11 minutes on one thread: outside the default run (tests/validation/test_standing_wave.py
# checks the same wave damping in seconds)
pytestmark = [pytest.mark.validation, pytest.mark.slow]

DEPTH, PERIOD, HEIGHT, LENGTH, DX = 0.4, 1.2, 0.08, 8.0, 0.02


def group_velocity() -> float:
    k = wavenumber(PERIOD, DEPTH)
    return 0.5 * (2 * math.pi / PERIOD / k) * (1 + 2 * k * DEPTH / math.sinh(2 * k * DEPTH))


@pytest.fixture(scope="module", params=["predictor_corrector", "leapfrog"])
def gauges(request, tmp_path_factory, data_dir):
    """The flume's gauges with either integrator (the leapfrog: one force evaluation a step)."""
    out = tmp_path_factory.mktemp("flat_flume")
    scheme = [f'numerics.integrator="{request.param}"']
    result = sphflume.run(data_dir / "flat_flume.toml", out, overrides=scheme, threads=1)
    assert result.summary["status"] == "completed"
    data = np.loadtxt(out / "gauges.csv", delimiter=",", skiprows=1)
    names = (out / "gauges.csv").read_text().splitlines()[0].split(",")
    return {name: data[:, k] for k, name in enumerate(names)}


@pytest.mark.parametrize(("gauge", "x"), [("one_L", 1.94), ("one_and_half_L", 2.9)])
def test_wave_height_and_period_match_biesel(gauges, gauge, x) -> None:
    c_g = group_velocity()
    start, end = x / c_g + 2 * PERIOD, min((2 * LENGTH - x) / c_g, gauges["t"][-1])
    stats = zero_crossing_statistics(gauges["t"], gauges[gauge], start, end)
    assert stats.waves >= 2
    assert stats.height == pytest.approx(HEIGHT, rel=0.10)
    assert stats.period == pytest.approx(PERIOD, rel=0.02)


def test_still_water_gauge_reads_the_still_water_level(gauges) -> None:
    """The far gauge before any wave reaches it (the train's front needs x / c_g)."""
    quiet = gauges["t"] < 0.5 * 7.5 / group_velocity()
    assert np.all(np.abs(gauges["still"][quiet]) <= DX / 4)
