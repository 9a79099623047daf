"""Irregular-sea generation (sea_state): the JONSWAP spectrum, its seeded components and the
piston that makes them, against closed forms and against the spectrum of its own signal."""

from __future__ import annotations

import math

import numpy as np
import pytest

from sphflume.analysis.spectral import spectral_statistics, welch_spectrum
from sphflume.wavemaker.sea_state import (
    SpectrumPistonMotion,
    jonswap,
    random_phases,
    read_signal,
    sea_components,
    series_components,
)
from sphflume.wavemaker.theory import piston_height_to_stroke, wavenumber

HM0, TP, GAMMA, DEPTH = 0.12, 2.0, 3.3, 0.5


def test_pierson_moskowitz_moment_matches_its_closed_form() -> None:
    """gamma = 1: S = beta f^-5 exp(-5/4 (fp/f)^4), whose integral is beta fp^-4 / 5."""
    f = np.linspace(0.05, 4.0, 400_001)
    s = jonswap(f, HM0, TP, gamma=1.0)
    fp = 1 / TP
    k = np.searchsorted(f, 0.8)
    beta = s[k] / (f[k] ** -5 * math.exp(-1.25 * (fp / f[k]) ** 4))
    assert beta * fp**-4 / 5 == pytest.approx(HM0**2 / 16, rel=1e-6)


@pytest.mark.parametrize("gamma", [1.0, 3.3, 7.0])
def test_jonswap_variance_is_hm0_squared_over_16_and_peaks_at_fp(gamma) -> None:
    f = np.linspace(1e-3, 10.0, 1_000_001)
    s = jonswap(f, HM0, TP, gamma)
    assert 4 * math.sqrt(np.sum(s) * (f[1] - f[0])) == pytest.approx(HM0, rel=1e-4)
    assert f[np.argmax(s)] == pytest.approx(1 / TP, rel=1e-3)


def test_peak_enhancement_is_gamma() -> None:
    fp = np.array([1 / TP])
    ratio = jonswap(fp, HM0, TP, GAMMA) / jonswap(fp, HM0, TP, 1.0)
    pm_over_j = jonswap(np.array([5.0]), HM0, TP, 1.0) / jonswap(
        np.array([5.0]), HM0, TP, GAMMA
    )  # far from the peak the shapes differ only by their scale
    assert ratio[0] * pm_over_j[0] == pytest.approx(GAMMA, rel=1e-6)


def test_invalid_spectrum_parameters_are_refused() -> None:
    with pytest.raises(ValueError, match="gamma"):
        jonswap(np.array([0.5]), HM0, TP, 0.5)
    with pytest.raises(ValueError, match="frequency_range"):
        sea_components(HM0, TP, GAMMA, (1.2, 3.0), 100, 0)


def test_same_seed_same_phases_on_any_machine() -> None:
    """The values are pinned: PCG64's raw stream is fixed by numpy for a seed."""
    assert random_phases(3, 0) == pytest.approx([4.00214832, 1.69511992, 0.25744424], abs=1e-8)
    assert np.array_equal(random_phases(50, 11), random_phases(50, 11))
    assert not np.allclose(random_phases(50, 11), random_phases(50, 12))
    phases = random_phases(10_000, 5)
    assert phases.min() >= 0.0 and phases.max() < 2 * math.pi
    assert np.mean(phases) == pytest.approx(math.pi, rel=0.02)


def test_components_carry_the_spectrum_inside_their_range() -> None:
    c = sea_components(HM0, TP, GAMMA, (0.5, 3.0), 300, 1)
    assert c.frequency[0] == pytest.approx(0.25)  # 0.25 Hz is a multiple of the spacing
    assert c.repeat_time == pytest.approx(300 / (2.5 / TP))
    t = np.array([3.7, 11.2])
    assert c.elevation(t + c.repeat_time) == pytest.approx(c.elevation(t), abs=1e-9)
    f = np.linspace(0.25 - c.spacing / 2, 1.5 - c.spacing / 2, 200_001)
    inside = np.sum(jonswap(f, HM0, TP, GAMMA)) * (f[1] - f[0])
    assert np.sum(c.amplitude**2) / 2 == pytest.approx(inside, rel=1e-3)
    assert inside > 0.985 * HM0**2 / 16  # 0.5-3 fp holds 99.0 % of the variance


