"""Wavemaker: linear wave theory for the paddle and the paddle's prescribed motion laws.

The paddle's motion law is a scalar function of time (times a shape in the vertical for the
flexible piston), evaluated once per integrator stage, so this module is plain Python/NumPy.

Conventions: ``z`` is the height above the (flat) bed at the paddle, ``depth`` the still-water
depth ``d`` there, ``t`` the simulation time in seconds and ``x`` the paddle displacement,
positive towards the flume (in the direction of wave propagation).

References
----------
.. [1] R. G. Dean and R. A. Dalrymple, *Water Wave Mechanics for Engineers and Scientists*,
   World Scientific, 1991: ch. 3 (dispersion relation, orbital motion) and ch. 6 (wavemakers).
.. [2] F. Biesel and F. Suquet, "Les appareils générateurs de houle en laboratoire",
   *La Houille Blanche* 6, 1951 (wavemaker transfer functions).
.. [3] J. D. Fenton and W. D. McKee, "On calculating the lengths of water waves",
   *Coastal Engineering* 14(6), 499-513, 1990 (explicit approximation of the wavenumber).
.. [4] M. Gómez-Gesteira et al., *SPHysics user guide* (flexible-piston wavemaker), 2010.
.. [5] O. S. Madsen, "On the generation of long waves", *Journal of Geophysical Research*
   76(36), 8672-8683, 1971 (second-order piston motion), as quoted by C. Altomare et al.,
   "Long-crested wave generation and absorption for SPH-based DualSPHysics model", *Coastal
   Engineering* 127, 37-54, 2017, eq. 8.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Protocol

import numpy as np
from numpy.typing import ArrayLike, NDArray

__all__ = [
    "AbsorbingPiston",
    "FlexiblePistonMotion",
    "NoMotion",
    "PaddleMotion",
    "PistonMotion",
    "SecondOrderPistonMotion",
    "bound_second_harmonic",
    "flexible_displacement_amplitude",
    "flexible_displacement_profile",
    "group_velocity",
    "make_motion",
    "piston_height_to_stroke",
    "ramp",
    "ramp_rate",
    "second_order_displacement",
    "stroke_for_wave_height",
    "wavelength",
    "wavenumber",
]

G = 9.81
"""Default gravitational acceleration [m/s^2]."""

_NEWTON_RTOL = 1e-12
_NEWTON_MAX_ITER = 50

MOTION_KINDS = ("piston", "flexible_piston", "none")
"""Kinds accepted by :func:`make_motion`."""


# --------------------------------------------------------------------------------------------
# input checks
# --------------------------------------------------------------------------------------------
def _require_positive(name: str, value: float) -> float:
    """Return ``value`` as a float, raising ``ValueError`` unless it is finite and > 0."""
    value = float(value)
    if not (math.isfinite(value) and value > 0.0):
        raise ValueError(f"{name} must be a finite positive number, got {value!r}")
    return value


def _require_non_negative(name: str, value: float) -> float:
    """Return ``value`` as a float, raising ``ValueError`` unless it is finite and >= 0."""
    value = float(value)
    if not (math.isfinite(value) and value >= 0.0):
        raise ValueError(f"{name} must be a finite non-negative number, got {value!r}")
    return value


def _like_z(values: NDArray[np.float64], z: ArrayLike) -> NDArray[np.float64] | float:
    """Return ``values`` as a float when ``z`` is a scalar, else as an array of ``z``'s shape."""
    if np.ndim(z) == 0:
        return float(values)
    return np.broadcast_to(values, np.shape(z)).astype(np.float64)


# --------------------------------------------------------------------------------------------
# linear wave theory
# --------------------------------------------------------------------------------------------
def wavenumber(period: float, depth: float, g: float = G) -> float:
    r"""Wavenumber of a linear wave from the dispersion relation.

    Solves

    .. math:: \omega^2 = g k \tanh(k d), \qquad \omega = 2\pi / T

    ([1]_, ch. 3) by Newton's method on the dimensionless form
    :math:`y \tanh y = \omega^2 d / g` with :math:`y = k d`, started from the explicit
    approximation of Fenton & McKee [3]_,
    :math:`k_0 = (\omega^2/g) / \tanh\big((\omega^2 d/g)^{3/4}\big)^{2/3}`,
    which is within 1.7 % everywhere, so a few iterations reach the tolerance.

    Parameters
    ----------
    period : float
        Wave period ``T`` [s], > 0.
    depth : float
        Still-water depth ``d`` [m], > 0.
    g : float, optional
        Gravitational acceleration [m/s^2], > 0.

    Returns
    -------
    float
        Wavenumber ``k`` [rad/m], converged to a relative step of 1e-12.

    Raises
    ------
    ValueError
        If any input is not finite and positive.
    """
    period = _require_positive("period", period)
    depth = _require_positive("depth", depth)
    g = _require_positive("g", g)
    omega = 2.0 * math.pi / period
    x = omega * omega * depth / g
    y = x / math.tanh(x**0.75) ** (2.0 / 3.0)
    for _ in range(_NEWTON_MAX_ITER):
        t = math.tanh(y)
        # d/dy (y tanh y) written with 1 - tanh^2 rather than sech^2 so deep water cannot overflow
        step = (y * t - x) / (t + y * (1.0 - t * t))
        y -= step
        if abs(step) <= _NEWTON_RTOL * y:
            return y / depth
    raise RuntimeError(f"dispersion relation did not converge for T={period}, d={depth}")


