"""Active absorption: a piston that measures the water at its face and moves to cancel the reflected
wave while it makes the target one, with its lag and drift filters.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike, NDArray

from sphflume.wavemaker.motions import PistonMotion, SecondOrderPistonMotion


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
        Time constant of the lag filter [s] (0: none), :func:`gauge_lag_time`.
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


def gauge_lag_time(
    gauge_offset: float, wavelength: float, omega: float, lead: float = 0.0
) -> float:
    """The lag filter's time constant that delays the absorber's reading by the phase an
    incoming wave gains on its way from the gauge to the face, k s, and by ``lead``, what the
    slow filters put ahead (:func:`~sphflume.wavemaker.absorption.slow_filters_lead`); capped at 45
    degrees."""
    phase = min(2.0 * math.pi * gauge_offset / wavelength + lead, math.pi / 4)
    return math.tan(phase) / omega


# the drift correction's time scale, in wave periods. A step of about 4 cm in the level at
# the Saville paddle (the returned water's long wave) moved the offset by 0.54 m at most with
# the tracker over 2.5 periods and this drift (measured, configuration 1 at dx 0.1 m), where
# a tracker over 5 periods and a drift over 4 took it to the stroke's end (0.66 m)
ABSORPTION_DRIFT_PERIODS = 2
