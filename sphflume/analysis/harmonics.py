"""Harmonics of a regular wave along a flume, and the free and bound parts of its second.

A regular wave of frequency omega made by a paddle has, at second order, a second harmonic
(2 omega) of two parts: the bound (Stokes) harmonic, which travels with the wave at wavenumber
2k, and a free wave of its own, at the wavenumber k_2 that linear dispersion gives 2 omega
(omega_2^2 = g k_2 tanh(k_2 d)), which a first-order paddle makes as a by-product. Along the
flume the two beat, with the beat length 2 pi / |k_2 - 2k|. Gauges at several x separate them:
the complex amplitude of the second harmonic at each gauge is fitted, in least squares, by

    Z_2(x) = B exp(-i 2k x) + F exp(-i k_2 x),

with k the wavenumber measured from the first harmonic's phase along the gauges (the SPH
wave's own, which may differ from linear theory by a few per cent). |B| is the bound
harmonic's amplitude, |F| the free one's.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from sphflume.wavemaker.theory import wavenumber


def harmonic_amplitudes(
    t: np.ndarray, eta: np.ndarray, omega: float, window: tuple[float, float], harmonics: int = 2
) -> np.ndarray:
    """Complex amplitudes a_n (n = 1..harmonics) of eta(t) = Re sum_n a_n exp(i n omega t)
    + mean over the window, fitted in least squares (a window of whole periods makes them the
    Fourier coefficients). NaN samples (a dry gauge) are left out."""
    inside = (t >= window[0]) & (t <= window[1]) & np.isfinite(eta)
    t, eta = t[inside], eta[inside]
    columns = [np.ones_like(t)]
    for n in range(1, harmonics + 1):
        columns += [np.cos(n * omega * t), -np.sin(n * omega * t)]
    coefficients = np.linalg.lstsq(np.column_stack(columns), eta, rcond=None)[0]
    return coefficients[1::2] + 1j * coefficients[2::2]


def measured_wavenumber(x: np.ndarray, first: np.ndarray) -> float:
    """The wavenumber of a progressive first harmonic a_1(x) ~ exp(-i k x): the slope of its
    unwrapped phase along x (least squares)."""
    phase = np.unwrap(np.angle(first))
    return float(-np.polyfit(x, phase, 1)[0])


def free_wavenumber(omega: float, depth: float, g: float) -> float:
    """k_2 of the free second harmonic of a wave of frequency omega: the wavenumber linear
    dispersion gives the frequency 2 omega (period pi / omega)."""
    return wavenumber(math.pi / omega, depth, g)


@dataclass(frozen=True)
class SecondHarmonic:
    """The second harmonic along a flume split into its bound and free parts (amplitudes in m)."""

    k: float  # the first harmonic's wavenumber, measured (rad/m)
    k_free: float  # of the free second harmonic (rad/m)
    bound: complex  # B
    free: complex  # F
    first_amplitude: float  # mean |a_1| over the gauges (m)
    residual: float  # rms misfit of Z_2(x) (m)

    @property
    def beat_length(self) -> float:
        return 2.0 * math.pi / abs(self.k_free - 2.0 * self.k)


def split_second_harmonic(
    x: np.ndarray, first: np.ndarray, second: np.ndarray, k_free: float
) -> SecondHarmonic:
    """Bound and free second harmonics from the complex amplitudes at gauges ``x``.

    ``first`` and ``second`` are a_1 and a_2 at each gauge (:func:`harmonic_amplitudes`);
    ``k_free`` the free wave's wavenumber (:func:`free_wavenumber`). The gauges should span a
    beat length or more, else B and F are poorly separated.
    """
    x = np.asarray(x, dtype=float)
    k = measured_wavenumber(x, first)
    basis = np.column_stack([np.exp(-2j * k * x), np.exp(-1j * k_free * x)])
    (bound, free), *_ = np.linalg.lstsq(basis, second, rcond=None)
    residual = float(np.sqrt(np.mean(np.abs(basis @ np.array([bound, free]) - second) ** 2)))
    return SecondHarmonic(
        k, k_free, complex(bound), complex(free), float(np.mean(np.abs(first))), residual
    )


def second_harmonic_along(
    t: np.ndarray,
    records: list[np.ndarray],
    x: np.ndarray,
    omega: float,
    window: tuple[float, float],
    depth: float,
    g: float,
) -> SecondHarmonic:
    """:func:`split_second_harmonic` of gauge records eta(t) at positions ``x``, their
    harmonics fitted over ``window``."""
    amplitudes = np.array([harmonic_amplitudes(t, eta, omega, window) for eta in records])
    k_free = free_wavenumber(omega, depth, g)
    return split_second_harmonic(x, amplitudes[:, 0], amplitudes[:, 1], k_free)