def wavelength(period: float, depth: float, g: float = G) -> float:
    r"""Wavelength :math:`L = 2\pi / k` of a linear wave, ``k`` from :func:`wavenumber`.

    Parameters
    ----------
    period : float
        Wave period ``T`` [s], > 0.
    depth : float
        Still-water depth ``d`` [m], > 0.
    g : float, optional
        Gravitational acceleration [m/s^2], > 0.

    Returns
    -------
    float
        Wavelength ``L`` [m].
    """
    return 2.0 * math.pi / wavenumber(period, depth, g)


def group_velocity(period: float, depth: float, g: float = G) -> float:
    r"""Group velocity :math:`c_g = \tfrac12 (1 + 2kd / \sinh 2kd)\, \omega / k` of a linear
    wave [m/s], ``k`` from :func:`wavenumber`: the speed a wave's front and energy travel."""
    k = wavenumber(period, depth, g)
    kd = k * depth
    return 0.5 * (1.0 + 2.0 * kd / math.sinh(2.0 * kd)) * (2.0 * math.pi / period) / k


def piston_height_to_stroke(k: float, depth: float) -> float:
    r"""Biesel transfer function of a piston wavemaker, wave height over full stroke.

    .. math:: \frac{H}{S} = \frac{2 (\cosh 2kd - 1)}{\sinh 2kd + 2kd}

    ([1]_, ch. 6; [2]_). It tends to :math:`kd` in shallow water and to 2 in deep water.
    Evaluated as :math:`2\tanh(kd) / (1 + 2kd/\sinh 2kd)` (using
    :math:`\cosh 2y - 1 = 2\sinh^2 y`, :math:`\sinh 2y = 2\sinh y\cosh y`) with
    :math:`2y/\sinh 2y = 4y e^{-2y} / (1 - e^{-4y})`, so that large ``kd`` cannot overflow and
    small ``kd`` keeps its precision.

    Parameters
    ----------
    k : float
        Wavenumber [rad/m], > 0.
    depth : float
        Still-water depth ``d`` at the paddle [m], > 0.

    Returns
    -------
    float
        ``H / S`` (dimensionless), ``S`` the full stroke (twice the displacement amplitude).
    """
    y = _require_positive("k", k) * _require_positive("depth", depth)
    two_y_over_sinh_2y = 4.0 * y * math.exp(-2.0 * y) / -math.expm1(-4.0 * y)
    return 2.0 * math.tanh(y) / (1.0 + two_y_over_sinh_2y)


def stroke_for_wave_height(wave_height: float, period: float, depth: float, g: float = G) -> float:
    r"""Full piston stroke ``S`` that generates a linear wave of height ``H``.

    :math:`S = H / (H/S)`, with ``H/S`` from :func:`piston_height_to_stroke` and ``k`` from
    :func:`wavenumber` ([1]_, ch. 6). The paddle displacement amplitude is ``S / 2``.

    Parameters
    ----------
    wave_height : float
        Target wave height ``H`` [m], > 0.
    period : float
        Wave period ``T`` [s], > 0.
    depth : float
        Still-water depth ``d`` at the paddle [m], > 0.
    g : float, optional
        Gravitational acceleration [m/s^2], > 0.

    Returns
    -------
    float
        Full stroke ``S`` [m].
    """
    wave_height = _require_positive("wave_height", wave_height)
    k = wavenumber(period, depth, g)
    return wave_height / piston_height_to_stroke(k, depth)


def second_order_displacement(wave_height: float, k: float, depth: float) -> float:
    r"""Amplitude of Madsen's (1971) second-harmonic piston displacement [5]_.

    A piston moving as :math:`(S/2)\sin\theta` (:math:`\theta = \omega t + \phi`) makes the
    first-order wave and, at second order, a free wave of frequency :math:`2\omega` that
    travels slower than the wave and beats with its bound (Stokes) harmonic along the flume.
    Adding

    .. math:: X_2 = \frac{H^2}{32 d}\left(\frac{3\cosh kd}{\sinh^3 kd}
              - \frac{2}{m_1}\right)\sin 2\theta, \qquad m_1 = H/S \text{ (Biesel)},

    to the motion cancels that free wave. The first term supplies the bound harmonic's mass
    flux at the paddle, the second cancels the free wave the first-order motion's own
    non-linearity (the moving boundary and the free surface at it) makes. In shallow water
    (:math:`kd \to 0`) the bracket tends to :math:`3/(kd)^3`: the displacement of the
    bound harmonic's flux alone. Valid where second-order Stokes theory is (Ursell number
    :math:`H L^2/d^3` below about :math:`8\pi^2/3`).

    Parameters
    ----------
    wave_height : float
        Target wave height ``H`` [m], >= 0.
    k : float
        Wavenumber [rad/m], > 0.
    depth : float
        Still-water depth ``d`` at the paddle [m], > 0.

    Returns
    -------
    float
        The amplitude of :math:`X_2` [m], the factor of :math:`\sin 2\theta`.
    """
    wave_height = _require_non_negative("wave_height", wave_height)
    kd = _require_positive("k", k) * _require_positive("depth", depth)
    bracket = 3.0 * math.cosh(kd) / math.sinh(kd) ** 3 - 2.0 / piston_height_to_stroke(k, depth)
    return wave_height**2 / (32.0 * depth) * bracket


