"""Validation: a standing wave in a closed tank keeps its amplitude and linear theory's period.

A tank one flat-flume wavelength long (1.94 m, d = 0.4 m, kd = 1.3, T = 1.2 s) at dx = 0.04 m
with the default physics, started with the linear-theory velocity of its first mode (a = 0.03 m).
Physical damping is 2e-5 per second. With the Wendland kernel at h/dx = 1.3 the scheme kept
0.89, 0.74 and 0.67 of the amplitude at T/2, T and 3T/2 (the flat flume's waves lost about 10 %
of their height per wavelength); at the default h/dx = 1.5 it keeps 0.97, 0.93 and 0.91.
About 3 s on one thread.
"""

from __future__ import annotations

import pytest

from sphflume.build.setup import build_setup
from sphflume.case.io import validate_case
from sphflume.studies.standing_wave import peaks, run_standing_wave, tank_case

pytestmark = pytest.mark.validation

DX, DEPTH, WAVELENGTH, AMPLITUDE = 0.04, 0.4, 1.94, 0.03


@pytest.fixture(scope="module")
def sloshing():
    setup = build_setup(validate_case(tank_case(DX, DEPTH, WAVELENGTH, AMPLITUDE, {})))
    mode, times, modal, _ = run_standing_wave(setup, AMPLITUDE, periods=1.6)
    return mode, peaks(times, modal, 0.5 * mode.period)


def test_standing_wave_keeps_its_amplitude(sloshing) -> None:
    _, found = sloshing
    assert found.shape[0] == 3  # T/2, T and 3T/2
    # the mode's amplitude (from the velocity field) at each half period, in units of a
    assert all(found[:, 1] > 0.88), found[:, 1]


def test_standing_wave_period_matches_linear_theory(sloshing) -> None:
    mode, found = sloshing
    period = 2.0 * (found[-1, 0] - found[0, 0]) / (found.shape[0] - 1)
    # 3.7 % short at this coarse dx (2.4 % at dx = 0.02 m): the effective tank is shorter
    assert period == pytest.approx(mode.period, rel=0.05)