@pytest.mark.parametrize("seed", range(10))
def test_paddle_signal_spectrum_matches_the_target(seed) -> None:
    """The target sea the paddle makes (its wave at the face) over one repeat of the series
    (1,000 components, 400 Tp): Hm0 within 5 %, Tp within 2 % of the JONSWAP target, by the
    Welch spectrum's defaults (8 segments of 89 Tp); the displacement is the same sea through
    Biesel's transfer. Over 30 seeds Hm0 was within 3.6 % and Tp within 1.9 % (the estimator
    itself reads Tp 0.7 % low); with 300 components (120 Tp) Tp was within 3.3 %."""
    c = sea_components(HM0, TP, GAMMA, (0.5, 3.0), 1000, seed)
    paddle = SpectrumPistonMotion(c, depth=DEPTH, ramp_time=0.0, period=TP)
    t = np.arange(0.0, c.repeat_time, 0.05)
    eta = c.elevation(t)
    assert [paddle.elevation(s, 0.0) for s in t[::997]] == pytest.approx(eta[::997], abs=1e-12)
    stats = spectral_statistics(welch_spectrum(t, eta))
    assert stats.hm0 == pytest.approx(HM0, rel=0.05)
    assert stats.tp == pytest.approx(TP, rel=0.02)
    stroke = np.array([float(paddle.displacement(s, 0.0)) for s in t[::7]])
    k = np.array([wavenumber(1 / f, DEPTH) for f in c.frequency])
    transfer = np.array([piston_height_to_stroke(kk, DEPTH) for kk in k])
    assert np.std(stroke) == pytest.approx(
        math.sqrt(np.sum((c.amplitude / transfer) ** 2) / 2), rel=0.02
    )


def test_velocity_is_the_derivative_of_the_displacement() -> None:
    c = sea_components(HM0, TP, GAMMA, (0.5, 3.0), 200, 2)
    paddle = SpectrumPistonMotion(c, depth=DEPTH, ramp_time=3 * TP, period=TP)
    for t in (0.7, 2.9, 13.3):
        step = 1e-6
        difference = (paddle.displacement(t + step, 0.0) - paddle.displacement(t - step, 0.0)) / (
            2 * step
        )
        assert paddle.velocity(t, 0.0) == pytest.approx(difference, rel=1e-6, abs=1e-10)
    assert paddle.displacement(0.0, 0.0) == 0.0 and paddle.velocity(0.0, 0.0) == 0.0


def test_the_sea_ahead_of_the_paddle_has_each_component_k_x_behind() -> None:
    c = sea_components(HM0, TP, GAMMA, (0.5, 3.0), 200, 5)
    paddle = SpectrumPistonMotion(c, depth=DEPTH, ramp_time=3 * TP, period=TP)
    k = np.array([wavenumber(1.0 / f, DEPTH) for f in c.frequency])
    for t in (0.9, 4.0, 17.1):
        assert paddle.elevation_ahead(t, 0.0) == pytest.approx(paddle.elevation(t, 1.0))
    for t in (8.0, 17.1):  # after the ramp: the linear sea, component by component
        expected = np.cos(c.omega * t + c.phase - k * 0.3) @ c.amplitude
        assert paddle.elevation_ahead(t, 0.3) == pytest.approx(expected, rel=1e-12)


def _sea_absorber(reading):
    from sphflume.wavemaker.absorption import AbsorbingPiston

    c = sea_components(HM0, TP, GAMMA, (0.5, 3.0), 200, 6)
    paddle = SpectrumPistonMotion(c, depth=DEPTH, ramp_time=TP, period=TP)
    k_peak = wavenumber(TP, DEPTH)
    celerity = 2 * math.pi / TP / k_peak
    gain = 2 * math.pi / TP / piston_height_to_stroke(k_peak, DEPTH)
    return AbsorbingPiston(paddle, gain, celerity, 0.1, 0.0, reading, 1e9)