def bound_second_harmonic(wave_height: float, k: float, depth: float) -> float:
    r"""Amplitude of the bound (Stokes) second harmonic of a regular wave ([1]_, ch. 11):

    .. math:: \eta_2 = \frac{H^2 k}{16} \frac{\cosh kd\,(2 + \cosh 2kd)}{\sinh^3 kd}
              \cos 2(kx - \omega t),

    for the first-order wave :math:`(H/2)\cos(kx - \omega t)`: it sharpens the crests and
    travels with the wave, at wavenumber :math:`2k`.

    Parameters
    ----------
    wave_height : float
        Wave height ``H`` [m], >= 0.
    k : float
        Wavenumber [rad/m], > 0.
    depth : float
        Still-water depth ``d`` [m], > 0.

    Returns
    -------
    float
        The amplitude of :math:`\eta_2` [m].
    """
    wave_height = _require_non_negative("wave_height", wave_height)
    kd = _require_positive("k", k) * _require_positive("depth", depth)
    shape = math.cosh(kd) * (2.0 + math.cosh(2.0 * kd)) / math.sinh(kd) ** 3
    return wave_height**2 * k / 16.0 * shape


def flexible_displacement_profile(
    z: ArrayLike, k: float, depth: float
) -> NDArray[np.float64] | float:
    r"""Vertical shape of the flexible-piston displacement, :math:`\cosh(kz) / \sinh(kd)`.

    Derivation (linear theory, [1]_ ch. 3, ``z`` from the bed): the progressive wave
    :math:`\eta = (H/2)\cos(kx - \omega t)` has the horizontal velocity

    .. math:: u = \frac{H}{2} \frac{g k}{\omega} \frac{\cosh kz}{\cosh kd} \cos(kx - \omega t)
              = \frac{H}{2} \omega \frac{\cosh kz}{\sinh kd} \cos(kx - \omega t),

    using :math:`gk/\omega = \omega / \tanh kd` from the dispersion relation. Integrating in
    time, the horizontal excursion of a particle has the amplitude

    .. math:: \xi(z) = \frac{H}{2} \frac{\cosh kz}{\sinh kd}.

    A paddle whose points move with exactly this excursion reproduces the wave's own velocity
    on ``x = 0``, so it radiates the progressive wave of height ``H`` and no evanescent modes
    (the "flexible piston" of SPHysics [4]_). This function returns the shape factor
    :math:`\xi(z) / (H/2)`; see :func:`flexible_displacement_amplitude` for ``xi`` itself.

    Heights are clipped to ``[0, d]``: paddle particles above the still-water level use the value
    at the still-water level (linear theory says nothing above it) and any particles at or
    below the bed (e.g. boundary layers of the paddle) use the bed value.

    Parameters
    ----------
    z : array_like
        Heights above the bed [m].
    k : float
        Wavenumber [rad/m], > 0.
    depth : float
        Still-water depth ``d`` [m], > 0.

    Returns
    -------
    ndarray or float
        :math:`\cosh(k z_c)/\sinh(kd)`, :math:`z_c = \min(\max(z, 0), d)`, shaped like ``z``.
        Tends to the uniform :math:`1/(kd)` in shallow water.
    """
    k = _require_positive("k", k)
    depth = _require_positive("depth", depth)
    kz = k * np.clip(np.asarray(z, dtype=np.float64), 0.0, depth)
    kd = k * depth
    # cosh(kz)/sinh(kd) in exponentials of non-positive arguments: no overflow in deep water
    shape = (np.exp(kz - kd) + np.exp(-kz - kd)) / -np.expm1(-2.0 * kd)
    return _like_z(shape, z)


def flexible_displacement_amplitude(
    z: ArrayLike, wave_height: float, k: float, depth: float
) -> NDArray[np.float64] | float:
    r"""Flexible-piston displacement amplitude :math:`\xi(z) = (H/2)\cosh(kz)/\sinh(kd)`.

    See :func:`flexible_displacement_profile` for the derivation ([1]_ ch. 3) and the clipping
    of ``z`` to ``[0, d]``.

    Parameters
    ----------
    z : array_like
        Heights above the bed [m].
    wave_height : float
        Target wave height ``H`` [m], >= 0.
    k : float
        Wavenumber [rad/m], > 0.
    depth : float
        Still-water depth ``d`` [m], > 0.

    Returns
    -------
    ndarray or float
        Displacement amplitude [m], shaped like ``z``.
    """
    wave_height = _require_non_negative("wave_height", wave_height)
    shape = flexible_displacement_profile(z, k, depth)
    return 0.5 * wave_height * shape


