"""Irregular seas: the JONSWAP spectrum, its components, and the piston motion that makes them.

A sea state is a sum of linear components, equally spaced in frequency over a stated range,
each with the amplitude its share of the spectrum gives and a phase drawn from a seed. The
piston makes each component with Biesel's first-order transfer at its own frequency, so the
wave in front of it is the target sea to first order.

Conventions as in :mod:`sphflume.wavemaker`: ``t`` in seconds, displacement positive towards
the flume; frequencies ``f`` in Hz (the spectrum's own unit, ``S(f)`` in m^2/Hz).

References
----------
.. [1] K. Hasselmann et al., "Measurements of wind-wave growth and swell decay during the
   Joint North Sea Wave Project (JONSWAP)", *Dt. Hydrogr. Z.* A8(12), 1973 (the spectrum's
   shape; sigma 0.07 below the peak and 0.09 above).
.. [2] Y. Goda, *Random Seas and Design of Maritime Structures*, 3rd ed., World Scientific,
   2010, ch. 2 (the spectrum scaled to a given Hm0 and Tp; random-phase synthesis).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from functools import cached_property

import numpy as np
from numpy.typing import ArrayLike, NDArray

from sphflume.wavemaker.motions import scalar_ramp
from sphflume.wavemaker.theory import G, like_z, piston_height_to_stroke, wavenumber

__all__ = [
    "SeaComponents",
    "SpectrumPistonMotion",
    "components_for",
    "jonswap",
    "random_phases",
    "read_signal",
    "sea_components",
    "series_components",
]

_SIGMA_BELOW, _SIGMA_ABOVE = 0.07, 0.09
_QUADRATURE_POINTS = 40_001
_QUADRATURE_RANGE = (0.2, 40.0)  # times fp: the shape is below 1e-100 under 0.2 fp
_EXCURSION_SAMPLES_PER_PERIOD = 160  # 1 - cos(pi/160): 0.02 % at fp, 0.2 % at 3 fp
DEFAULT_COMPONENTS = (200, 2000)  # the fewest and the most when the count is not given


def _jonswap_shape(f: NDArray[np.float64], fp: float, gamma: float) -> NDArray[np.float64]:
    """The spectrum's shape, unscaled: f^-5 exp(-5/4 (fp/f)^4) gamma^r."""
    f = np.asarray(f, dtype=np.float64)
    shape = np.zeros_like(f)
    positive = f > 0.0
    fs = f[positive]
    sigma = np.where(fs <= fp, _SIGMA_BELOW, _SIGMA_ABOVE)
    r = np.exp(-((fs - fp) ** 2) / (2.0 * sigma**2 * fp**2))
    shape[positive] = fs**-5 * np.exp(-1.25 * (fp / fs) ** 4) * gamma**r
    return shape


def _shape_integral(fp: float, gamma: float) -> float:
    """The shape's integral over f > 0: a fine quadrature and the tail's f^-5 in closed form."""
    low, high = (fp * s for s in _QUADRATURE_RANGE)
    f = np.linspace(low, high, _QUADRATURE_POINTS)
    shape = _jonswap_shape(f, fp, gamma)
    return float(0.5 * np.sum((shape[1:] + shape[:-1]) * np.diff(f))) + high**-4 / 4.0


