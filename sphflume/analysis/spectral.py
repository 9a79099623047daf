"""Spectral statistics of a gauge record: a Welch spectrum and the sea-state parameters from it.

The spectrum is Welch's average of modified periodograms: segments of a stated length, a Hann
window, half-overlapping, each segment's mean removed, scaled to a one-sided variance density
[m^2/Hz] whose integral is the record's variance. Moments :math:`m_n = \\int f^n S\\,df` over a
stated band give :math:`H_{m0} = 4\\sqrt{m_0}`, :math:`T_{m-1,0} = m_{-1}/m_0` (EurOtop's
period), :math:`T_{m0,1} = m_0/m_1` and :math:`T_{m0,2} = \\sqrt{m_0/m_2}`. The peak period
:math:`T_p` is laboratory practice's :math:`T_{p5}`, the inverse of the mean frequency
weighted by :math:`S^5`: the highest bin of a Welch spectrum moves by a bin or two between
records of one sea (2-4 % at 8 segments), the weighted peak by under 1 %; it reads 0.7 %
under the true peak of a gamma = 3.3 JONSWAP spectrum (3.7 % for Pierson-Moskowitz).
``tp_highest_bin`` is the highest bin's, refined by a parabola through it and its
neighbours.

Reference: P. D. Welch, "The use of fast Fourier transform for the estimation of power
spectra", *IEEE Trans. Audio Electroacoust.* 15(2), 70-73, 1967.
"""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass

import numpy as np

__all__ = [
    "Segments",
    "SpectralStatistics",
    "Spectrum",
    "spectral_statistics",
    "welch_segments",
    "welch_spectrum",
]

DEFAULT_SEGMENTS = 8  # segment length, when not given: the record over (segments + 1) / 2


@dataclass(frozen=True)
class Spectrum:
    """A one-sided variance density ``density`` [m^2/Hz] at ``frequency`` [Hz], with the
    settings that made it."""

    frequency: np.ndarray
    density: np.ndarray
    segment_seconds: float
    segments: int
    window: str = "hann"
    overlap: float = 0.5

    @property
    def resolution(self) -> float:
        """The frequency step [Hz]."""
        return float(self.frequency[1] - self.frequency[0])

    def settings(self) -> dict:
        """What a summary states of how the spectrum was made."""
        return {
            "method": "welch",
            "window": self.window,
            "overlap": self.overlap,
            "segment_s": self.segment_seconds,
            "segments": self.segments,
            "resolution_hz": self.resolution,
        }


@dataclass(frozen=True)
class SpectralStatistics:
    """Sea-state parameters of a spectrum over a band (heights in m, periods in s)."""

    hm0: float
    tp: float
    tp_highest_bin: float
    tm_minus_1_0: float
    tm01: float
    tm02: float
    band_hz: tuple[float, float]

    def as_dict(self) -> dict:
        return {key: (list(v) if isinstance(v, tuple) else v) for key, v in asdict(self).items()}


def _uniform(t: np.ndarray, eta: np.ndarray) -> tuple[np.ndarray, float]:
    """The record on a uniform grid of its median step (gauge series are uniform except where
    a run was resumed or a step landed on an output time); NaNs (a dry gauge) read as the mean."""
    dt = float(np.median(np.diff(t)))
    grid = np.arange(t[0], t[-1] + 0.5 * dt, dt)
    finite = np.isfinite(eta)
    values = np.interp(grid, t[finite], eta[finite])
    return values, dt


@dataclass(frozen=True)
class Segments:
    """Welch's segments of records sampled alike: each segment's windowed Fourier transform,
    ``transforms[segment, record, frequency]``, and the scale that turns an average of their
    squared moduli into a one-sided variance density [m^2/Hz]."""

    frequency: np.ndarray
    transforms: np.ndarray
    scale: np.ndarray
    segment_seconds: float

    def density(self, transforms: np.ndarray) -> np.ndarray:
        """The one-sided density of transforms shaped like one record's, (segment, frequency)."""
        return np.mean(np.abs(transforms) ** 2, axis=0) * self.scale


