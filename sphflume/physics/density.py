"""Density treatments: delta-SPH diffusion in the continuity equation (the Shepard filter is a
separate periodic pass in :mod:`sphflume.sph.density_passes`)."""

from __future__ import annotations

from typing import NamedTuple

from sphflume.sph.terms import fast_role


class NoDensityDiffusion(NamedTuple):
    """Plain continuity equation."""


class DeltaSPH(NamedTuple):
    """Molteni & Colagrossi (2009) density diffusion with the hydrostatic correction of
    Fourtakas et al. (2019, Computers & Fluids 190):

    D_a += delta h c0 sum_b psi_ab . grad_a W_ab m_b/rho_b,
    psi_ab = 2 [(rho_b - rho_a) - (rho_b^H - rho_a^H)] r_ba / |r_ab|^2,
    rho_b^H - rho_a^H = rho0 g (z_a - z_b) / c0^2 (the linearised hydrostatic density step), so a
    fluid at rest is left alone instead of being diffused towards uniform density.
    """

    delta: float
    h: float
    c0: float
    hydrostatic_gradient: float  # rho0 g / c0^2 (kg/m^4)


@fast_role
def density_diffusion(diffusion, rho_i, rho_j, dz, F, volume_j):
    """Diffusive density rate of particle i from neighbour j (kg/m^3/s); dz = z_i - z_j."""


@density_diffusion.implements(NoDensityDiffusion)
def _no_diffusion(diffusion, rho_i, rho_j, dz, F, volume_j):
    return 0.0


@density_diffusion.implements(DeltaSPH)
def _delta_sph(diffusion, rho_i, rho_j, dz, F, volume_j):
    # psi_ij . grad_i W_ij = 2 d_rho (-r_ij . F r_ij) / r^2 = -2 d_rho F
    d_rho = (rho_j - rho_i) - diffusion.hydrostatic_gradient * dz
    return -2.0 * diffusion.delta * diffusion.h * diffusion.c0 * d_rho * F * volume_j


@fast_role
def diffuses(diffusion):
    """Whether the term adds a diffusive density rate (a compile-time constant)."""


@diffuses.implements(NoDensityDiffusion)
def _no_diffusion_term(diffusion):
    return False


@diffuses.implements(DeltaSPH)
def _diffusion_term(diffusion):
    return True