def jonswap(f: ArrayLike, hm0: float, tp: float, gamma: float = 3.3) -> NDArray[np.float64]:
    r"""JONSWAP variance density :math:`S(f)` [m^2/Hz], scaled so that :math:`4\sqrt{m_0} = H_{m0}`.

    .. math:: S(f) = \beta\, f^{-5} \exp\!\left[-\tfrac54 (f_p/f)^4\right]
              \gamma^{\exp[-(f - f_p)^2 / (2\sigma^2 f_p^2)]},

    :math:`f_p = 1/T_p`, :math:`\sigma` = 0.07 for :math:`f \le f_p` and 0.09 above ([1]_);
    :math:`\beta` makes :math:`m_0 = \int_0^\infty S\,df = H_{m0}^2/16` exactly (by
    quadrature, not Goda's fitted approximation of it, [2]_). ``gamma = 1`` is the
    Pierson-Moskowitz spectrum.

    Parameters
    ----------
    f : array_like
        Frequencies [Hz]; ``S`` is 0 where ``f <= 0``.
    hm0 : float
        Spectral significant wave height :math:`H_{m0}` [m], > 0.
    tp : float
        Peak period :math:`T_p` [s], > 0.
    gamma : float, optional
        Peak enhancement factor, >= 1 (3.3, the mean JONSWAP value, by default).
    """
    if not (hm0 > 0.0 and tp > 0.0):
        raise ValueError(f"hm0 and tp must be > 0, got {hm0!r} and {tp!r}")
    if not gamma >= 1.0:
        raise ValueError(f"gamma must be >= 1, got {gamma!r}")
    fp = 1.0 / tp
    beta = hm0**2 / 16.0 / _shape_integral(fp, gamma)
    return beta * _jonswap_shape(np.asarray(f, dtype=np.float64), fp, gamma)


def random_phases(count: int, seed: int) -> NDArray[np.float64]:
    """``count`` phases in [0, 2 pi) from ``seed``, the same on any machine and numpy version.

    They come from the raw 64-bit stream of numpy's PCG64, which numpy keeps fixed for a given
    seed (its distributions may change between versions; the bit stream does not), the top 53
    bits of each word as a fraction of a turn.
    """
    if count < 1:
        raise ValueError(f"count must be >= 1, got {count!r}")
    if seed < 0:
        raise ValueError(f"seed must be >= 0, got {seed!r}")
    words = np.random.PCG64(seed).random_raw(count)
    return (words >> np.uint64(11)).astype(np.float64) * (2.0 * math.pi / 2.0**53)


@dataclass(frozen=True)
class SeaComponents:
    """Linear components of a sea: ``eta(t) = sum a cos(omega t + phase)`` at the paddle face.

    ``frequency`` [Hz], ``amplitude`` [m], ``phase`` [rad]; ``spacing`` is the frequency step
    [Hz], so the series repeats after ``1 / spacing`` seconds.
    """

    frequency: NDArray[np.float64]
    amplitude: NDArray[np.float64]
    phase: NDArray[np.float64]
    spacing: float

    @property
    def omega(self) -> NDArray[np.float64]:
        return 2.0 * math.pi * self.frequency

    @property
    def repeat_time(self) -> float:
        """The time after which the sum repeats itself [s]."""
        return 1.0 / self.spacing

    def elevation(self, t: ArrayLike) -> NDArray[np.float64]:
        """The sum at times ``t`` (no ramp)."""
        t = np.asarray(t, dtype=np.float64)
        angles = np.multiply.outer(t, self.omega) + self.phase
        return np.cos(angles) @ self.amplitude


def sea_components(
    hm0: float,
    tp: float,
    gamma: float,
    frequency_range: tuple[float, float],
    count: int,
    seed: int,
) -> SeaComponents:
    r"""The components of a JONSWAP sea: ``count`` frequencies, multiples of the spacing
    :math:`\Delta f` = (high - low) :math:`f_p` / ``count``, from the first at or above low
    :math:`f_p` (``frequency_range`` in multiples of :math:`f_p`), amplitudes
    :math:`a_i = \sqrt{2 S(f_i)\,\Delta f}` (the deterministic-amplitude, random-phase
    synthesis of [2]_), phases from :func:`random_phases`.

    The energy outside the range is not made: the components' :math:`H_{m0}` is
    :math:`4\sqrt{\sum a_i^2/2}`, a little under the target's (0.5-3 f_p keeps 99 % of
    the variance of a gamma = 3.3 spectrum).
    """
    low, high = frequency_range
    if not 0.0 < low < 1.0 < high:
        raise ValueError(f"frequency_range must have 0 < low < 1 < high, got {frequency_range!r}")
    fp = 1.0 / tp
    spacing = (high - low) * fp / count
    # on the multiples of the spacing, so that the sum repeats exactly after 1 / spacing
    frequency = spacing * (math.ceil(low * fp / spacing - 1e-9) + np.arange(count))
    amplitude = np.sqrt(2.0 * jonswap(frequency, hm0, tp, gamma) * spacing)
    return SeaComponents(frequency, amplitude, random_phases(count, seed), spacing)