def welch_segments(
    t: np.ndarray, records: np.ndarray, segment_seconds: float | None = None
) -> Segments:
    """Split ``records`` (records, samples), all sampled at ``t``, into Welch's segments:
    ``segment_seconds`` long (by default 8 half-overlapping segments of the record; as many as
    fit are taken, the end left over is not used), Hann-windowed, each segment's mean removed."""
    t = np.asarray(t, dtype=np.float64)
    records = np.atleast_2d(np.asarray(records, dtype=np.float64))
    values, dt = zip(*(_uniform(t, record) for record in records), strict=True)
    values, dt = np.array(values), dt[0]
    samples = values.shape[1]
    n = (
        int(2 * samples / (DEFAULT_SEGMENTS + 1))
        if segment_seconds is None
        else (int(round(segment_seconds / dt)))
    )
    if n < 8 or n > samples:
        raise ValueError(
            f"a segment of {n} samples does not fit a record of {samples} samples "
            f"(segment_seconds={segment_seconds!r}, dt={dt:.4g} s)"
        )
    window = np.hanning(n + 2)[1:-1]  # a Hann window without its zero end points
    pieces = np.array([values[:, s : s + n] for s in range(0, samples - n + 1, n // 2)])
    pieces = (pieces - pieces.mean(axis=2, keepdims=True)) * window
    scale = np.full(n // 2 + 1, dt / np.sum(window**2))  # sum(density) df is the variance
    scale[1 : (n + 1) // 2] *= 2.0  # one-sided: the negative frequencies' share
    return Segments(np.fft.rfftfreq(n, dt), np.fft.rfft(pieces, axis=2), scale, n * dt)


def welch_spectrum(
    t: np.ndarray, eta: np.ndarray, segment_seconds: float | None = None
) -> Spectrum:
    """Welch's spectrum of ``eta(t)`` (the segments of :func:`welch_segments`)."""
    segments = welch_segments(t, eta, segment_seconds)
    density = segments.density(segments.transforms[:, 0, :])
    count = segments.transforms.shape[0]
    return Spectrum(segments.frequency, density, segments.segment_seconds, count)


PEAK_WEIGHT_POWER = 5


def _weighted_peak_frequency(f: np.ndarray, s: np.ndarray) -> float:
    weight = (s / np.max(s)) ** PEAK_WEIGHT_POWER
    return float(np.sum(f * weight) / np.sum(weight))


def _highest_bin_frequency(f: np.ndarray, s: np.ndarray) -> float:
    k = int(np.argmax(s))
    if 0 < k < s.size - 1:
        left, centre, right = s[k - 1], s[k], s[k + 1]
        curvature = left - 2.0 * centre + right
        if curvature < 0.0:
            return float(f[k] + 0.5 * (left - right) / curvature * (f[1] - f[0]))
    return float(f[k])


def spectral_statistics(
    spectrum: Spectrum, band: tuple[float, float] | None = None
) -> SpectralStatistics:
    """Hm0, Tp, Tm-1,0, Tm0,1 and Tm0,2 of ``spectrum`` over ``band`` [Hz] (default: every
    frequency above zero)."""
    f, s = spectrum.frequency, spectrum.density
    low, high = band if band is not None else (0.0, float(f[-1]))
    inside = (f > low) & (f <= high) & (f > 0.0)
    f, s = f[inside], s[inside]
    df = spectrum.resolution
    m_minus_1, m0 = float(np.sum(s / f) * df), float(np.sum(s) * df)
    m1, m2 = float(np.sum(s * f) * df), float(np.sum(s * f**2) * df)
    if not m0 > 0.0:
        nan = math.nan
        return SpectralStatistics(0.0, nan, nan, nan, nan, nan, (low, high))
    return SpectralStatistics(
        hm0=4.0 * math.sqrt(m0),
        tp=1.0 / _weighted_peak_frequency(f, s),
        tp_highest_bin=1.0 / _highest_bin_frequency(f, s),
        tm_minus_1_0=m_minus_1 / m0,
        tm01=m0 / m1,
        tm02=math.sqrt(m0 / m2),
        band_hz=(low, high),
    )
