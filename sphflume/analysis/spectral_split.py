"""Incident and reflected spectra of an irregular sea from an array of gauges.

At each frequency the gauges' Fourier coefficients are fitted, by least squares, to an
incident wave and a reflected one: at gauge p, :math:`B_p = Z_I e^{-i k x_p} + Z_R e^{i k x_p}`
(positions from the array's first gauge, ``k`` from linear dispersion at the array's depth).
With two gauges the fit is exact (Goda & Suzuki 1976), with three it is Mansard & Funke's
(1980) least squares, with more the same least squares. Each Welch segment
(:func:`sphflume.analysis.spectral.welch_segments`) is split, and the incident and reflected
densities are the averages of their segments' periodograms.

The fit fails where every gauge pair's spacing is near a multiple of half the wavelength
(``sin k dx = 0``: the two waves look alike at both gauges). The frequencies where the fit's
matrix is that ill-conditioned (smallest singular value below ``MIN_CONDITION`` of the
largest) are left out of the statistics and reported; :func:`spacing_warnings` says when an
array is near such a spacing at a sea's peak period, Goda & Suzuki's advice
(0.05 < dx / L < 0.45 for a pair, and away from L / 2 for any).

References
----------
Goda, Y. & Suzuki, Y. (1976). Estimation of incident and reflected waves in random wave
experiments. Proc. 15th Coastal Eng. Conf., ASCE, 828-845.
Mansard, E. P. D. & Funke, E. R. (1980). The measurement of incident and reflected spectra
using a least squares method. Proc. 17th Coastal Eng. Conf., ASCE, 154-172.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from sphflume.analysis.spectral import (
    SpectralStatistics,
    Spectrum,
    spectral_statistics,
    welch_segments,
)
from sphflume.wavemaker.theory import G, wavenumber

__all__ = ["SpectralSplit", "spacing_warnings", "split_spectra"]

MIN_CONDITION = 0.2  # smallest over largest singular value of a frequency's fit, at least
SPACING_MARGIN = 0.05  # in wavelengths: a pair this near a multiple of L / 2 is singular


@dataclass(frozen=True)
class SpectralSplit:
    """The incident and reflected spectra at the array's first gauge and their statistics."""

    incident: Spectrum
    reflected: Spectrum
    usable: np.ndarray  # frequencies where the fit is well conditioned
    band_hz: tuple[float, float]

    def _statistics(self, spectrum: Spectrum) -> SpectralStatistics:
        masked = Spectrum(
            spectrum.frequency,
            np.where(self.usable, spectrum.density, 0.0),
            spectrum.segment_seconds,
            spectrum.segments,
        )
        return spectral_statistics(masked, self.band_hz)

    @property
    def incident_statistics(self) -> SpectralStatistics:
        return self._statistics(self.incident)

    @property
    def reflected_statistics(self) -> SpectralStatistics:
        return self._statistics(self.reflected)

    @property
    def reflection_coefficient(self) -> float:
        """Kr = Hm0,r / Hm0,i over the band's usable frequencies."""
        incident = self.incident_statistics.hm0
        return self.reflected_statistics.hm0 / incident if incident > 0.0 else math.nan

    def summary(self) -> dict:
        incident, reflected = self.incident_statistics, self.reflected_statistics
        inside = (self.incident.frequency > self.band_hz[0]) & (
            self.incident.frequency <= self.band_hz[1]
        )
        return {
            "method": "least squares per frequency (Goda & Suzuki 1976 for two gauges, "
            "Mansard & Funke 1980 for three or more)",
            "incident": incident.as_dict(),
            "reflected": reflected.as_dict(),
            "reflection_coefficient": self.reflection_coefficient,
            "frequencies_left_out": int(np.sum(inside & ~self.usable)),
            "spectrum": self.incident.settings(),
        }


def split_spectra(
    t: np.ndarray,
    eta: np.ndarray,
    x: Sequence[float],
    depth: float,
    segment_seconds: float | None = None,
    band: tuple[float, float] | None = None,
    g: float = G,
) -> SpectralSplit:
    """Split the records ``eta`` (gauges, samples), taken at ``t`` by gauges at ``x`` [m] on
    water ``depth`` [m] deep, into incident and reflected spectra at ``x[0]``; statistics over
    ``band`` [Hz] (default: every frequency above zero)."""
    x = np.asarray(x, dtype=np.float64)
    if x.size < 2 or np.unique(x).size != x.size:
        raise ValueError(f"the split needs two or more gauges at distinct positions, got {x!r}")
    segments = welch_segments(t, eta, segment_seconds)
    f = segments.frequency
    incident = np.zeros((segments.transforms.shape[0], f.size), dtype=complex)
    reflected = np.zeros_like(incident)
    usable = np.zeros(f.size, dtype=bool)
    relative = x - x[0]
    for m in range(1, f.size):
        k = wavenumber(1.0 / f[m], depth, g)
        matrix = np.column_stack([np.exp(-1j * k * relative), np.exp(1j * k * relative)])
        singular = np.linalg.svd(matrix, compute_uv=False)
        usable[m] = singular[-1] >= MIN_CONDITION * singular[0]
        solution, *_ = np.linalg.lstsq(matrix, segments.transforms[:, :, m].T, rcond=None)
        incident[:, m], reflected[:, m] = solution
    low, high = band if band is not None else (0.0, float(f[-1]))
    count = segments.transforms.shape[0]

    def spectrum(transforms: np.ndarray) -> Spectrum:
        return Spectrum(f, segments.density(transforms), segments.segment_seconds, count)

    return SpectralSplit(spectrum(incident), spectrum(reflected), usable, (low, high))


def spacing_warnings(x: Sequence[float], period: float, depth: float, g: float = G) -> list[str]:
    """What is wrong with an array's spacings for a sea of peak ``period`` (empty if nothing):
    a pair within SPACING_MARGIN wavelengths of a multiple of L / 2, and an array whose every
    pair lies outside Goda & Suzuki's 0.05-0.45 L."""
    x = sorted(float(v) for v in x)
    wavelength = 2.0 * math.pi / wavenumber(period, depth, g)
    problems = []
    pairs = [(a, b) for i, a in enumerate(x) for b in x[i + 1 :]]
    for a, b in pairs:
        ratio = (b - a) / wavelength
        nearest = round(2.0 * ratio) / 2.0
        if nearest > 0.0 and abs(ratio - nearest) < SPACING_MARGIN:
            problems.append(
                f"gauges at x = {a:g} and {b:g} m are {ratio:.2f} L apart, near {nearest:g} L "
                f"(L = {wavelength:.3g} m at T = {period:g} s), where the split is singular"
            )
    if not any(0.05 < (b - a) / wavelength < 0.45 for a, b in pairs):
        problems.append(
            f"no pair of gauges is 0.05-0.45 L apart (L = {wavelength:.3g} m at T = {period:g} "
            "s): the split is ill-conditioned at the peak"
        )
    return problems
