"""Spectral statistics (diagnostics.spectral) and the incident/reflected split of an irregular
sea (diagnostics.spectral_split), on synthetic records with known answers."""

from __future__ import annotations

import math

import numpy as np
import pytest

from sphflume.analysis.spectral import spectral_statistics, welch_spectrum
from sphflume.analysis.spectral_split import spacing_warnings, split_spectra
from sphflume.wavemaker.sea_state import sea_components
from sphflume.wavemaker.theory import wavenumber

DEPTH, TP = 0.5, 2.0


def test_welch_density_integrates_to_the_variance_of_a_sine() -> None:
    t = np.arange(0.0, 400.0, 0.05)
    eta = 0.3 * np.sin(2 * math.pi * 0.5 * t + 0.2) + 0.1
    spectrum = welch_spectrum(t, eta, segment_seconds=40.0)
    assert spectrum.segments == 19
    assert spectrum.resolution == pytest.approx(1 / 40.0)
    assert np.sum(spectrum.density) * spectrum.resolution == pytest.approx(0.3**2 / 2, rel=1e-3)
    stats = spectral_statistics(spectrum)
    assert stats.hm0 == pytest.approx(4 * 0.3 / math.sqrt(2), rel=1e-3)
    assert stats.tp == pytest.approx(2.0, rel=1e-3)
    assert stats.tp_highest_bin == pytest.approx(2.0, rel=1e-3)
    # a single frequency's periods are all its own
    assert stats.tm_minus_1_0 == pytest.approx(2.0, rel=0.01)
    assert stats.tm01 == pytest.approx(2.0, rel=0.01)
    assert stats.tm02 == pytest.approx(2.0, rel=0.01)


def test_moments_of_two_sines_match_their_closed_forms() -> None:
    """Variance a^2/2 at each frequency: m_n = sum a^2/2 f^n."""
    t = np.arange(0.0, 800.0, 0.05)
    (a1, f1), (a2, f2) = (0.2, 0.5), (0.1, 1.0)
    eta = a1 * np.cos(2 * math.pi * f1 * t) + a2 * np.cos(2 * math.pi * f2 * t + 1.0)
    stats = spectral_statistics(welch_spectrum(t, eta, segment_seconds=80.0))
    m = {n: a1**2 / 2 * f1**n + a2**2 / 2 * f2**n for n in (-1, 0, 1, 2)}
    assert stats.hm0 == pytest.approx(4 * math.sqrt(m[0]), rel=1e-3)
    assert stats.tm_minus_1_0 == pytest.approx(m[-1] / m[0], rel=1e-3)
    assert stats.tm01 == pytest.approx(m[0] / m[1], rel=1e-3)
    assert stats.tm02 == pytest.approx(math.sqrt(m[0] / m[2]), rel=1e-3)


def test_a_band_keeps_only_its_frequencies() -> None:
    t = np.arange(0.0, 800.0, 0.05)
    eta = 0.2 * np.cos(2 * math.pi * 0.5 * t) + 0.1 * np.cos(2 * math.pi * 0.05 * t)
    stats = spectral_statistics(welch_spectrum(t, eta, segment_seconds=160.0), band=(0.2, 2.0))
    assert stats.hm0 == pytest.approx(4 * 0.2 / math.sqrt(2), rel=0.01)
    assert stats.band_hz == (0.2, 2.0)


def test_a_segment_longer_than_the_record_is_refused() -> None:
    t = np.arange(0.0, 10.0, 0.1)
    with pytest.raises(ValueError, match="does not fit"):
        welch_spectrum(t, np.sin(t), segment_seconds=20.0)


def _array_records(x, incident_amplitude, reflected_amplitude, seed=3, regular=None):
    """eta at gauges x of an incident sea and its reflection (a fraction, shifted 1 rad), and
    each part's record at x[0]."""
    if regular is None:
        c = sea_components(0.1, TP, 3.3, (0.5, 3.0), 300, seed)
        frequency, amplitude, phase = c.frequency, c.amplitude, c.phase
        t = np.arange(0.0, c.repeat_time, 0.02)
    else:
        frequency, amplitude, phase = np.array([regular]), np.array([1.0]), np.array([0.4])
        t = np.arange(0.0, 480.0, 0.02)
    k = np.array([wavenumber(1 / f, DEPTH) for f in frequency])
    theta = np.multiply.outer(t, 2 * math.pi * frequency)
    parts = []
    for a, sign, shift in ((incident_amplitude, -1, 0.0), (reflected_amplitude, 1, 1.0)):
        parts.append(
            np.array([np.cos(theta + sign * k * xp + phase + shift) @ (a * amplitude) for xp in x])
        )
    return t, parts[0] + parts[1], parts[0][0], parts[1][0]