def components_for(duration: float, tp: float, frequency_range: tuple[float, float]) -> int:
    """The components a run of ``duration`` seconds needs for its sea not to repeat within
    it (the series repeats after count / bandwidth seconds), within DEFAULT_COMPONENTS."""
    low, high = frequency_range
    needed = math.ceil(duration * (high - low) / tp)
    return min(max(needed, DEFAULT_COMPONENTS[0]), DEFAULT_COMPONENTS[1])


MIN_SIGNAL_SAMPLES = 16
UNIFORM_STEP_RTOL = 1e-6


def read_signal(path: str) -> tuple[np.ndarray, np.ndarray]:
    """The (t, value) columns of a laboratory's signal file: a CSV file with a header line and
    the time (s) and the signal (m) as its first two columns, uniformly sampled. Raises
    ValueError saying what is wrong."""
    try:
        data = np.loadtxt(path, delimiter=",", skiprows=1, ndmin=2)
    except OSError as error:
        raise ValueError(f"cannot read it ({error.strerror or error})") from None
    except ValueError as error:
        raise ValueError(f"not a CSV file of numbers under a header line ({error})") from None
    if data.shape[1] < 2 or data.shape[0] < MIN_SIGNAL_SAMPLES:
        raise ValueError(
            f"it needs two columns (t, signal) and {MIN_SIGNAL_SAMPLES} rows or more, "
            f"it has {data.shape[1]} and {data.shape[0]}"
        )
    t, value = data[:, 0], data[:, 1]
    steps = np.diff(t)
    if not np.all(np.isfinite(data[:, :2])) or not np.all(steps > 0.0):
        raise ValueError("its times must be finite and increasing, its values finite")
    if np.ptp(steps) > UNIFORM_STEP_RTOL * np.mean(steps) + 1e-12:
        raise ValueError(
            f"it must be uniformly sampled (steps from {steps.min():.6g} to {steps.max():.6g} s)"
        )
    return t, value


def series_components(
    t: np.ndarray,
    value: np.ndarray,
    signal: str,
    depth: float,
    band: tuple[float, float],
    g: float = G,
) -> SeaComponents:
    r"""The components of a sampled signal, by its discrete Fourier transform (the record
    taken as one period, so the sea repeats after it), within ``band`` [Hz]: of the target
    elevation at the paddle (``signal = "elevation"``), or of the paddle's displacement
    (``"displacement"``), whose components :math:`b\cos(\omega t + \psi)` make the waves
    :math:`m b \cos(\omega t + \psi + \pi/2)` by Biesel's transfer ``m``."""
    n = t.size
    dt = float(np.mean(np.diff(t)))
    coefficients = np.fft.rfft(value - value.mean()) * (2.0 / n)
    frequency = np.fft.rfftfreq(n, dt)
    keep = (frequency >= band[0]) & (frequency <= band[1]) & (frequency < 0.5 / dt)
    frequency, coefficients = frequency[keep], coefficients[keep]
    # the series starts at t[0]: a component's phase is at t = 0 of the run
    phase = np.angle(coefficients) - 2.0 * math.pi * frequency * t[0]
    amplitude = np.abs(coefficients)
    if signal == "displacement":
        transfer = np.array(
            [piston_height_to_stroke(wavenumber(1.0 / f, depth, g), depth) for f in frequency]
        )
        amplitude, phase = amplitude * transfer, phase + 0.5 * math.pi
    elif signal != "elevation":
        raise ValueError(f"signal must be 'elevation' or 'displacement', got {signal!r}")
    return SeaComponents(frequency, amplitude, phase, 1.0 / (n * dt))