# --------------------------------------------------------------------------------------------
# start ramp
# --------------------------------------------------------------------------------------------
def _ramp_fraction(t: ArrayLike, ramp_time: float) -> NDArray[np.float64]:
    """Fraction ``s = t / ramp_time`` of the ramp done, clipped to [0, 1] (step at 0 if no ramp)."""
    t = np.asarray(t, dtype=np.float64)
    if ramp_time == 0.0:
        return (t >= 0.0).astype(np.float64)
    return np.clip(t / ramp_time, 0.0, 1.0)


def ramp(t: ArrayLike, ramp_time: float) -> NDArray[np.float64] | float:
    r"""Smooth start ramp, 0 at ``t <= 0`` rising to 1 at ``t >= ramp_time``.

    Quintic "smoothstep", with :math:`s = t / T_r` clipped to [0, 1]:

    .. math:: r(s) = 10 s^3 - 15 s^4 + 6 s^5,

    the lowest-order polynomial with zero first *and* second derivatives at both ends. Chosen
    over the cosine ramp :math:`(1 - \cos \pi s)/2` because the paddle acceleration
    :math:`\ddot r\,x + 2\dot r\,\dot x + r\,\ddot x` then stays continuous at ``t = ramp_time``
    too: in weakly-compressible SPH a jump in wall acceleration is a pressure impulse that
    sends a spurious acoustic wave down the flume.

    Parameters
    ----------
    t : array_like
        Time [s].
    ramp_time : float
        Ramp duration ``T_r`` [s], >= 0; 0 means no ramp (a step to 1 at ``t = 0``).

    Returns
    -------
    ndarray or float
        Ramp factor in [0, 1], a float for scalar ``t``.
    """
    ramp_time = _require_non_negative("ramp_time", ramp_time)
    value = _smoothstep(_ramp_fraction(t, ramp_time))
    return float(value) if value.ndim == 0 else value


def ramp_rate(t: ArrayLike, ramp_time: float) -> NDArray[np.float64] | float:
    r"""Time derivative of :func:`ramp`, :math:`\dot r = 30 s^2 (1 - s)^2 / T_r`.

    Parameters
    ----------
    t : array_like
        Time [s].
    ramp_time : float
        Ramp duration ``T_r`` [s], >= 0; 0 gives a zero rate (the step at 0 is not resolved).

    Returns
    -------
    ndarray or float
        :math:`dr/dt` [1/s], zero outside ``(0, ramp_time)``, a float for scalar ``t``.
    """
    ramp_time = _require_non_negative("ramp_time", ramp_time)
    rate = _smoothstep_rate(_ramp_fraction(t, ramp_time), ramp_time)
    return float(rate) if rate.ndim == 0 else rate


def _smoothstep(s):
    """r(s) = 10 s^3 - 15 s^4 + 6 s^5 of a float or an array (the ramp's one formula)."""
    return s**3 * (10.0 + s * (-15.0 + 6.0 * s))


def _smoothstep_rate(s, ramp_time: float):
    """dr/dt = 30 s^2 (1 - s)^2 / T_r; zero for T_r = 0 (a step has no resolved rate, and the
    guard avoids 0/0)."""
    scale = 0.0 if ramp_time == 0.0 else 30.0 / ramp_time
    return scale * s**2 * (1.0 - s) ** 2


# --------------------------------------------------------------------------------------------
# motion laws
# --------------------------------------------------------------------------------------------
class PaddleMotion(Protocol):
    """What the integrator needs from a paddle: displacement and velocity at time ``t``."""

    def displacement(self, t: float, z: ArrayLike) -> NDArray[np.float64] | float:
        """Horizontal displacement [m] of paddle points at heights ``z`` above the bed."""
        ...

    def velocity(self, t: float, z: ArrayLike) -> NDArray[np.float64] | float:
        """Horizontal velocity [m/s], the exact time derivative of :meth:`displacement`."""
        ...


@dataclass(frozen=True)
class NoMotion:
    """A stationary paddle: displacement and velocity are zero everywhere."""

    def displacement(self, t: float, z: ArrayLike) -> NDArray[np.float64] | float:
        """Zero displacement [m], shaped like ``z``."""
        return _like_z(np.float64(0.0), z)

    def velocity(self, t: float, z: ArrayLike) -> NDArray[np.float64] | float:
        """Zero velocity [m/s], shaped like ``z``."""
        return _like_z(np.float64(0.0), z)


def _scalar_ramp(t: float, ramp_time: float) -> tuple[float, float]:
    """:func:`ramp` and :func:`ramp_rate` at one time, in plain floats (the same operations): the
    paddle is placed twice a step, where numpy's set-up for a scalar would cost more than the
    arithmetic."""
    if ramp_time == 0.0:
        return (1.0 if t >= 0.0 else 0.0), 0.0
    s = min(max(t / ramp_time, 0.0), 1.0)
    return _smoothstep(s), _smoothstep_rate(s, ramp_time)


def _ramped_sine(t: float, omega: float, phase: float, ramp_time: float) -> tuple[float, float]:
    r"""Return :math:`f = r(t)\sin(\omega t + \phi)` and :math:`\dot f`, product rule exactly."""
    r, r_dot = _scalar_ramp(t, ramp_time)
    angle = omega * t + phase
    value = r * math.sin(angle)
    rate = r_dot * math.sin(angle) + r * omega * math.cos(angle)
    return value, rate