@pytest.mark.parametrize("gauges", [2, 3, 4])
def test_split_of_a_regular_wave_returns_its_amplitudes(gauges) -> None:
    wavelength = 2 * math.pi / wavenumber(TP, DEPTH)
    x = (np.array([0.0, 0.1, 0.27, 0.38]) * wavelength + 2.0)[:gauges]
    t, eta, _, _ = _array_records(x, 0.05, 0.02, regular=1 / TP)
    split = split_spectra(t, eta, x, DEPTH, segment_seconds=48.0)
    assert split.incident_statistics.hm0 == pytest.approx(4 * 0.05 / math.sqrt(2), rel=0.02)
    assert split.reflected_statistics.hm0 == pytest.approx(4 * 0.02 / math.sqrt(2), rel=0.02)
    assert split.reflection_coefficient == pytest.approx(0.4, rel=0.02)


@pytest.mark.parametrize("seed", [1, 3])
def test_mansard_funke_split_of_an_irregular_sea_returns_both_seas(seed) -> None:
    """Against the spectra of the known incident and reflected records at x[0], within 2 %."""
    wavelength = 2 * math.pi / wavenumber(TP, DEPTH)
    x = np.array([0.0, 0.1, 0.27]) * wavelength + 3.0
    t, eta, incident, reflected = _array_records(x, 1.0, 0.4, seed=seed)
    band = (0.5 / TP, 3.0 / TP)
    split = split_spectra(t, eta, x, DEPTH, band=band)
    expected_incident = spectral_statistics(welch_spectrum(t, incident), band)
    expected_reflected = spectral_statistics(welch_spectrum(t, reflected), band)
    assert split.incident_statistics.hm0 == pytest.approx(expected_incident.hm0, rel=0.02)
    assert split.reflected_statistics.hm0 == pytest.approx(expected_reflected.hm0, rel=0.02)
    assert split.incident_statistics.tp == pytest.approx(expected_incident.tp, rel=0.02)
    assert split.reflection_coefficient == pytest.approx(
        expected_reflected.hm0 / expected_incident.hm0, rel=0.02
    )
    summary = split.summary()
    assert summary["incident"]["hm0"] == split.incident_statistics.hm0
    assert summary["spectrum"]["window"] == "hann"


def test_singular_spacings_are_warned_and_good_ones_are_not() -> None:
    wavelength = 2 * math.pi / wavenumber(TP, DEPTH)
    assert spacing_warnings(np.array([0.0, 0.1, 0.27]) * wavelength, TP, DEPTH) == []
    warnings = spacing_warnings([0.0, 0.5 * wavelength], TP, DEPTH)
    assert any("near 0.5 L" in w for w in warnings)
    assert any("0.05-0.45 L" in w for w in warnings)
    with pytest.raises(ValueError, match="two or more gauges"):
        split_spectra(np.arange(100.0), np.zeros((1, 100)), [1.0], DEPTH)


def test_sea_statistics_of_a_known_set_of_waves() -> None:
    """Three sines of heights 0.3, 0.6, 0.9 m (periods 1, 2, 3 s) in sequence: H1/3 is the
    highest, Hmax too, Tm the mean period."""
    from sphflume.analysis.waves import sea_statistics

    pieces, start = [], 0.0
    for height, period in ((0.3, 1.0), (0.6, 2.0), (0.9, 3.0)):
        t = np.arange(0.0, period, 0.001)
        pieces.append((start + t, 0.5 * height * np.sin(2 * math.pi * t / period)))
        start += period
    t = np.concatenate([p[0] for p in pieces] + [np.array([start])])
    eta = np.concatenate([p[1] for p in pieces] + [np.array([0.0])])
    eta[0] = -1e-9  # an up-crossing at t = 0
    stats = sea_statistics(t, eta, 0.0, start)
    assert stats.waves == 3
    assert stats.h_one_third == pytest.approx(0.9, rel=1e-3)
    assert stats.t_one_third == pytest.approx(3.0, rel=1e-3)
    assert stats.h_max == pytest.approx(0.9, rel=1e-3)
    assert stats.tm == pytest.approx(2.0, rel=1e-3)


def test_sea_statistics_of_a_jonswap_sea_follow_rayleigh() -> None:
    """A narrow-band sea's H1/3 is about Hm0 (Rayleigh: 4.0 sqrt(m0); a JONSWAP sea's reads
    a few per cent lower, Goda 2010), Hmax about 1.6-2 Hm0 over a few hundred waves."""
    from sphflume.analysis.waves import sea_statistics

    c = sea_components(0.1, TP, 3.3, (0.5, 3.0), 1000, 2)
    t = np.arange(0.0, c.repeat_time, 0.02)
    stats = sea_statistics(t, c.elevation(t), 0.0, t[-1])
    hm0 = spectral_statistics(welch_spectrum(t, c.elevation(t))).hm0
    assert stats.waves > 300
    assert 0.9 * hm0 < stats.h_one_third < 1.02 * hm0
    assert 1.4 * hm0 < stats.h_max < 2.2 * hm0
