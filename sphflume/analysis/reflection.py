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
they do not bias its fit; they are fitted as well, each bound to its wave (n times its phase),
and the heights returned are crest to trough of the incident and of the reflected wave so
rebuilt: a steep wave's first harmonic alone is lower than its height.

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

from sphflume.case.limits import STOKES_URSELL_LIMIT
from sphflume.wavemaker.theory import G, group_velocity, wavenumber

PHASE_SAMPLES = 200  # points of the trapezoidal integral of k between x_ref and each gauge
MIN_SAMPLES = 8  # a window's samples per gauge and harmonic, at least (four unknowns each)
# harmonics fitted for the height of a wave beyond second-order Stokes theory: in Saville's 1 m
# wave over 2.5 m (Ursell number 30; configuration 2 at dx 0.075 m, cases/saville/long_results)
# the second added about 6 % to the first harmonic's height, the third 3 %, the fourth 1.5 %
HARMONICS = 3


def harmonics_for(height: float, period: float, depth: float, g: float = G) -> int:
    """Harmonics that the split fits for a wave of this height: 1 where second-order Stokes
    theory holds (Ursell number H L^2 / d^3 below STOKES_URSELL_LIMIT), whose crest-to-trough
    height is exactly twice the first harmonic's amplitude, so that higher harmonics would only
    add the gauges' noise to it; beyond, HARMONICS."""
    wavelength = 2.0 * math.pi / wavenumber(period, depth, g)
    ursell = height * wavelength**2 / depth**3
    return 1 if ursell < STOKES_URSELL_LIMIT else HARMONICS


@dataclass(frozen=True)
class RegularSplit:
    """One window's split at x_ref."""

    t_start: float
    incident_height: float  # crest to trough of the incident wave as fitted [m]
    reflected_height: float  # [m]
    # twice the incident first harmonic's amplitude [m]: what linear wavemaker theory's H is
    # of a generated wave; the higher harmonics, which the crest-to-trough height includes,
    # are partly bound (Stokes) and partly free (the structure's reflected harmonics
    # re-reflected by the paddle, whose absorber is tuned to the first harmonic)
    incident_first_harmonic_height: float = math.nan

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
        phase, shoaling = [], []
        reference_cg = group_velocity(period, depth_at(x_ref), g)
        for xj in x:
            path = np.linspace(x_ref, xj, PHASE_SAMPLES)
            k = np.array([wavenumber(period, depth_at(float(s)), g) for s in path])
            phase.append(float(np.sum(0.5 * (k[1:] + k[:-1]) * np.diff(path))))
            shoaling.append(math.sqrt(reference_cg / group_velocity(period, depth_at(xj), g)))
        return cls(np.array(phase), np.array(shoaling))


def split_regular(
    t: np.ndarray,
    eta: np.ndarray,
    geometry: ArrayGeometry,
    period: float,
    starts: Sequence[float],
    harmonics: int = 1,
) -> list[RegularSplit]:
    """The incident and reflected heights at x_ref in each window [start, start + T).

    ``eta`` is (gauges, samples). The model at gauge j is, for n = 1 .. ``harmonics``,
    K_j sum_n [a_n cos n(w t - th_j) + b_n sin n(w t - th_j) + c_n cos n(w t + th_j)
    + d_n sin n(w t + th_j)] + m_j (m_j: the gauge's mean over the window): the higher
    harmonics bound to their wave, travelling with its phase, as a steady nonlinear wave's
    are. The heights are crest to trough of each wave so rebuilt (with one harmonic, twice
    its amplitude). A window in which any gauge is dry (NaN) or that holds fewer than
    MIN_SAMPLES samples per unknown pair is left out.
    """
    omega = 2.0 * math.pi / period
    gauges = eta.shape[0]
    orders = np.arange(1, harmonics + 1)
    splits = []
    for start in starts:
        inside = (t >= start) & (t < start + period)
        window = eta[:, inside]
        if window.shape[1] < MIN_SAMPLES * harmonics or not np.all(np.isfinite(window)):
            continue
        phase_t = omega * t[inside]
        rows, values = [], []
        for j in range(gauges):
            means = np.zeros((phase_t.size, gauges))
            means[:, j] = 1.0
            waves = geometry.shoaling[j] * _waves(phase_t, geometry.phase[j], orders)
            rows.append(np.hstack([waves, means]))
            values.append(window[j])
        solution, *_ = np.linalg.lstsq(np.vstack(rows), np.concatenate(values), rcond=None)
        incident, reflected = _rebuilt_heights(solution[: 4 * harmonics], orders)
        first = 2.0 * math.hypot(solution[0], solution[1])
        splits.append(RegularSplit(float(start), incident, reflected, first))
    return splits


def _waves(phase_t: np.ndarray, theta: float, orders: np.ndarray) -> np.ndarray:
    """Columns cos n(wt - th), sin n(wt - th), cos n(wt + th), sin n(wt + th) for each n."""
    columns = []
    for n in orders:
        columns += [
            np.cos(n * (phase_t - theta)),
            np.sin(n * (phase_t - theta)),
            np.cos(n * (phase_t + theta)),
            np.sin(n * (phase_t + theta)),
        ]
    return np.column_stack(columns)


def _rebuilt_heights(coefficients: np.ndarray, orders: np.ndarray) -> tuple[float, float]:
    """Crest-to-trough heights of the incident and of the reflected wave, from their
    harmonics' coefficients, at x_ref."""
    pairs = coefficients.reshape(len(orders), 4)
    if len(orders) == 1:
        a, b, c, d = pairs[0]
        return 2.0 * math.hypot(a, b), 2.0 * math.hypot(c, d)
    phase = np.linspace(0.0, 2.0 * math.pi, 721)
    n = orders[:, None] * phase[None, :]
    incident = pairs[:, 0] @ np.cos(n) + pairs[:, 1] @ np.sin(n)
    reflected = pairs[:, 2] @ np.cos(n) + pairs[:, 3] @ np.sin(n)
    return float(np.ptp(incident)), float(np.ptp(reflected))