def _ramped_train(
    t: float, omega: float, phase: float, ramp_time: float, stop_time: float
) -> tuple[float, float]:
    r"""Like :func:`_ramped_sine` for a train that ends: the envelope ramps up over the first
    ``ramp_time`` and down over the last, reaching zero at ``stop_time``."""
    up, up_rate = _scalar_ramp(t, ramp_time)
    down, down_rate = _scalar_ramp(t - stop_time + ramp_time, ramp_time)
    envelope = up * (1.0 - down)
    envelope_rate = up_rate * (1.0 - down) - up * down_rate
    angle = omega * t + phase
    value = envelope * math.sin(angle)
    rate = envelope_rate * math.sin(angle) + envelope * omega * math.cos(angle)
    return value, rate


@dataclass(frozen=True)
class PistonMotion:
    r"""Rigid piston: :math:`x_p(t) = r(t)\,(S/2)\sin(\omega t + \phi)`, the same at every ``z``.

    ``r`` is :func:`ramp`; the velocity includes :math:`\dot r`, so it is the exact derivative.
    For a target wave height use :func:`stroke_for_wave_height` or :func:`make_motion`.

    Parameters
    ----------
    stroke : float
        Full stroke ``S`` [m] (twice the displacement amplitude), >= 0.
    period : float
        Period ``T`` [s], > 0; :math:`\omega = 2\pi/T`.
    ramp_time : float
        Duration of the start ramp [s], >= 0.
    phase : float, optional
        Phase :math:`\phi` [rad].
    stop_time : float, optional
        End of a finite wave train [s]: the motion ramps down over the last ``ramp_time`` and
        is zero from then on (default: never).
    """

    stroke: float
    period: float
    ramp_time: float
    phase: float = 0.0
    stop_time: float = math.inf

    def __post_init__(self) -> None:
        _require_non_negative("stroke", self.stroke)
        _require_positive("period", self.period)
        _require_non_negative("ramp_time", self.ramp_time)
        if not math.isfinite(self.phase):
            raise ValueError(f"phase must be finite, got {self.phase!r}")
        if not self.stop_time > 0.0:
            raise ValueError(f"stop_time must be > 0, got {self.stop_time!r}")

    @property
    def omega(self) -> float:
        """Angular frequency :math:`2\\pi/T` [rad/s]."""
        return 2.0 * math.pi / self.period

    def _signal(self, t: float) -> tuple[float, float]:
        if self.stop_time == math.inf:
            return _ramped_sine(t, self.omega, self.phase, self.ramp_time)
        return _ramped_train(t, self.omega, self.phase, self.ramp_time, self.stop_time)

    def displacement(self, t: float, z: ArrayLike) -> NDArray[np.float64] | float:
        """Displacement [m] at time ``t``, shaped like ``z`` (uniform over the paddle)."""
        value, _ = self._signal(t)
        return _like_z(np.float64(0.5 * self.stroke * value), z)

    def velocity(self, t: float, z: ArrayLike) -> NDArray[np.float64] | float:
        """Velocity [m/s] at time ``t``, the time derivative of :meth:`displacement`."""
        _, rate = self._signal(t)
        return _like_z(np.float64(0.5 * self.stroke * rate), z)

    @property
    def excursion(self) -> float:
        """The largest displacement from rest [m]."""
        return 0.5 * self.stroke

    def envelope(self, t: float) -> tuple[float, float]:
        """The ramp (or train) envelope at ``t`` and its time derivative."""
        up, up_rate = _scalar_ramp(t, self.ramp_time)
        if self.stop_time == math.inf:
            return up, up_rate
        down, down_rate = _scalar_ramp(t - self.stop_time + self.ramp_time, self.ramp_time)
        return up * (1.0 - down), up_rate * (1.0 - down) - up * down_rate

    def elevation(self, t: float, gain: float) -> float:
        r"""The target wave's elevation at the paddle: the velocity over the gain
        :math:`G = \omega/(H/S)` of linear theory."""
        return float(self.velocity(t, 0.0)) / gain


@dataclass(frozen=True)
class SecondOrderPistonMotion:
    r"""A piston with Madsen's second-order correction:
    :math:`x_p = r(S/2)\sin\theta + r^2 a_2 \sin 2\theta`, :math:`\theta = \omega t + \phi`.

    ``first`` is the first-order motion (its ramp ``r``, possibly a finite train);
    ``amplitude`` is :math:`a_2` from :func:`second_order_displacement`, which scales as
    :math:`H^2`, so it takes the envelope squared. ``bound_amplitude`` is the bound harmonic
    the target wave carries (:func:`bound_second_harmonic`), for active absorption's target.
    """

    first: PistonMotion
    amplitude: float
    bound_amplitude: float

    @property
    def period(self) -> float:
        return self.first.period

    @property
    def stroke(self) -> float:
        return self.first.stroke

    @property
    def excursion(self) -> float:
        return self.first.excursion + abs(self.amplitude)

    def _second(self, t: float) -> tuple[float, float]:
        """The second harmonic's displacement and velocity."""
        e, e_rate = self.first.envelope(t)
        angle = 2.0 * (self.first.omega * t + self.first.phase)
        value = e * e * math.sin(angle)
        rate = 2.0 * e * e_rate * math.sin(angle) + e * e * 2.0 * self.first.omega * math.cos(angle)
        return self.amplitude * value, self.amplitude * rate

    def displacement(self, t: float, z: ArrayLike) -> NDArray[np.float64] | float:
        return self.first.displacement(t, z) + self._second(t)[0]

    def velocity(self, t: float, z: ArrayLike) -> NDArray[np.float64] | float:
        return self.first.velocity(t, z) + self._second(t)[1]

    def elevation(self, t: float, gain: float) -> float:
        r"""The target wave's elevation at the paddle: the first-order wave
        :math:`(H/2) r \cos\theta` (the first-order velocity over the gain) and its bound
        harmonic, in phase with it."""
        e, _ = self.first.envelope(t)
        angle = 2.0 * (self.first.omega * t + self.first.phase)
        return self.first.elevation(t, gain) + self.bound_amplitude * e * e * math.cos(angle)


