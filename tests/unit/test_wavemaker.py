"""Unit tests for sphflume.wavemaker: linear theory, Biesel transfer, ramp and motion laws."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from sphflume.wavemaker.motions import (
    FlexiblePistonMotion,
    NoMotion,
    PistonMotion,
    make_motion,
    ramp,
    ramp_rate,
    scalar_ramp,
)
from sphflume.wavemaker.theory import (
    flexible_displacement_amplitude,
    flexible_displacement_profile,
    piston_height_to_stroke,
    stroke_for_wave_height,
    wavelength,
    wavenumber,
)

G = 9.81

periods = st.floats(min_value=0.2, max_value=60.0)
depths = st.floats(min_value=1e-3, max_value=2000.0)


def _omega(period: float) -> float:
    return 2.0 * math.pi / period


# ------------------------------------------------------------------------------------------
# dispersion relation
# ------------------------------------------------------------------------------------------
@settings(max_examples=300, deadline=None)
@given(period=periods, depth=depths)
def test_dispersion_relation_satisfied(period: float, depth: float) -> None:
    k = wavenumber(period, depth)
    omega2 = _omega(period) ** 2
    assert k > 0.0
    assert abs(G * k * math.tanh(k * depth) - omega2) <= 1e-10 * omega2


@settings(max_examples=50, deadline=None)
@given(
    period=periods,
    depth=st.floats(min_value=0.1, max_value=50.0),
    g=st.floats(min_value=1.0, max_value=30.0),
)
def test_dispersion_relation_with_other_gravity(period: float, depth: float, g: float) -> None:
    k = wavenumber(period, depth, g)
    omega2 = _omega(period) ** 2
    assert abs(g * k * math.tanh(k * depth) - omega2) <= 1e-10 * omega2


def test_deep_water_limit() -> None:
    # d / L0 = 1000 / 1.56: tanh(kd) = 1 to machine precision
    period, depth = 1.0, 1000.0
    assert wavenumber(period, depth) == pytest.approx(_omega(period) ** 2 / G, rel=1e-14)


def test_shallow_water_limit() -> None:
    # kd ~ 1e-3: the relative correction to omega / sqrt(g d) is (kd)^2 / 6 ~ 2e-7
    period, depth = 100.0, 0.05
    k_shallow = _omega(period) / math.sqrt(G * depth)
    assert k_shallow * depth < 1e-2
    assert wavenumber(period, depth) == pytest.approx(k_shallow, rel=1e-5)


def test_group_velocity_has_its_deep_and_shallow_limits() -> None:
    from sphflume.wavemaker.theory import group_velocity

    period = 1.0  # deep: half the phase speed g T / (2 pi)
    assert group_velocity(period, 50.0) == pytest.approx(G * period / (4 * math.pi), rel=1e-9)
    depth = 0.05  # shallow: the phase speed sqrt(g d)
    assert group_velocity(100.0, depth) == pytest.approx(math.sqrt(G * depth), rel=1e-4)


def test_wavelength_is_two_pi_over_k() -> None:
    assert wavelength(3.0, 2.0) == pytest.approx(2.0 * math.pi / wavenumber(3.0, 2.0), rel=1e-15)


@pytest.mark.parametrize(
    ("period", "depth", "g"),
    [
        (0.0, 1.0, G),
        (-1.0, 1.0, G),
        (1.0, 0.0, G),
        (1.0, -2.0, G),
        (1.0, 1.0, 0.0),
        (math.nan, 1.0, G),
        (1.0, math.inf, G),
    ],
)
def test_wavenumber_rejects_bad_input(period: float, depth: float, g: float) -> None:
    with pytest.raises(ValueError):
        wavenumber(period, depth, g)


# ------------------------------------------------------------------------------------------
# Biesel transfer function
# ------------------------------------------------------------------------------------------
def _biesel_direct(kd: float) -> float:
    return 2.0 * (math.cosh(2.0 * kd) - 1.0) / (math.sinh(2.0 * kd) + 2.0 * kd)


@pytest.mark.parametrize("kd", [0.05, 0.3, 0.8075, 1.5, 3.0, 10.0])
def test_biesel_matches_textbook_form(kd: float) -> None:
    assert piston_height_to_stroke(kd, 1.0) == pytest.approx(_biesel_direct(kd), rel=1e-12)


def test_biesel_shallow_water_limit() -> None:
    for kd in (1e-2, 1e-3, 1e-5):
        # H/S = kd (1 - kd^2 / 6 + ...)
        assert piston_height_to_stroke(kd / 2.0, 2.0) == pytest.approx(kd, rel=kd**2)


def test_biesel_deep_water_limit() -> None:
    assert piston_height_to_stroke(20.0, 1.0) == pytest.approx(2.0, rel=1e-12)
    # no overflow far beyond where cosh(2kd) does
    assert piston_height_to_stroke(1000.0, 1.0) == 2.0


def test_saville_example() -> None:
    # worked piston example quoted in the project brief: T = 4.73 s, d = 3 m, H = 1 m
    period, depth, height = 4.73, 3.0, 1.0
    assert wavelength(period, depth) == pytest.approx(23.4, abs=0.1)
    assert stroke_for_wave_height(height, period, depth) / 2.0 == pytest.approx(0.624, abs=0.005)


def test_stroke_inverts_transfer_function() -> None:
    period, depth, height = 2.0, 0.6, 0.1
    k = wavenumber(period, depth)
    stroke = stroke_for_wave_height(height, period, depth)
    assert stroke * piston_height_to_stroke(k, depth) == pytest.approx(height, rel=1e-14)


@pytest.mark.parametrize("height", [0.0, -0.1, math.nan])
def test_stroke_rejects_bad_height(height: float) -> None:
    with pytest.raises(ValueError, match="wave_height"):
        stroke_for_wave_height(height, 2.0, 1.0)


# ------------------------------------------------------------------------------------------
# ramp
# ------------------------------------------------------------------------------------------
def test_ramp_end_values() -> None:
    assert ramp(0.0, 2.0) == 0.0
    assert ramp(-1.0, 2.0) == 0.0
    assert ramp(2.0, 2.0) == 1.0
    assert ramp(7.5, 2.0) == 1.0
    assert ramp(1.0, 2.0) == pytest.approx(0.5)


def test_ramp_monotone_with_zero_end_slopes() -> None:
    t = np.linspace(-0.5, 3.5, 4001)
    r = ramp(t, 3.0)
    assert np.all(np.diff(r) >= 0.0)
    assert np.all(ramp_rate(t, 3.0) >= 0.0)
    assert ramp_rate(0.0, 3.0) == 0.0
    assert ramp_rate(3.0, 3.0) == 0.0


def test_ramp_rate_is_derivative() -> None:
    ramp_time, h = 2.0, 1e-6
    t = np.linspace(0.01, 1.99, 50)
    fd = (ramp(t + h, ramp_time) - ramp(t - h, ramp_time)) / (2.0 * h)
    np.testing.assert_allclose(ramp_rate(t, ramp_time), fd, atol=1e-8)


@pytest.mark.parametrize("ramp_time", [0.0, 1e-3, 2.0, 4.73])
def test_scalar_ramp_gives_ramp_and_ramp_rate_bit_for_bit(ramp_time: float) -> None:
    # the paddle is placed with the scalar path; a run must not depend on which path it took
    times = np.concatenate([np.linspace(-1.0, 12.0, 4001), [0.0, ramp_time]])
    for t in map(float, times):
        assert scalar_ramp(t, ramp_time) == (ramp(t, ramp_time), ramp_rate(t, ramp_time))


def test_zero_ramp_time_is_a_step() -> None:
    assert ramp(0.0, 0.0) == 1.0
    assert ramp(-1e-9, 0.0) == 0.0
    assert ramp_rate(1.0, 0.0) == 0.0


def test_ramp_rejects_negative_time() -> None:
    with pytest.raises(ValueError, match="ramp_time"):
        ramp(1.0, -1.0)


# ------------------------------------------------------------------------------------------
# motion laws
# ------------------------------------------------------------------------------------------
Z = np.array([0.0, 0.1, 0.25, 0.4, 0.5, 0.7])  # paddle particles, the last two above d = 0.5
TIMES = [0.0, 0.3, 1.1, 2.0, 2.9, 3.0, 3.4, 10.7]  # ramp_time = 3: during, at the end, after


def _assert_velocity_is_derivative(motion, z) -> None:
    h = 1e-6
    for t in TIMES:
        fd = (np.asarray(motion.displacement(t + h, z)) - motion.displacement(t - h, z)) / (2 * h)
        np.testing.assert_allclose(motion.velocity(t, z), fd, rtol=1e-6, atol=1e-9)


def test_piston_velocity_is_derivative() -> None:
    _assert_velocity_is_derivative(PistonMotion(stroke=0.2, period=1.7, ramp_time=3.0), Z)
    _assert_velocity_is_derivative(
        PistonMotion(stroke=0.2, period=1.7, ramp_time=3.0, phase=0.9), 0.3
    )


def test_flexible_velocity_is_derivative() -> None:
    motion = FlexiblePistonMotion(wave_height=0.08, period=1.7, depth=0.5, ramp_time=3.0)
    _assert_velocity_is_derivative(motion, Z)
    _assert_velocity_is_derivative(motion, 0.2)


def test_piston_after_ramp_is_pure_sine() -> None:
    motion = PistonMotion(stroke=0.2, period=1.7, ramp_time=3.0)
    t = 5.3
    omega = _omega(1.7)
    np.testing.assert_allclose(motion.displacement(t, Z), 0.1 * math.sin(omega * t))
    np.testing.assert_allclose(motion.velocity(t, Z), 0.1 * omega * math.cos(omega * t))
    assert motion.displacement(0.0, Z).shape == Z.shape
    assert isinstance(motion.displacement(t, 0.2), float)


def test_motions_start_at_rest() -> None:
    for motion in (
        PistonMotion(stroke=0.2, period=1.7, ramp_time=3.0, phase=1.0),
        FlexiblePistonMotion(wave_height=0.08, period=1.7, depth=0.5, ramp_time=3.0),
    ):
        np.testing.assert_array_equal(motion.displacement(0.0, Z), 0.0)
        np.testing.assert_array_equal(motion.velocity(0.0, Z), 0.0)


def test_flexible_after_ramp_follows_profile() -> None:
    height, period, depth = 0.08, 1.7, 0.5
    motion = FlexiblePistonMotion(wave_height=height, period=period, depth=depth, ramp_time=3.0)
    k = wavenumber(period, depth)
    t = 4.2
    expected = 0.5 * height * np.cosh(k * np.minimum(Z, depth)) / math.sinh(k * depth)
    np.testing.assert_allclose(motion.displacement(t, Z), expected * math.sin(_omega(period) * t))


def test_no_motion_is_zero() -> None:
    motion = NoMotion()
    np.testing.assert_array_equal(motion.displacement(1.0, Z), np.zeros_like(Z))
    np.testing.assert_array_equal(motion.velocity(1.0, Z), np.zeros_like(Z))
    assert motion.velocity(1.0, 0.3) == 0.0


def test_motion_is_frozen() -> None:
    motion = PistonMotion(stroke=0.2, period=1.7, ramp_time=3.0)
    with pytest.raises(AttributeError):
        motion.stroke = 0.3  # type: ignore[misc]


@pytest.mark.parametrize(
    ("kwargs", "name"),
    [({"stroke": -0.1}, "stroke"), ({"period": 0.0}, "period"), ({"ramp_time": -1.0}, "ramp_time")],
)
def test_piston_rejects_bad_parameters(kwargs: dict, name: str) -> None:
    params = {"stroke": 0.2, "period": 1.7, "ramp_time": 3.0} | kwargs
    with pytest.raises(ValueError, match=name):
        PistonMotion(**params)


# ------------------------------------------------------------------------------------------
# flexible profile
# ------------------------------------------------------------------------------------------
def test_flexible_profile_at_surface_and_bed() -> None:
    height, depth = 0.1, 0.6
    k = wavenumber(1.4, depth)
    kd = k * depth
    surface = flexible_displacement_amplitude(depth, height, k, depth)
    bed = flexible_displacement_amplitude(0.0, height, k, depth)
    assert surface == pytest.approx(0.5 * height * math.cosh(kd) / math.sinh(kd), rel=1e-13)
    assert bed == pytest.approx(0.5 * height / math.sinh(kd), rel=1e-13)
    # above still water: the still-water value; below the bed: the bed value
    assert flexible_displacement_amplitude(depth + 0.2, height, k, depth) == surface
    assert flexible_displacement_amplitude(-0.01, height, k, depth) == bed


def test_flexible_profile_shape_and_monotone() -> None:
    k, depth = 2.0, 0.8
    z = np.linspace(0.0, depth, 41)
    shape = flexible_displacement_profile(z, k, depth)
    np.testing.assert_allclose(shape, np.cosh(k * z) / np.sinh(k * depth), rtol=1e-13)
    assert np.all(np.diff(shape) > 0.0)


def test_flexible_profile_shallow_water_is_uniform_piston() -> None:
    period, depth, height = 60.0, 0.05, 0.01
    k = wavenumber(period, depth)
    kd = k * depth
    assert kd < 1e-2
    z = np.linspace(0.0, depth, 11)
    xi = flexible_displacement_amplitude(z, height, k, depth)
    # uniform to O((kd)^2) and equal to the piston's S/2 = H / (2 kd)
    assert np.ptp(xi) / xi.mean() < kd**2
    np.testing.assert_allclose(xi, 0.5 * stroke_for_wave_height(height, period, depth), rtol=kd**2)


def test_flexible_profile_deep_water_does_not_overflow() -> None:
    shape = flexible_displacement_profile(np.array([0.0, 500.0, 1000.0]), 1.0, 1000.0)
    assert np.all(np.isfinite(shape))
    assert shape[-1] == pytest.approx(1.0)
    assert shape[0] == pytest.approx(0.0, abs=1e-300)


# ------------------------------------------------------------------------------------------
# make_motion
# ------------------------------------------------------------------------------------------
def test_make_motion_piston_from_stroke_and_from_height() -> None:
    common = {"period": 4.73, "depth": 3.0, "ramp_time": 5.0}
    from_stroke = make_motion("piston", stroke=0.5, **common)
    assert from_stroke == PistonMotion(stroke=0.5, period=4.73, ramp_time=5.0)
    from_height = make_motion("piston", wave_height=1.0, **common)
    assert isinstance(from_height, PistonMotion)
    assert from_height.stroke == pytest.approx(stroke_for_wave_height(1.0, 4.73, 3.0))


def test_make_motion_flexible_and_none() -> None:
    motion = make_motion("flexible_piston", wave_height=0.1, period=2.0, depth=0.7, ramp_time=4.0)
    assert motion == FlexiblePistonMotion(wave_height=0.1, period=2.0, depth=0.7, ramp_time=4.0)
    assert isinstance(make_motion("none", period=2.0, depth=0.7, ramp_time=4.0), NoMotion)


@pytest.mark.parametrize(
    ("kind", "kwargs", "message"),
    [
        ("piston", {}, "stroke or wave_height"),
        ("piston", {"stroke": 0.2, "wave_height": 0.1}, "stroke or wave_height"),
        ("flexible_piston", {}, "wave_height"),
        ("flexible_piston", {"wave_height": 0.1, "stroke": 0.2}, "stroke"),
        ("flap", {"stroke": 0.2}, "flap"),
        ("piston", {"wave_height": -0.1}, "wave_height"),
    ],
)
def test_make_motion_errors(kind: str, kwargs: dict, message: str) -> None:
    with pytest.raises(ValueError, match=message):
        make_motion(kind, period=2.0, depth=0.7, ramp_time=4.0, **kwargs)


# --------------------------------------------------------------------------------------------
# a finite train, and the absorbing piston
# --------------------------------------------------------------------------------------------
def test_a_train_stops_smoothly_at_its_end() -> None:
    from sphflume.wavemaker.motions import PistonMotion

    endless = PistonMotion(stroke=0.2, period=1.2, ramp_time=1.2)
    train = PistonMotion(stroke=0.2, period=1.2, ramp_time=1.2, stop_time=6.0)
    for t in (0.3, 2.0, 3.1, 4.7):  # before the ramp down: the endless motion, exactly
        assert train.displacement(t, 0.0) == endless.displacement(t, 0.0)
        assert train.velocity(t, 0.0) == endless.velocity(t, 0.0)
    for t in (6.0, 6.5, 30.0):
        assert train.displacement(t, 0.0) == 0.0 and train.velocity(t, 0.0) == 0.0
    eps = 1e-6
    for t in (5.0, 5.5, 5.9):  # the velocity is the derivative through the ramp down
        slope = (train.displacement(t + eps, 0.0) - train.displacement(t - eps, 0.0)) / (2 * eps)
        assert train.velocity(t, 0.0) == pytest.approx(slope, abs=1e-7)


def _absorber(measure, gain=2.0, celerity=1.5, offset=0.15, drift_time=1e9):
    from sphflume.wavemaker.absorption import AbsorbingPiston
    from sphflume.wavemaker.motions import PistonMotion

    target = PistonMotion(stroke=0.1, period=1.2, ramp_time=1.2)
    return AbsorbingPiston(target, gain, celerity, offset, 0.0, measure, drift_time)


def test_an_absorber_that_reads_its_own_wave_does_not_correct() -> None:
    box = {}
    absorber = _absorber(lambda particles, x0: box["eta"])
    dt = 0.001
    for k in range(3000):
        t = k * dt
        box["eta"] = absorber.target_elevation(t)  # exactly the wave it makes
        absorber.before_step(None, t, dt)
        assert absorber.offset_rate == 0.0
    assert absorber.displacement(2.5, 0.0) == absorber.target.displacement(2.5, 0.0)


def test_the_target_at_the_gauge_is_the_target_velocity_s_over_c_earlier() -> None:
    absorber = _absorber(lambda particles, x0: 0.0, gain=2.0, celerity=1.5, offset=0.15)
    for t in (2.0, 3.3):
        expected = absorber.target.velocity(t - 0.1, 0.0) / 2.0
        assert absorber.target_elevation(t) == pytest.approx(expected)


def test_an_incoming_wave_is_met_by_minus_g_times_its_elevation() -> None:
    """Schaffer & Klopman: U = U_t - G (eta_m - eta_t); a wave e more than the target at the
    gauge makes the paddle move with -G e (the incoming wave's own velocity)."""
    e = 0.01
    absorber = _absorber(lambda particles, x0: absorber.target_elevation(t) + e)
    dt, t = 0.001, 0.5
    absorber.before_step(None, t, dt)
    assert absorber.offset_rate == pytest.approx(-2.0 * e, rel=1e-3)
    expected = absorber.target.velocity(t, 0.0) + absorber.offset_rate
    assert absorber.velocity(t, 0.0) == expected


def test_a_constant_bias_of_the_gauge_is_forgotten_and_a_dry_gauge_ignored() -> None:
    bias = 0.002
    absorber = _absorber(lambda particles, x0: absorber.target_elevation(t) + bias)
    dt = 0.01
    for k in range(6000):  # 60 s, 50 periods: the tracker's (1 - a t) exp(-a t) is 4e-8
        t = k * dt
        absorber.before_step(None, t, dt)
    assert abs(absorber.offset_rate) < 0.01 * 2.0 * bias
    dry = _absorber(lambda particles, x0: math.nan)
    dry.trend = 0.01  # a level that was rising when the gauge fell dry
    dry.before_step(None, 0.3, dt)
    assert dry.offset_rate == 0.0
    assert dry.mean == pytest.approx(0.01 * dt)


def test_a_steadily_rising_level_does_not_make_the_paddle_creep() -> None:
    """Water returned in front of the paddle (or drained from the flume) changes the level
    at the gauge at a steady rate r. With the mean alone (over MEAN_PERIODS) the paddle kept
    an offset G r tau MEAN_PERIODS T; the tracker follows the ramp, so the drift term takes
    the offset to zero."""
    rate, gain, drift_time = 0.001, 2.0, 2.0
    absorber = _absorber(
        lambda particles, x0: absorber.target_elevation(t) + rate * t, gain, drift_time=drift_time
    )
    dt = 0.01
    for k in range(6000):
        t = k * dt
        absorber.before_step(None, t, dt)
    first_order_offset = gain * rate * drift_time * absorber.MEAN_PERIODS * 1.2
    assert abs(absorber.offset) < 0.01 * first_order_offset
    assert absorber.trend == pytest.approx(rate, rel=1e-3)


def test_the_drift_correction_pulls_the_offset_back_and_the_state_round_trips() -> None:
    absorber = _absorber(lambda particles, x0: absorber.target_elevation(t), drift_time=2.0)
    absorber.offset = 0.3
    dt = 0.01
    for k in range(400):
        t = k * dt
        absorber.before_step(None, t, dt)
    assert abs(absorber.offset) < 0.3 * math.exp(-1.9)  # 4 s at tau = 2 s
    copy = _absorber(lambda particles, x0: 0.0, drift_time=2.0)
    copy.restore(absorber.state())
    assert list(copy.state()) == list(absorber.state())


# --------------------------------------------------------------------------------------------
# second-order generation
# --------------------------------------------------------------------------------------------
def test_bound_harmonic_has_stokes_deep_and_shallow_limits() -> None:
    from sphflume.wavemaker.theory import bound_second_harmonic

    H, k = 0.1, 2.0
    # deep water: (1/2) k a^2, a = H/2 (Stokes 1847)
    assert bound_second_harmonic(H, k, 50.0) == pytest.approx(0.5 * k * (H / 2) ** 2, rel=1e-12)
    # shallow water: 3 H^2 / (16 k^2 d^3)
    d = 0.002
    assert bound_second_harmonic(H, k, d) == pytest.approx(3 * H**2 / (16 * k**2 * d**3), rel=1e-4)


def test_madsen_displacement_matches_its_formula_and_shallow_limit() -> None:
    from sphflume.wavemaker.theory import second_order_displacement

    H, d, kd = 0.08, 0.4, 0.7
    k = kd / d
    m1 = 2 * (math.cosh(2 * kd) - 1) / (math.sinh(2 * kd) + 2 * kd)
    expected = H**2 / (32 * d) * (3 * math.cosh(kd) / math.sinh(kd) ** 3 - 2 / m1)
    assert second_order_displacement(H, k, d) == pytest.approx(expected, rel=1e-12)
    assert second_order_displacement(H, k, d) == pytest.approx(0.002877, rel=1e-3)
    # shallow water: the bracket tends to 3/(kd)^3 - 2/(kd)
    kd = 1e-2
    assert second_order_displacement(H, kd / d, d) == pytest.approx(
        H**2 / (32 * d) * (3 / kd**3), rel=1e-3
    )


def _second_order(stop_time: float = math.inf):
    return make_motion(
        "piston",
        wave_height=0.08,
        period=1.951,
        depth=0.4,
        ramp_time=3.9,
        order=2,
        periods=None if stop_time == math.inf else stop_time / 1.951,
    )


def test_second_order_piston_adds_the_harmonic_squared_envelope_and_exact_velocity() -> None:
    from sphflume.wavemaker.motions import SecondOrderPistonMotion
    from sphflume.wavemaker.theory import second_order_displacement

    motion = _second_order()
    assert isinstance(motion, SecondOrderPistonMotion)
    k = wavenumber(1.951, 0.4)
    a2 = second_order_displacement(0.08, k, 0.4)
    assert motion.amplitude == pytest.approx(a2)
    omega = 2 * math.pi / 1.951
    for t in (5.0, 9.3):  # after the ramp: the two harmonics exactly
        expected = 0.5 * motion.stroke * math.sin(omega * t) + a2 * math.sin(2 * omega * t)
        assert motion.displacement(t, 0.0) == pytest.approx(expected, abs=1e-15)
    r = ramp(1.5, 3.9)
    first = make_motion("piston", wave_height=0.08, period=1.951, depth=0.4, ramp_time=3.9)
    assert motion.displacement(1.5, 0.0) - first.displacement(1.5, 0.0) == pytest.approx(
        r * r * a2 * math.sin(2 * omega * 1.5)
    )
    assert motion.excursion == pytest.approx(0.5 * motion.stroke + a2)
    eps = 1e-6
    train = _second_order(stop_time=8 * 1.951)
    for m in (motion, train):
        for t in (0.7, 2.2, 3.8, 6.1, 14.0, 15.2):
            slope = (m.displacement(t + eps, 0.0) - m.displacement(t - eps, 0.0)) / (2 * eps)
            assert m.velocity(t, 0.0) == pytest.approx(slope, abs=1e-7)
    assert train.displacement(20.0, 0.0) == 0.0 and train.velocity(20.0, 0.0) == 0.0


def test_first_order_is_the_same_motion_as_before_and_flexible_has_no_second_order() -> None:
    first = make_motion("piston", wave_height=0.08, period=1.951, depth=0.4, ramp_time=3.9)
    assert type(first) is PistonMotion
    assert first == make_motion(
        "piston", wave_height=0.08, period=1.951, depth=0.4, ramp_time=3.9, order=1
    )
    with pytest.raises(ValueError, match="only first-order"):
        make_motion(
            "flexible_piston", wave_height=0.08, period=2.0, depth=0.4, ramp_time=1.0, order=2
        )
    with pytest.raises(ValueError, match="order must be 1 or 2"):
        make_motion("piston", wave_height=0.08, period=2.0, depth=0.4, ramp_time=1.0, order=3)


def test_a_second_order_absorber_takes_the_bound_harmonic_as_part_of_its_target() -> None:
    from sphflume.wavemaker.absorption import AbsorbingPiston

    motion = _second_order()
    gain = 2 * math.pi / 1.951 / (0.08 / motion.stroke)
    box = {}
    absorber = AbsorbingPiston(motion, gain, 1.84, 0.06, 0.0, lambda p, x0: box["eta"], 1e9)
    omega = 2 * math.pi / 1.951
    dt = 0.002
    for k in range(3000):
        t = k * dt
        t_left = t - absorber.delay
        e = ramp(t_left, 3.9)
        # the first-order wave and its bound harmonic (H^2 k / 16 ..., in phase with the
        # crests): nothing to absorb
        box["eta"] = motion.first.elevation(t_left, gain) + motion.bound_amplitude * e * e * (
            math.cos(2 * omega * t_left)
        )
        absorber.before_step(None, t, dt)
        assert abs(absorber.offset_rate) < 1e-12
    # after the ramp the first-order part is (H/2) cos(theta), crests where the bound
    # harmonic has its own
    t = 7.0
    assert motion.first.elevation(t, gain) == pytest.approx(0.04 * math.cos(omega * t))


def test_the_absorbers_offset_is_held_at_the_end_of_its_stroke() -> None:
    """A laboratory paddle's stroke is limited: a long excess moves the offset to the limit
    and holds it there (the bed behind the paddle reaches no further)."""
    from sphflume.wavemaker.absorption import AbsorbingPiston
    from sphflume.wavemaker.motions import PistonMotion

    target = PistonMotion(stroke=0.1, period=1.2, ramp_time=1.2)
    absorber = AbsorbingPiston(target, 2.0, 1.5, 0.15, 0.0, lambda p, x0: 0.5, 1e9, 0.05)
    absorber.MEAN_PERIODS = 1e9  # no high-pass: the excess stays
    dt = 0.01
    for k in range(500):
        absorber.before_step(None, k * dt, dt)
        assert abs(absorber.offset + absorber.offset_rate * dt) <= 0.05 + 1e-12
    assert absorber.offset == pytest.approx(-0.05)


def test_the_lag_filter_delays_the_excess_by_k_s_at_the_wave_frequency_keeping_its_size() -> None:
    """The gauge stands s in front of the face: an incoming wave reaches it k s earlier. The
    absorber's low pass with tan(k s)/omega as time constant delays a sinusoidal excess by
    that phase and, with its gain restored, keeps its amplitude."""
    from sphflume.wavemaker.absorption import gauge_lag_time

    period, wavelength, s = 1.2, 1.94, 0.1
    omega = 2 * math.pi / period
    absorber = _absorber(lambda particles, x0: 0.0)
    absorber.lag_time = gauge_lag_time(s, wavelength, omega)
    phase = 2 * math.pi * s / wavelength
    assert math.atan(omega * absorber.lag_time) == pytest.approx(phase)
    dt = 1e-4
    times = np.arange(0.0, 20 * period, dt)
    out = np.array([absorber._lagged(math.sin(omega * t), dt) for t in times])
    last = times > 18 * period  # past the filter's start
    expected = np.sin(omega * times[last] - phase)
    assert np.max(np.abs(out[last] - expected)) < 2e-3
    assert gauge_lag_time(1.0, wavelength, omega) == pytest.approx(1.0 / omega)  # capped


def test_with_its_lead_taken_back_the_correction_is_in_phase_with_the_ideal_one() -> None:
    """An incoming excess A sin(omega t) at the face (no gauge distance): the ideal paddle
    offset is -G times its integral. The slow part's tracker and the drift term put the
    correction ahead by slow_filters_lead; the lag filter, given that lead, takes it back."""
    from sphflume.wavemaker.absorption import (
        ABSORPTION_DRIFT_PERIODS,
        AbsorbingPiston,
        gauge_lag_time,
        slow_filters_lead,
    )
    from sphflume.wavemaker.motions import PistonMotion

    period, gain, amplitude = 1.2, 2.0, 0.01
    omega = 2 * math.pi / period
    lead = slow_filters_lead(AbsorbingPiston.MEAN_PERIODS, ABSORPTION_DRIFT_PERIODS)
    assert 0.1 < lead < 0.25
    target = PistonMotion(stroke=0.0, period=period, ramp_time=period)
    errors, clock = {}, {"t": 0.0}
    for name, lag in (("without", 0.0), ("with", gauge_lag_time(0.0, 1.94, omega, lead))):
        absorber = AbsorbingPiston(
            target,
            gain,
            1.5,
            0.0,
            0.0,
            lambda p, x0: amplitude * math.sin(omega * clock["t"]),
            ABSORPTION_DRIFT_PERIODS * period,
            lag_time=lag,
        )
        dt = 1e-3
        worst = 0.0
        for k in range(int(30 * period / dt)):
            t = clock["t"] = k * dt
            absorber.before_step(None, t, dt)
            if t > 25 * period:
                ideal = gain * amplitude * math.cos(omega * t) / omega
                worst = max(worst, abs(absorber.offset - ideal))
        errors[name] = worst / (gain * amplitude / omega)
    assert errors["without"] > 0.8 * lead  # a lead of that size, uncorrected
    assert errors["with"] < 0.02


def test_an_absorber_without_lag_time_reads_the_excess_as_it_is_and_old_states_restore() -> None:
    absorber = _absorber(lambda particles, x0: 0.0)
    assert absorber._lagged(0.37, 0.01) == 0.37
    absorber.restore(np.array([0.1, 0.2, 0.3, 0.4]))  # a checkpoint from before the filter
    assert (absorber.offset, absorber.lagged, absorber.trend) == (0.1, 0.0, 0.0)
    absorber.restore(np.array([0.1, 0.2, 0.3, 0.4, 0.5]))  # before the trend
    assert (absorber.lagged, absorber.trend) == (0.5, 0.0)
