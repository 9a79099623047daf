"""The paddle's prescribed motion laws (piston, second-order piston, flexible piston, none), their
start-up ramp, and the law a wavemaker's settings ask for. A law is a scalar function of time
(times a shape in the vertical for the flexible piston), evaluated once per integrator stage, so
this is plain Python/NumPy; the references are :mod:`sphflume.wavemaker.theory`'s.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Protocol

import numpy as np
from numpy.typing import ArrayLike, NDArray

from sphflume.wavemaker.theory import (
    G,
    bound_second_harmonic,
    flexible_displacement_amplitude,
    like_z,
    piston_height_to_stroke,
    require_non_negative,
    require_positive,
    second_order_displacement,
    stroke_for_wave_height,
    wavenumber,
)

MOTION_KINDS = ("piston", "flexible_piston", "none")


"""Kinds accepted by :func:`make_motion`."""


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
    ramp_time = require_non_negative("ramp_time", ramp_time)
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
    ramp_time = require_non_negative("ramp_time", ramp_time)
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
        return like_z(np.float64(0.0), z)

    def velocity(self, t: float, z: ArrayLike) -> NDArray[np.float64] | float:
        """Zero velocity [m/s], shaped like ``z``."""
        return like_z(np.float64(0.0), z)


def scalar_ramp(t: float, ramp_time: float) -> tuple[float, float]:
    """:func:`ramp` and :func:`ramp_rate` at one time, in plain floats (the same operations): the
    paddle is placed twice a step, where numpy's set-up for a scalar would cost more than the
    arithmetic."""
    if ramp_time == 0.0:
        return (1.0 if t >= 0.0 else 0.0), 0.0
    s = min(max(t / ramp_time, 0.0), 1.0)
    return _smoothstep(s), _smoothstep_rate(s, ramp_time)


def _ramped_sine(t: float, omega: float, phase: float, ramp_time: float) -> tuple[float, float]:
    r"""Return :math:`f = r(t)\sin(\omega t + \phi)` and :math:`\dot f`, product rule exactly."""
    r, r_dot = scalar_ramp(t, ramp_time)
    angle = omega * t + phase
    value = r * math.sin(angle)
    rate = r_dot * math.sin(angle) + r * omega * math.cos(angle)
    return value, rate


def _ramped_train(
    t: float, omega: float, phase: float, ramp_time: float, stop_time: float
) -> tuple[float, float]:
    r"""Like :func:`_ramped_sine` for a train that ends: the envelope ramps up over the first
    ``ramp_time`` and down over the last, reaching zero at ``stop_time``."""
    up, up_rate = scalar_ramp(t, ramp_time)
    down, down_rate = scalar_ramp(t - stop_time + ramp_time, ramp_time)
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
        require_non_negative("stroke", self.stroke)
        require_positive("period", self.period)
        require_non_negative("ramp_time", self.ramp_time)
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
        return like_z(np.float64(0.5 * self.stroke * value), z)

    def velocity(self, t: float, z: ArrayLike) -> NDArray[np.float64] | float:
        """Velocity [m/s] at time ``t``, the time derivative of :meth:`displacement`."""
        _, rate = self._signal(t)
        return like_z(np.float64(0.5 * self.stroke * rate), z)

    @property
    def excursion(self) -> float:
        """The largest displacement from rest [m]."""
        return 0.5 * self.stroke

    def envelope(self, t: float) -> tuple[float, float]:
        """The ramp (or train) envelope at ``t`` and its time derivative."""
        up, up_rate = scalar_ramp(t, self.ramp_time)
        if self.stop_time == math.inf:
            return up, up_rate
        down, down_rate = scalar_ramp(t - self.stop_time + self.ramp_time, self.ramp_time)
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
        require_non_negative("wave_height", self.wave_height)
        require_non_negative("ramp_time", self.ramp_time)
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