@dataclass(frozen=True)
class FlexiblePistonMotion:
    r"""Flexible piston: :math:`x_p(t, z) = r(t)\,\xi(z)\sin(\omega t + \phi)`.

    :math:`\xi(z) = (H/2)\cosh(kz)/\sinh(kd)` is the linear-theory horizontal excursion at height
    ``z`` above the bed (:func:`flexible_displacement_profile`; above the still-water level the
    value at the still-water level), ``k`` from :func:`wavenumber`, ``r`` from :func:`ramp`.

    Parameters
    ----------
    wave_height : float
        Target wave height ``H`` [m], >= 0.
    period : float
        Period ``T`` [s], > 0.
    depth : float
        Still-water depth ``d`` at the paddle [m], > 0.
    ramp_time : float
        Duration of the start ramp [s], >= 0.
    phase : float, optional
        Phase :math:`\phi` [rad].
    g : float, optional
        Gravitational acceleration [m/s^2], used for ``k``.

    Attributes
    ----------
    k : float
        Wavenumber [rad/m] from :func:`wavenumber`, computed at construction.
    """

    wave_height: float
    period: float
    depth: float
    ramp_time: float
    phase: float = 0.0
    g: float = G
    k: float = field(init=False)

    def __post_init__(self) -> None:
        _require_non_negative("wave_height", self.wave_height)
        _require_non_negative("ramp_time", self.ramp_time)
        if not math.isfinite(self.phase):
            raise ValueError(f"phase must be finite, got {self.phase!r}")
        # frozen: the derived wavenumber is set once here, bypassing the frozen __setattr__
        object.__setattr__(self, "k", wavenumber(self.period, self.depth, self.g))

    @property
    def omega(self) -> float:
        """Angular frequency :math:`2\\pi/T` [rad/s]."""
        return 2.0 * math.pi / self.period

    def amplitude(self, z: ArrayLike) -> NDArray[np.float64] | float:
        """Displacement amplitude ``xi(z)`` [m], shaped like ``z``."""
        return flexible_displacement_amplitude(z, self.wave_height, self.k, self.depth)

    def displacement(self, t: float, z: ArrayLike) -> NDArray[np.float64] | float:
        """Displacement [m] at time ``t`` of paddle points at heights ``z`` above the bed."""
        value, _ = _ramped_sine(t, self.omega, self.phase, self.ramp_time)
        return self.amplitude(z) * value

    def velocity(self, t: float, z: ArrayLike) -> NDArray[np.float64] | float:
        """Velocity [m/s] at time ``t``, the time derivative of :meth:`displacement`."""
        _, rate = _ramped_sine(t, self.omega, self.phase, self.ramp_time)
        return self.amplitude(z) * rate


