"""Harmonic analysis of gauge records: amplitudes, the measured wavenumber, and the split of a
second harmonic into its bound and free parts, on synthetic waves of known amplitudes."""

from __future__ import annotations

import math

import numpy as np
import pytest

from sphflume.analysis.harmonics import (
    free_wavenumber,
    harmonic_amplitudes,
    split_second_harmonic,
)
from sphflume.wavemaker.theory import wavenumber

DEPTH, PERIOD, G = 0.4, 1.951, 9.81
OMEGA = 2 * math.pi / PERIOD


def synthetic(x, t, a1=0.04, bound=0.008, free=0.0045, phase_b=0.3, phase_f=-1.1, k=None):
    k = wavenumber(PERIOD, DEPTH, G) if k is None else k
    k2 = free_wavenumber(OMEGA, DEPTH, G)
    return (
        a1 * np.cos(k * x - OMEGA * t)
        + bound * np.cos(2 * k * x - 2 * OMEGA * t + phase_b)
        + free * np.cos(k2 * x - 2 * OMEGA * t + phase_f)
        + 0.001  # a set-up: the mean is fitted apart
    )


def test_amplitudes_of_a_record_are_its_harmonics() -> None:
    t = np.arange(0.0, 30.0, 0.02)
    eta = 0.03 * np.cos(OMEGA * t - 0.4) + 0.005 * np.cos(2 * OMEGA * t + 1.0)
    eta[::17] = np.nan  # dry samples are left out
    a = harmonic_amplitudes(t, eta, OMEGA, (5.0, 5.0 + 8 * PERIOD))
    assert a[0] == pytest.approx(0.03 * np.exp(-0.4j), abs=1e-12)
    assert a[1] == pytest.approx(0.005 * np.exp(1.0j), abs=1e-12)


@pytest.mark.parametrize("k_scale", [1.0, 0.97])
def test_bound_and_free_parts_are_recovered_with_the_waves_own_wavenumber(k_scale) -> None:
    """The SPH wave's wavenumber may differ from linear theory's: it is measured."""
    k = k_scale * wavenumber(PERIOD, DEPTH, G)
    t = np.arange(0.0, 20.0, 0.02)
    x = np.arange(0.5, 7.01, 0.5)
    window = (4.0, 4.0 + 4 * PERIOD)
    amplitudes = np.array(
        [harmonic_amplitudes(t, synthetic(xi, t, k=k), OMEGA, window) for xi in x]
    )
    split = split_second_harmonic(
        x, amplitudes[:, 0], amplitudes[:, 1], free_wavenumber(OMEGA, DEPTH, G)
    )
    assert split.k == pytest.approx(k, rel=1e-9)
    assert abs(split.bound) == pytest.approx(0.008, rel=1e-6)
    assert abs(split.free) == pytest.approx(0.0045, rel=1e-6)
    assert np.angle(split.bound) == pytest.approx(-0.3, abs=1e-6)  # cos(... + phase)
    assert split.first_amplitude == pytest.approx(0.04, rel=1e-9)
    assert split.residual < 1e-9
    assert 6.0 < split.beat_length < 7.0 or k_scale != 1.0


def test_without_a_free_wave_the_free_part_is_nil() -> None:
    t = np.arange(0.0, 20.0, 0.02)
    x = np.arange(0.5, 7.01, 0.5)
    window = (4.0, 4.0 + 4 * PERIOD)
    amplitudes = np.array(
        [harmonic_amplitudes(t, synthetic(xi, t, free=0.0), OMEGA, window) for xi in x]
    )
    split = split_second_harmonic(
        x, amplitudes[:, 0], amplitudes[:, 1], free_wavenumber(OMEGA, DEPTH, G)
    )
    assert abs(split.free) < 1e-9
