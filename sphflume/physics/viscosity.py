"""Viscous terms of the momentum equation, and the sub-particle-scale (SPS) turbulence stress.

Each option is a NamedTuple term; :func:`viscous_acceleration` and the SPS roles dispatch on its
type at compile time, so a case without viscosity or turbulence compiles none of their code.
"""

from __future__ import annotations

import math
from typing import NamedTuple

from sphflume.sph.terms import fast_role


class NoViscosity(NamedTuple):
    """No viscous term."""


class ArtificialViscosity(NamedTuple):
    """Monaghan (1992): Pi_ab = -alpha c_ab mu_ab / rho_ab for v_ab . r_ab < 0, else 0.

    mu_ab = h v_ab . r_ab / (r_ab^2 + eta^2), eta^2 = 0.01 h^2, c_ab and rho_ab pair means.
    """

    alpha: float
    h: float
    eta2: float


class LaminarViscosity(NamedTuple):
    """Lo & Shao (2002) laminar viscosity:

    sum_b m_b 4 nu0 r_ab . grad_a W_ab / ((rho_a + rho_b)(r_ab^2 + eta^2)) v_ab.
    """

    nu0: float
    eta2: float


class NoTurbulence(NamedTuple):
    """No sub-particle-scale stress."""


class SPSTurbulence(NamedTuple):
    """Gotoh et al. (2001); Dalrymple & Rogers (2006), SPHysics's SPS model.

    tau/rho = nu_t (2 S - (2/3) tr(S) I) - (2/3) C_I Delta^2 |S|^2 I, nu_t = (C_s Delta)^2 |S|,
    |S| = sqrt(2 S:S); the momentum gains sum_b m_b (tau_a/rho_a^2 + tau_b/rho_b^2) . grad_a W_ab.
    """

    Cs: float
    CI: float
    delta: float


@fast_role
def viscous_acceleration(visc, du, dw, dx, dz, r2, F, rho_i, rho_j, c_i, c_j, m_j):
    """Acceleration (ax, az) of particle i from neighbour j; F = (dW/dr)/r of the pair."""


@viscous_acceleration.implements(NoViscosity)
def _no_viscosity(visc, du, dw, dx, dz, r2, F, rho_i, rho_j, c_i, c_j, m_j):
    return 0.0, 0.0


@viscous_acceleration.implements(ArtificialViscosity)
def _artificial(visc, du, dw, dx, dz, r2, F, rho_i, rho_j, c_i, c_j, m_j):
    vr = du * dx + dw * dz
    if vr >= 0.0:
        return 0.0, 0.0
    mu = visc.h * vr / (r2 + visc.eta2)
    pi_ij = -visc.alpha * 0.5 * (c_i + c_j) * mu / (0.5 * (rho_i + rho_j))
    # dv_i/dt = -m_j Pi_ij grad_i W_ij, grad_i W_ij = F r_ij
    return -m_j * pi_ij * F * dx, -m_j * pi_ij * F * dz


@viscous_acceleration.implements(LaminarViscosity)
def _laminar(visc, du, dw, dx, dz, r2, F, rho_i, rho_j, c_i, c_j, m_j):
    # r_ij . grad_i W_ij = F r^2
    factor = m_j * 4.0 * visc.nu0 * F * r2 / ((rho_i + rho_j) * (r2 + visc.eta2))
    return factor * du, factor * dw


@fast_role
def sps_stress(turb, sxx, sxz, szz):
    """tau/rho (m^2/s^2) from the strain-rate tensor S of a particle: (txx, txz, tzz)."""


@sps_stress.implements(NoTurbulence)
def _no_stress(turb, sxx, sxz, szz):
    return 0.0, 0.0, 0.0


@sps_stress.implements(SPSTurbulence)
def _sps_stress(turb, sxx, sxz, szz):
    s_norm2 = 2.0 * (sxx * sxx + 2.0 * sxz * sxz + szz * szz)  # |S|^2 = 2 S:S
    s_norm = math.sqrt(s_norm2)
    nu_t = (turb.Cs * turb.delta) ** 2 * s_norm
    trace = sxx + szz
    isotropic = (2.0 / 3.0) * turb.CI * turb.delta * turb.delta * s_norm2
    txx = nu_t * (2.0 * sxx - (2.0 / 3.0) * trace) - isotropic
    tzz = nu_t * (2.0 * szz - (2.0 / 3.0) * trace) - isotropic
    return txx, 2.0 * nu_t * sxz, tzz


@fast_role
def uses_strain_rate(turb):
    """Whether the term needs the strain-rate pass (a compile-time constant)."""


@uses_strain_rate.implements(NoTurbulence)
def _no_strain(turb):
    return False


@uses_strain_rate.implements(SPSTurbulence)
def _strain(turb):
    return True


@fast_role
def uses_sound_speed(visc):
    """Whether the viscous term reads the neighbour's sound speed (a compile-time constant)."""


@uses_sound_speed.implements(ArtificialViscosity)
def _sound_speed_used(visc):
    return True


@uses_sound_speed.implements(NoViscosity)
@uses_sound_speed.implements(LaminarViscosity)
def _sound_speed_unused(visc):
    return False