def make_motion(
    kind: str,
    *,
    stroke: float | None = None,
    wave_height: float | None = None,
    period: float,
    depth: float,
    ramp_time: float,
    phase: float = 0.0,
    g: float = G,
    periods: float | None = None,
    order: int = 1,
) -> PistonMotion | SecondOrderPistonMotion | FlexiblePistonMotion | NoMotion:
    """Build a paddle motion law from case parameters.

    Parameters
    ----------
    kind : {"piston", "flexible_piston", "none"}
        ``"piston"``: give exactly one of ``stroke`` or ``wave_height`` (the stroke then follows
        from Biesel's transfer function, :func:`stroke_for_wave_height`).
        ``"flexible_piston"``: give ``wave_height``. ``"none"``: a stationary paddle.
    stroke : float, optional
        Full piston stroke ``S`` [m].
    wave_height : float, optional
        Target wave height ``H`` [m].
    period : float
        Wave period ``T`` [s].
    depth : float
        Still-water depth at the paddle [m].
    ramp_time : float
        Duration of the start ramp [s].
    phase : float, optional
        Phase [rad].
    g : float, optional
        Gravitational acceleration [m/s^2].
    periods : float, optional
        Piston only: the length of a finite train in periods (default: endless).
    order : {1, 2}, optional
        Piston only: 2 adds Madsen's second-harmonic motion (:class:`SecondOrderPistonMotion`).

    Returns
    -------
    PistonMotion or SecondOrderPistonMotion or FlexiblePistonMotion or NoMotion

    Raises
    ------
    ValueError
        For an unknown ``kind`` or a missing, conflicting or invalid parameter.
    """
    if kind == "piston":
        if (stroke is None) == (wave_height is None):
            raise ValueError("piston: give exactly one of stroke or wave_height")
        if stroke is None:
            stroke = stroke_for_wave_height(wave_height, period, depth, g)
        stop_time = math.inf if periods is None else periods * period
        first = PistonMotion(
            stroke=stroke, period=period, ramp_time=ramp_time, phase=phase, stop_time=stop_time
        )
        if order == 1:
            return first
        if order != 2:
            raise ValueError(f"piston: order must be 1 or 2, got {order!r}")
        k = wavenumber(period, depth, g)
        height = stroke * piston_height_to_stroke(k, depth)
        return SecondOrderPistonMotion(
            first,
            amplitude=second_order_displacement(height, k, depth),
            bound_amplitude=bound_second_harmonic(height, k, depth),
        )
    if kind == "flexible_piston":
        if wave_height is None:
            raise ValueError("flexible_piston: wave_height is required")
        if stroke is not None:
            raise ValueError("flexible_piston: stroke is not used, give wave_height only")
        if order != 1:
            raise ValueError("flexible_piston: only first-order generation (order 1)")
        return FlexiblePistonMotion(
            wave_height=wave_height,
            period=period,
            depth=depth,
            ramp_time=ramp_time,
            phase=phase,
            g=g,
        )
    if kind == "none":
        return NoMotion()
    raise ValueError(f"unknown wavemaker kind {kind!r}; known: {', '.join(MOTION_KINDS)}")


# --------------------------------------------------------------------------------------------
# active absorption
# --------------------------------------------------------------------------------------------
def slow_filters_lead(mean_periods: float, drift_periods: float) -> float:
    r"""Phase lead [rad], at the wave's own frequency, of the absorber's two slow filters: the
    tracker's complement :math:`s^2/(s+a)^2`, :math:`a = \omega/(2\pi n_m)`, leads by
    :math:`2\arctan(1/(2\pi n_m))`, and the drift term (the offset's response
    :math:`s/(s + 1/\tau)` times the ideal, :math:`\tau = n_d T`) by
    :math:`\arctan(1/(2\pi n_d))`."""
    return 2.0 * math.atan(1.0 / (2.0 * math.pi * mean_periods)) + math.atan(
        1.0 / (2.0 * math.pi * drift_periods)
    )


