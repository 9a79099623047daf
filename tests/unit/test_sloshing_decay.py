"""sphflume.studies.pages.sloshing_decay (scripts/sloshing_decay.py): where the settled fluid
stands; the tank mode's frequency, also of a tank several wavelengths long."""

import math
from types import SimpleNamespace

import numpy as np
import pytest

from sphflume.build.setup import build_setup
from sphflume.case.io import validate_case
from sphflume.studies.pages import sloshing_decay
from sphflume.studies.standing_wave import mode_frequency, tank_case, tank_mode

DX, LENGTH, DEPTH = 0.02, 1.94, 0.4


@pytest.fixture(scope="module")
def script():
    return sloshing_decay


def tank_fluid(end_gap: float, bed_gap: float):
    """A fluid lattice of spacing DX in the tank, its outer particles ``end_gap`` dx from the end
    walls and ``bed_gap`` dx above the bed (the lattice's own is 0.5 and 0.5)."""
    columns = round(LENGTH / DX) - round(2.0 * (end_gap - 0.5))
    rows = round(DEPTH / DX) - round(bed_gap - 0.5)
    x, z = np.meshgrid(end_gap * DX + DX * np.arange(columns), bed_gap * DX + DX * np.arange(rows))
    return SimpleNamespace(x=x.ravel(), z=z.ravel(), kind=np.zeros(x.size, dtype=int))


MODE = SimpleNamespace(still_water_level=DEPTH, depth=DEPTH, amplitude=0.03)


def test_the_lattice_stands_half_a_spacing_off_the_walls_and_bed(script):
    assert script.settled_gaps(tank_fluid(0.5, 0.5), DX, MODE, LENGTH) == pytest.approx((0.5, 0.5))


def test_a_fluid_held_off_the_walls_shows_its_gaps(script):
    assert script.settled_gaps(tank_fluid(1.5, 1.5), DX, MODE, LENGTH) == pytest.approx((1.5, 1.5))


def test_the_tanks_mode_frequency_is_linear_theorys():
    deep, shallow = 100.0, 0.001  # T ~ sqrt(L) in deep water, ~ L in shallow water
    assert mode_frequency(1.0, deep, 9.81) / mode_frequency(2.0, deep, 9.81) == pytest.approx(
        math.sqrt(2.0), rel=1e-9
    )
    assert mode_frequency(1.0, shallow, 9.81) / mode_frequency(2.0, shallow, 9.81) == pytest.approx(
        2.0, rel=1e-4
    )


def test_a_tank_of_two_wavelengths_holds_the_mode_of_half_its_length():
    case = tank_case(DX, DEPTH, 1.0, 0.01, {}, wavelengths=2)
    setup = build_setup(validate_case(case))
    mode = tank_mode(setup, 0.01, wavelengths=2)
    assert case["flume"]["shape"]["points"][1][0] == pytest.approx(2.0)
    assert mode.k == pytest.approx(2.0 * math.pi)
    assert mode.omega == pytest.approx(mode_frequency(1.0, DEPTH, setup.g))
    # no flow through either end wall
    for wall in (0.0, 2.0):
        u, _ = mode.shape(np.array([wall]), np.array([0.5 * DEPTH]))
        assert abs(u[0]) < 1e-9
