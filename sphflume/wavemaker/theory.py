"""Wavemaker theory: the dispersion relation, the piston's and the flexible piston's transfer
functions (linear and second order) that turn a wave height into a paddle stroke.

The motion laws built on them are :mod:`sphflume.wavemaker.motions`; active absorption is
:mod:`sphflume.wavemaker.absorption`.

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

import numpy as np
from numpy.typing import ArrayLike, NDArray

G = 9.81


"""Default gravitational acceleration [m/s^2]."""


_NEWTON_RTOL = 1e-12


_NEWTON_MAX_ITER = 50


# --------------------------------------------------------------------------------------------
# input checks
# --------------------------------------------------------------------------------------------
def require_positive(name: str, value: float) -> float:
    """Return ``value`` as a float, raising ``ValueError`` unless it is finite and > 0."""
    value = float(value)
    if not (math.isfinite(value) and value > 0.0):
        raise ValueError(f"{name} must be a finite positive number, got {value!r}")
    return value


def require_non_negative(name: str, value: float) -> float:
    """Return ``value`` as a float, raising ``ValueError`` unless it is finite and >= 0."""
    value = float(value)
    if not (math.isfinite(value) and value >= 0.0):
        raise ValueError(f"{name} must be a finite non-negative number, got {value!r}")
    return value


def like_z(values: NDArray[np.float64], z: ArrayLike) -> NDArray[np.float64] | float:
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
    period = require_positive("period", period)
    depth = require_positive("depth", depth)
    g = require_positive("g", g)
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
    y = require_positive("k", k) * require_positive("depth", depth)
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
    wave_height = require_positive("wave_height", wave_height)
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
    wave_height = require_non_negative("wave_height", wave_height)
    kd = require_positive("k", k) * require_positive("depth", depth)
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
    wave_height = require_non_negative("wave_height", wave_height)
    kd = require_positive("k", k) * require_positive("depth", depth)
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
    k = require_positive("k", k)
    depth = require_positive("depth", depth)
    kz = k * np.clip(np.asarray(z, dtype=np.float64), 0.0, depth)
    kd = k * depth
    # cosh(kz)/sinh(kd) in exponentials of non-positive arguments: no overflow in deep water
    shape = (np.exp(kz - kd) + np.exp(-kz - kd)) / -np.expm1(-2.0 * kd)
    return like_z(shape, z)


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
    wave_height = require_non_negative("wave_height", wave_height)
    shape = flexible_displacement_profile(z, k, depth)
    return 0.5 * wave_height * shape
