"""The incident/reflected split of a regular wave over a gauge array (diagnostics.reflection)."""

from __future__ import annotations

import math

import numpy as np
import pytest

from sphflume.analysis.reflection import ArrayGeometry, split_regular
from sphflume.wavemaker.theory import wavenumber

T, D = 4.73, 2.5


def _synthetic(x, geometry, incident, reflected, phases=(0.3, 1.9), harmonic=0.0, noise=0.0):
    """eta at the gauges from the model the split assumes, plus a second harmonic travelling
    with the incident wave and white noise."""
    omega = 2 * math.pi / T
    t = np.arange(0.0, 6 * T, 0.02)
    rng = np.random.default_rng(7)
    rows = []
    for j in range(len(x)):
        theta, shoal = geometry.phase[j], geometry.shoaling[j]
        eta = shoal * (
            0.5 * incident * np.cos(omega * t - theta + phases[0])
            + 0.5 * reflected * np.cos(omega * t + theta + phases[1])
        )
        eta += harmonic * np.cos(2 * (omega * t - theta) + 0.4) + 0.01
        rows.append(eta + noise * rng.standard_normal(t.size))
    return t, np.array(rows)


def test_flat_bed_geometry_is_k_times_distance_without_shoaling() -> None:
    x = [3.0, 5.0, 7.0, 8.5]
    geometry = ArrayGeometry.along(x, 7.0, lambda s: D, T)
    k = wavenumber(T, D)
    assert geometry.phase == pytest.approx(k * (np.array(x) - 7.0), rel=1e-9)
    assert geometry.shoaling == pytest.approx(np.ones(4))


def test_sloping_bed_phase_is_the_integral_of_k_and_shallow_shoaling_is_greens_law() -> None:
    def depth(s: float) -> float:
        return 3.0 - 0.1 * s

    geometry = ArrayGeometry.along([2.0, 9.0], 7.0, depth, T)
    fine = np.linspace(7.0, 2.0, 20001)
    k = np.array([wavenumber(T, depth(s)) for s in fine])
    integral = float(np.sum(0.5 * (k[1:] + k[:-1]) * np.diff(fine)))
    assert geometry.phase[0] == pytest.approx(integral, rel=1e-5)
    assert geometry.phase[1] > 0 > geometry.phase[0]
    # a long wave (T = 200 s) over 0.3 to 0.1 m: K = (d_ref / d)^(1/4)
    shallow = ArrayGeometry.along([1.0], 0.0, lambda s: 0.3 - 0.2 * s, 200.0)
    assert shallow.shoaling[0] == pytest.approx((0.3 / 0.1) ** 0.25, rel=2e-3)


def test_known_incident_and_reflected_heights_come_back_within_2_percent() -> None:
    x = [3.0, 5.0, 7.0, 8.5]
    geometry = ArrayGeometry.along(x, 7.0, lambda s: 3.0 - 0.1 * max(s - 2.1, 0.0), T)
    t, eta = _synthetic(x, geometry, incident=1.0, reflected=0.35, harmonic=0.08, noise=0.02)
    splits = split_regular(t, eta, geometry, T, [T, 2.3 * T, 4 * T])
    assert len(splits) == 3
    for split in splits:
        assert split.incident_height == pytest.approx(1.0, rel=0.02)
        assert split.reflected_height == pytest.approx(0.35, rel=0.02)
        assert split.reflection == pytest.approx(0.35, rel=0.03)


def test_a_standing_wave_reflects_all_and_a_progressive_one_nothing() -> None:
    x = [3.0, 5.0, 7.0]
    geometry = ArrayGeometry.along(x, 7.0, lambda s: D, T)
    for reflected, expected in ((0.6, 1.0), (0.0, 0.0)):
        t, eta = _synthetic(x, geometry, incident=0.6, reflected=reflected)
        (split,) = split_regular(t, eta, geometry, T, [2 * T])
        assert split.reflection == pytest.approx(expected, abs=1e-9)


def test_a_window_with_a_dry_gauge_or_past_the_series_is_left_out() -> None:
    x = [3.0, 5.0, 7.0]
    geometry = ArrayGeometry.along(x, 7.0, lambda s: D, T)
    t, eta = _synthetic(x, geometry, incident=1.0, reflected=0.2)
    eta[1, (t > 2 * T) & (t < 2.2 * T)] = np.nan
    starts = [T, 2 * T, 10 * T]
    assert [s.t_start for s in split_regular(t, eta, geometry, T, starts)] == [T]


def test_bound_harmonics_travel_with_their_wave_and_the_height_is_crest_to_trough() -> None:
    """A steep incident wave (first harmonic 0.45 m, a bound second 0.08 m and third 0.02 m)
    and a reflected one (0.15 m, with 0.01 m at 2 w): rebuilt, their crest-to-trough heights
    come back; the first harmonic alone gives 0.9 m for the incident wave."""
    x = [3.0, 5.0, 7.0, 8.5]
    geometry = ArrayGeometry.along(x, 7.0, lambda s: 3.0 - 0.1 * max(s - 2.1, 0.0), T)
    omega = 2 * math.pi / T
    t = np.arange(0.0, 4 * T, 0.02)
    phase = np.linspace(0, 2 * math.pi, 100001)
    crest_trough_in = np.ptp(
        0.45 * np.cos(phase) + 0.08 * np.cos(2 * phase) + 0.02 * np.cos(3 * phase)
    )
    crest_trough_re = np.ptp(0.15 * np.cos(phase) + 0.01 * np.cos(2 * phase))
    rows = []
    for j in range(len(x)):
        theta, shoal = geometry.phase[j], geometry.shoaling[j]
        up, back = omega * t - theta, omega * t + theta + 0.7
        eta = 0.45 * np.cos(up) + 0.08 * np.cos(2 * up) + 0.02 * np.cos(3 * up)
        eta += 0.15 * np.cos(back) + 0.01 * np.cos(2 * back)
        rows.append(shoal * eta)
    eta = np.array(rows)
    (first,) = split_regular(t, eta, geometry, T, [T])
    assert first.incident_height == pytest.approx(0.9, rel=1e-3)  # sampled, not quite orthogonal
    (split,) = split_regular(t, eta, geometry, T, [T], harmonics=3)
    assert split.incident_height == pytest.approx(crest_trough_in, rel=1e-4)
    assert split.reflected_height == pytest.approx(crest_trough_re, rel=1e-4)
    assert split.incident_first_harmonic_height == pytest.approx(0.9, rel=1e-4)
    assert first.incident_first_harmonic_height == first.incident_height


def test_higher_harmonics_are_fitted_only_beyond_second_order_stokes() -> None:
    from sphflume.analysis.reflection import HARMONICS, harmonics_for

    assert harmonics_for(0.04, 1.2, 0.4) == 1  # the absorption flume: Ursell number 2.4
    assert harmonics_for(1.0, 4.73, 2.51) == HARMONICS  # Saville at x = 7 m: 30
