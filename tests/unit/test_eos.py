"""The Tait equation of state and the hydrostatic start of a case."""

from __future__ import annotations

import numpy as np
import pytest

from sphflume.build.scene import initial_particles
from sphflume.build.setup import build_setup
from sphflume.case.io import read_case
from sphflume.physics.eos import density_for_pressure, make_tait_eos, pressure, sound_speed
from tests import naive

RHO0 = 1000.0
C0 = 31.3
DENSITIES = RHO0 * np.array([0.97, 0.99, 0.999, 1.0, 1.0005, 1.003, 1.01, 1.05])


@pytest.fixture(params=[7.0, 1.4], ids=["gamma7", "gamma1.4"])
def eos(request):
    return make_tait_eos(RHO0, C0, request.param)


def test_make_tait_eos_sets_b_from_c0() -> None:
    eos = make_tait_eos(RHO0, C0)
    assert eos.gamma == 7.0 and eos.rho0 == RHO0 and eos.c0 == C0
    assert pytest.approx(C0**2 * RHO0 / 7.0, rel=1e-15) == eos.B


def test_pressure_is_the_tait_closed_form(eos) -> None:
    got = np.array([pressure(eos, rho) for rho in DENSITIES])
    expected = naive.tait_pressure(DENSITIES, RHO0, C0, eos.gamma)
    np.testing.assert_allclose(got, expected, rtol=1e-12, atol=1e-12 * eos.B)
    assert pressure(eos, RHO0) == 0.0
    assert np.all(np.diff(got) > 0.0)  # denser is higher pressure; below rho0 it is tension
    assert got[0] < 0.0


def test_sound_speed_squared_is_the_pressure_derivative(eos) -> None:
    for rho in DENSITIES:
        step = 1e-5 * rho
        slope = (pressure(eos, rho + step) - pressure(eos, rho - step)) / (2.0 * step)
        c = sound_speed(eos, rho)
        assert c * c == pytest.approx(slope, rel=1e-8)
        assert c == pytest.approx(naive.tait_sound_speed(rho, RHO0, C0, eos.gamma), rel=1e-13)
    assert sound_speed(eos, RHO0) == pytest.approx(C0, rel=1e-15)


def test_density_for_pressure_inverts_pressure(eos) -> None:
    for rho in DENSITIES:
        assert density_for_pressure(eos, pressure(eos, rho)) == pytest.approx(rho, rel=1e-13)
    for p in (-0.2 * eos.B, -1.0, 0.0, 1.0, 1e3, 0.05 * eos.B):
        assert pressure(eos, density_for_pressure(eos, p)) == pytest.approx(
            p, rel=1e-11, abs=1e-11 * eos.B
        )
    assert density_for_pressure(eos, 0.0) == RHO0


@pytest.mark.parametrize("walls", ["dynamic", "repulsive"])
def test_hydrostatic_start_gives_rho0_g_depth(cases_dir, walls: str) -> None:
    """build.initial_particles puts every particle at the density whose Tait pressure is the
    hydrostatic pressure of its depth below still water (walls below the bed included)."""
    case = read_case(cases_dir / "hydrostatic_tank.toml", [f'walls={{kind="{walls}"}}'])
    setup = build_setup(case)
    particles = initial_particles(setup)
    eos = make_tait_eos(setup.rho0, setup.c0, setup.gamma)
    assert pytest.approx(setup.B, rel=1e-15) == eos.B
    p = np.array([pressure(eos, rho) for rho in particles.rho])
    depth = np.maximum(setup.profile.still_water_level - particles.z, 0.0)
    expected = setup.rho0 * setup.g * depth
    np.testing.assert_allclose(p, expected, rtol=1e-10, atol=1e-10 * expected.max())
    deepest = setup.rho0 * setup.g * case.flume.water_depth
    fluid = particles.kind == 0
    assert p[fluid].max() == pytest.approx(deepest, rel=0.05)  # the bottom row, dx/2 up
    assert np.all(particles.u == 0.0) and np.all(particles.w == 0.0)


def test_pressure_and_sound_speed_in_one_power_match_the_separate_formulas() -> None:
    from sphflume.physics.eos import pressure_and_sound_speed

    for gamma in (7.0, 1.4, 3.0):
        eos = make_tait_eos(1000.0, 30.0, gamma)
        for rho in (980.0, 1000.0, 1003.7, 1050.0):
            p, c = pressure_and_sound_speed(eos, rho)
            assert p == pytest.approx(pressure(eos, rho), rel=1e-12, abs=1e-9)
            assert c == pytest.approx(sound_speed(eos, rho), rel=1e-12)
