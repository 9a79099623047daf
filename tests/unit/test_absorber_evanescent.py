"""sphflume.studies.pages.absorber_evanescent (scripts/absorber_evanescent.py): the piston's
eigenfunction expansion against closed forms."""

import math

import numpy as np
import pytest

from sphflume.studies.pages import absorber_evanescent

DEPTH = 0.4


@pytest.fixture(scope="module")
def script():
    return absorber_evanescent


@pytest.mark.parametrize("period", [0.8, 1.2, 2.0])
def test_the_modes_make_the_pistons_uniform_velocity_at_the_face(script, period):
    omega = 2.0 * math.pi / period
    k0, b0, kn, bn = script.mode_coefficients(omega, DEPTH)
    z = np.linspace(-0.9 * DEPTH, -0.1 * DEPTH, 9)  # away from the series' slow corners
    u = b0 * k0 * np.cosh(k0 * (DEPTH + z)) - np.cos(np.outer(DEPTH + z, kn)) @ (kn * bn)
    assert u == pytest.approx(omega * np.ones_like(z), rel=0.01)


@pytest.mark.parametrize("period", [0.8, 1.2, 2.0])
def test_the_progressive_part_is_biesels_transfer(script, period):
    script.check_biesel(DEPTH, period)


def test_evanescent_wavenumbers_solve_their_dispersion_relation(script):
    omega = 2.0 * math.pi / 1.2
    kn = script.evanescent_wavenumbers(omega, DEPTH, 5)
    assert omega**2 + script.G * kn * np.tan(kn * DEPTH) == pytest.approx(np.zeros(5), abs=1e-8)
    assert np.all(np.diff(np.floor(kn * DEPTH / math.pi + 0.5)) == 1)