@dataclass
class AbsorbingPiston:
    r"""A piston that makes its target wave and absorbs the waves that come back to it.

    First-order active absorption in the form of Schäffer & Klopman (2000): the paddle
    velocity is :math:`U = U_t - G\,(\eta_m - \eta_t)`, with :math:`\eta_m` the free surface
    measured in front of the paddle, :math:`\eta_t` the target wave there, and :math:`G` the
    transfer from paddle velocity to wave elevation at the generated frequency,
    :math:`G = \omega / (H/S)` with Biesel's :math:`H/S` (:func:`piston_height_to_stroke`); in
    shallow water :math:`H/S \to kd` and :math:`G \to \sqrt{g/d}`, the paper's gain. A
    reflected wave of another period is absorbed only in part (the gain is that of the
    wave's own period).

    The gauge stands ``gauge_offset`` (2h + dx) in front of the moving face, where its kernel
    sees fluid only; the target there is the target velocity's wave ``s/c`` after it left the
    face (a sea's, each of its components at its own speed). An incoming wave reaches the
    gauge a phase ``k s`` before the face, which would leave a reflection of ``tan(k s / 2)``
    (linear theory; 0.16 in the absorption test): with ``lag_time`` the excess passes a
    first-order low pass that delays it by that phase at the wave's frequency, its gain
    restored there (:meth:`_lagged`). The reading is the state at
    the start of each step (one time step of lag). The excess :math:`\eta_m - \eta_t` is
    taken less its slow part, followed in level and trend by a critically damped tracker of
    rate :math:`a = 1/(2.5T)` (its complement passes :math:`s^2/(s+a)^2`): neither a gauge's
    constant bias (a constant offset of the SPH free surface) nor a still-water level that
    rises or falls steadily (water overtopped and drained, or returned in front of the paddle)
    makes the paddle creep. With the mean alone (first order, over five periods), a level
    changing at a rate r left the paddle an offset :math:`G r \tau\, 5T`, and a step b in the
    level (the returned water's long wave) moved it by up to :math:`G b \cdot 5T` (without
    the drift term; half a metre with it in the Saville flume, where it ran into the
    stroke's end). A drift term :math:`-X_c/\tau` pulls the
    paddle's offset from its target motion back to zero. Both act on the wave too, ahead of it
    in phase at its own frequency (:func:`slow_filters_lead`, 12 degrees with the simulation's
    :math:`\tau = 2T`); the lag filter takes that lead back with the gauge's (the loss of gain,
    0.7 %, is left).

    Parameters
    ----------
    target : PistonMotion or SecondOrderPistonMotion
        The motion that makes the target wave (at second order the target elevation includes
        the bound harmonic, which is not to be absorbed).
    gain : float
        :math:`G` [1/s].
    celerity : float
        Phase speed :math:`c = \omega/k` [m/s] of the generated wave.
    gauge_offset : float
        Distance of the gauge in front of the paddle face [m].
    face_x : float
        Rest position of the paddle face [m].
    measure : callable
        ``measure(particles, x0)``: the free-surface elevation at ``x0`` [m], NaN where dry.
    drift_time : float
        :math:`\tau` [s] of the drift correction.
    offset_limit : float
        The largest offset from the target motion [m], as a laboratory paddle's stroke is
        limited: the bed behind the paddle reaches only so far. Beyond it the offset is held.
    lag_time : float
        Time constant of the lag filter [s] (0: none), :func:`sphflume.simulation.gauge_lag_time`.
    """

    target: PistonMotion | SecondOrderPistonMotion
    gain: float
    celerity: float
    gauge_offset: float
    face_x: float
    measure: object
    drift_time: float
    offset_limit: float = math.inf
    lag_time: float = 0.0
    offset: float = 0.0  # X_c, the paddle's offset from the target motion, at t0
    offset_rate: float = 0.0  # u_c, constant over the step from t0
    t0: float = 0.0
    mean: float = 0.0  # the slow part of the excess eta_m - eta_t
    lagged: float = 0.0  # the excess less its slow part, through the lag filter
    trend: float = 0.0  # the slow part's rate of change [m/s]

    MEAN_PERIODS = 2.5  # the slow part's tracker: a = 1 / (MEAN_PERIODS T)

    @property
    def delay(self) -> float:
        return self.gauge_offset / self.celerity

    def displacement(self, t: float, z: ArrayLike) -> NDArray[np.float64] | float:
        """Target displacement plus the absorption's offset [m]."""
        return self.target.displacement(t, z) + (self.offset + self.offset_rate * (t - self.t0))

    def velocity(self, t: float, z: ArrayLike) -> NDArray[np.float64] | float:
        return self.target.velocity(t, z) + self.offset_rate

    def __post_init__(self) -> None:
        # a sea's components reach the gauge each at its own speed (SpectrumPistonMotion)
        self._per_component = hasattr(self.target, "elevation_ahead")

    def target_elevation(self, t: float) -> float:
        """The target wave at the gauge: the elevation the target velocity makes, ``s/c``
        after it left the face; a sea's, each component ``k_i s`` behind its phase there."""
        if self._per_component:
            return self.target.elevation_ahead(t, self.gauge_offset)
        return self.target.elevation(t - self.delay, self.gain)

    def before_step(self, particles, t: float, dt: float) -> None:
        """Measure, and set the correction for the step from t."""
        face = self.face_x + float(self.displacement(t, 0.0))
        reading = float(self.measure(particles, face + self.gauge_offset))
        if math.isfinite(reading):
            excess = reading - self.target_elevation(t)
            self._follow_slow_part(excess, dt)
            fast = excess - self.mean
        else:  # a dry gauge (in a trough) tells nothing: no correction from it
            self.mean += self.trend * dt
            fast = 0.0
        limit = self.offset_limit
        self.offset = min(max(self.offset + self.offset_rate * (t - self.t0), -limit), limit)
        self.offset_rate = -self.gain * self._lagged(fast, dt)
        self.offset_rate -= self.offset / self.drift_time
        if abs(self.offset + self.offset_rate * dt) > limit:  # the stroke's end: held there
            self.offset_rate = (math.copysign(limit, self.offset_rate) - self.offset) / dt
        self.t0 = t

    def _follow_slow_part(self, excess: float, dt: float) -> None:
        """Level and trend of the excess, by a critically damped second-order tracker (level'
        = trend + 2a (e - level), trend' = a^2 (e - level)): a ramp is followed without lag."""
        rate = min(1.0, dt / (self.MEAN_PERIODS * self.target.period))  # a dt
        error = excess - self.mean
        self.mean += self.trend * dt + 2.0 * rate * error
        self.trend += rate * rate / dt * error

    def _lagged(self, excess: float, dt: float) -> float:
        """The excess through a first-order low pass of time constant ``lag_time``, scaled to
        keep its amplitude at the generated frequency: a lag of ``atan(omega lag_time)`` there,
        and less gain at the higher frequencies where the loop has the least margin."""
        if self.lag_time <= 0.0:
            return excess
        self.lagged += (excess - self.lagged) * min(1.0, dt / self.lag_time)
        omega = 2.0 * math.pi / self.target.period
        return self.lagged * math.hypot(1.0, omega * self.lag_time)

    def state(self) -> np.ndarray:
        """What a checkpoint keeps."""
        return np.array(
            [self.offset, self.offset_rate, self.t0, self.mean, self.lagged, self.trend]
        )

    def restore(self, state: np.ndarray) -> None:
        """A state of 4 or 5 entries (checkpoints from before the lag filter or the trend)
        restores with those at zero."""
        self.offset, self.offset_rate, self.t0, self.mean = (float(v) for v in state[:4])
        self.lagged = float(state[4]) if len(state) > 4 else 0.0
        self.trend = float(state[5]) if len(state) > 5 else 0.0