@dataclass(frozen=True)
class SpectrumPistonMotion:
    r"""A piston that makes a sea of linear components:
    :math:`x_p(t) = r(t) \sum_i (a_i / m_i) \sin(\omega_i t + \phi_i)`, with
    :math:`m_i = H/S` Biesel's transfer (:func:`sphflume.wavemaker.theory.piston_height_to_stroke`)
    at :math:`\omega_i`, so each component's wave at the paddle is
    :math:`r\,a_i \cos(\omega_i t + \phi_i)`. ``r`` is the start ramp.

    Parameters
    ----------
    components : SeaComponents
        The target sea at the paddle.
    depth : float
        Still-water depth at the paddle [m].
    ramp_time : float
        Duration of the start ramp [s].
    period : float
        The sea's peak period [s]: the period an absorber tunes its filters to.
    g : float, optional
        Gravitational acceleration [m/s^2].
    """

    components: SeaComponents
    depth: float
    ramp_time: float
    period: float
    g: float = G

    def __post_init__(self) -> None:
        omega = self.components.omega
        k = np.array([wavenumber(2 * math.pi / w, self.depth, self.g) for w in omega])
        transfer = np.array([piston_height_to_stroke(kj, self.depth) for kj in k])
        object.__setattr__(self, "_stroke_amplitude", self.components.amplitude / transfer)
        object.__setattr__(self, "_wavenumber", k)
        peak_celerity = 2 * math.pi / self.period / wavenumber(self.period, self.depth, self.g)
        object.__setattr__(self, "_peak_celerity", peak_celerity)

    def _sums(self, t: float) -> tuple[float, float, float]:
        """sum (a/m) sin, sum (a/m) omega cos and sum a cos at ``t``, without the ramp; the
        last time's kept, as a step asks for displacement, velocity and elevation at one t."""
        last = self.__dict__.get("_last_sums")
        if last is not None and last[0] == t:
            return last[1]
        sums = self._evaluate(t)
        self.__dict__["_last_sums"] = (t, sums)
        return sums

    def _evaluate(self, t: float) -> tuple[float, float, float]:
        angles = self.components.omega * t + self.components.phase
        sin, cos = np.sin(angles), np.cos(angles)
        amplitude = self._stroke_amplitude
        return (
            float(sin @ amplitude),
            float(cos @ (amplitude * self.components.omega)),
            float(cos @ self.components.amplitude),
        )

    def displacement(self, t: float, z: ArrayLike) -> NDArray[np.float64] | float:
        r, _ = scalar_ramp(t, self.ramp_time)
        return like_z(np.float64(r * self._sums(t)[0]), z)

    def velocity(self, t: float, z: ArrayLike) -> NDArray[np.float64] | float:
        r, r_dot = scalar_ramp(t, self.ramp_time)
        value, rate, _ = self._sums(t)
        return like_z(np.float64(r_dot * value + r * rate), z)

    @cached_property
    def excursion(self) -> float:
        """The largest displacement from rest [m]: the largest of the unramped sum over one
        repeat of the series (the ramp only scales it down), sampled at least 160 times a
        peak period by an inverse FFT (the frequencies are multiples of the spacing)."""
        c = self.components
        k = np.rint(c.frequency / c.spacing).astype(np.int64)
        samples = max(
            int(
                2
                ** math.ceil(math.log2(_EXCURSION_SAMPLES_PER_PERIOD * c.repeat_time / self.period))
            ),
            int(2 * k.max() + 2),
        )
        spectrum = np.zeros(samples, dtype=complex)
        np.add.at(spectrum, k, self._stroke_amplitude * np.exp(1j * c.phase))
        return float(np.max(np.abs(np.fft.ifft(spectrum).imag * samples)))

    def elevation(self, t: float, gain: float) -> float:
        """The target sea at the paddle (each component's own transfer: ``gain`` is not used)."""
        r, _ = scalar_ramp(t, self.ramp_time)
        return r * self._sums(t)[2]

    def elevation_ahead(self, t: float, distance: float) -> float:
        """The target sea ``distance`` [m] in front of the paddle: each component ``k_i
        distance`` behind its phase at the face (linear theory, every component at its own
        speed), the ramp that of the peak period's wave ``distance / c_p`` earlier. An
        absorber's gauge compares its reading with this: against one delay for all (the
        peak's celerity) it read the short components, which travel slower, as waves to
        absorb, and its correction drove them harder than their target."""
        c = self.components
        r, _ = scalar_ramp(t - distance / self._peak_celerity, self.ramp_time)
        angles = c.omega * t + c.phase - self._wavenumber * distance
        return r * float(np.cos(angles) @ c.amplitude)
