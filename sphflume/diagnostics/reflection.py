"""Incident and reflected regular waves from an array of gauges.

A regular wave of period T in front of a reflecting structure is, at its first harmonic, an
incident wave travelling up the flume and a reflected one travelling back. At gauges x_j the
two have phases -theta_j and +theta_j, theta_j = int_{x_ref}^{x_j} k(x) dx, and amplitudes that
shoal with the local group velocity (linear energy flux, both directions alike); so over one
period the first harmonic at each gauge, fitted by least squares to all gauges at once, gives
the incident and reflected amplitudes at x_ref. This is the frequency-by-frequency method of
Goda & Suzuki (two gauges) and Mansard & Funke (three or more, least squares), here at the one
frequency of a regular wave, over a slowly varying depth (the phase and shoaling by WKB).

Over a whole period the higher harmonics of a nonlinear wave are orthogonal to the first, so
they do not bias the fit; the incident height returned is twice the incident first-harmonic
amplitude, which is the crest-to-trough height of a second-order Stokes wave.

References
----------
Goda, Y. & Suzuki, Y. (1976). Estimation of incident and reflected waves in random wave
experiments. Proc. 15th Coastal Eng. Conf., ASCE, 828-845.
Mansard, E. P. D. & Funke, E. R. (1980). The measurement of incident and reflected spectra
using a least squares method. Proc. 17th Coastal Eng. Conf., ASCE, 154-172.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass

import numpy as np

from sphflume.wavemaker import G, wavenumber

PHASE_SAMPLES = 200  # points of the trapezoidal integral of k between x_ref and each gauge
MIN_SAMPLES = 8  # a window's samples per gauge, at least: the fit has four unknowns and a mean


@dataclass(frozen=True)
class RegularSplit:
    """One window's split at x_ref."""

    t_start: float
    incident_height: float  # twice the incident first-harmonic amplitude [m]
    reflected_height: float  # [m]

    @property
    def reflection(self) -> float:
        """Reflected over incident height (NaN for no incident wave)."""
        if self.incident_height == 0.0:
            return math.nan
        return self.reflected_height / self.incident_height


@dataclass(frozen=True)
class ArrayGeometry:
    """Phase theta_j and shoaling factor K_j of each gauge relative to x_ref."""

    phase: np.ndarray
    shoaling: np.ndarray

    @classmethod
    def along(
        cls,
        x: Sequence[float],
        x_ref: float,
        depth_at: Callable[[float], float],
        period: float,
        g: float = G,
    ) -> ArrayGeometry:
        def group_velocity(depth: float) -> float:
            k = wavenumber(period, depth, g)
            kd = k * depth
            return 0.5 * (1.0 + 2.0 * kd / math.sinh(2.0 * kd)) * (2.0 * math.pi / period) / k

        phase, shoaling = [], []
        reference_cg = group_velocity(depth_at(x_ref))
        for xj in x:
            path = np.linspace(x_ref, xj, PHASE_SAMPLES)
            k = np.array([wavenumber(period, depth_at(float(s)), g) for s in path])
            phase.append(float(np.sum(0.5 * (k[1:] + k[:-1]) * np.diff(path))))
            shoaling.append(math.sqrt(reference_cg / group_velocity(depth_at(xj))))
        return cls(np.array(phase), np.array(shoaling))


def split_regular(
    t: np.ndarray,
    eta: np.ndarray,
    geometry: ArrayGeometry,
    period: float,
    starts: Sequence[float],
) -> list[RegularSplit]:
    """The incident and reflected heights at x_ref in each window [start, start + T).

    ``eta`` is (gauges, samples). The model at gauge j is
    K_j [a cos(w t - th_j) + b sin(w t - th_j) + c cos(w t + th_j) + d sin(w t + th_j)] + m_j
    (m_j: the gauge's mean over the window). A window in which any gauge is dry (NaN) or that
    holds fewer than MIN_SAMPLES samples is left out.
    """
    omega = 2.0 * math.pi / period
    gauges = eta.shape[0]
    splits = []
    for start in starts:
        inside = (t >= start) & (t < start + period)
        window = eta[:, inside]
        if window.shape[1] < MIN_SAMPLES or not np.all(np.isfinite(window)):
            continue
        phase_t = omega * t[inside]
        rows, values = [], []
        for j in range(gauges):
            shoal, theta = geometry.shoaling[j], geometry.phase[j]
            means = np.zeros((phase_t.size, gauges))
            means[:, j] = 1.0
            waves = shoal * np.column_stack(
                [
                    np.cos(phase_t - theta),
                    np.sin(phase_t - theta),
                    np.cos(phase_t + theta),
                    np.sin(phase_t + theta),
                ]
            )
            rows.append(np.hstack([waves, means]))
            values.append(window[j])
        solution, *_ = np.linalg.lstsq(np.vstack(rows), np.concatenate(values), rcond=None)
        a, b, c, d = solution[:4]
        splits.append(RegularSplit(float(start), 2.0 * math.hypot(a, b), 2.0 * math.hypot(c, d)))
    return splits