def test_an_absorber_that_reads_its_own_sea_at_the_gauge_does_not_correct() -> None:
    """The sea's short components travel slower than the peak's: read against the peak's
    delay, the absorber took their lag for a wave to absorb (each component's own is used)."""
    c = sea_components(HM0, TP, GAMMA, (0.5, 3.0), 200, 6)
    k = np.array([wavenumber(1.0 / f, DEPTH) for f in c.frequency])
    box = {}
    absorber = _sea_absorber(lambda particles, x0: box["eta"])
    dt = 0.002
    for step in range(2000):  # from after the ramp, the linear sea at the gauge
        t = 2 * TP + step * dt
        box["eta"] = np.cos(c.omega * t + c.phase - k * 0.1) @ c.amplitude
        absorber.before_step(None, t, dt)
        assert abs(absorber.offset_rate) < 1e-12
    # the one delay of the peak's celerity is another target
    one_delay = absorber.target.elevation(5.0 - absorber.delay, 0.0)
    assert abs(one_delay - absorber.target_elevation(5.0)) > 1e-3 * HM0


def test_excursion_bounds_the_motion_and_is_a_few_standard_deviations() -> None:
    c = sea_components(HM0, TP, GAMMA, (0.5, 3.0), 200, 4)
    paddle = SpectrumPistonMotion(c, depth=DEPTH, ramp_time=0.0, period=TP)
    t = np.arange(0.0, c.repeat_time, 0.01)
    x = np.array([float(paddle.displacement(s, 0.0)) for s in t])
    assert np.max(np.abs(x)) <= paddle.excursion * 1.01
    assert 2.5 * np.std(x) < paddle.excursion < 5.0 * np.std(x)


@pytest.mark.parametrize("signal", ["elevation", "displacement"])
def test_a_replayed_signal_makes_the_sea_it_holds(tmp_path, signal) -> None:
    """A CSV of a sea's target elevation (or of its paddle displacement) over one repeat,
    read back into components: the same paddle motion and target sea, to round-off."""
    c = sea_components(HM0, TP, GAMMA, (0.5, 3.0), 200, 3)
    paddle = SpectrumPistonMotion(c, depth=DEPTH, ramp_time=0.0, period=TP)
    dt = c.repeat_time / 4000
    t = np.arange(4000) * dt
    value = (
        c.elevation(t)
        if signal == "elevation"
        else np.array([float(paddle.displacement(s, 0.0)) for s in t])
    )
    path = tmp_path / "signal.csv"
    np.savetxt(path, np.column_stack([t, value]), delimiter=",", header="t,value", comments="")
    read = series_components(*read_signal(str(path)), signal, DEPTH, (0.2 / TP, 4.0 / TP))
    replay = SpectrumPistonMotion(read, depth=DEPTH, ramp_time=0.0, period=TP)
    for s in (0.3, 17.1, 55.5):
        assert replay.elevation(s, 0.0) == pytest.approx(paddle.elevation(s, 0.0), abs=1e-9)
        assert float(replay.displacement(s, 0.0)) == pytest.approx(
            float(paddle.displacement(s, 0.0)), abs=1e-9
        )
    assert read.repeat_time == pytest.approx(c.repeat_time)


def test_a_bad_signal_file_says_what_is_wrong(tmp_path) -> None:
    path = tmp_path / "bad.csv"
    path.write_text("t,eta\n0,0\n0.1,0.2\n0.3,0.1\n" + "".join(f"{k},0\n" for k in range(1, 20)))
    with pytest.raises(ValueError, match="increasing|uniformly"):
        read_signal(str(path))
    with pytest.raises(ValueError, match="cannot read it"):
        read_signal(str(tmp_path / "missing.csv"))
