"""Density treatments: delta-SPH diffusion in the continuity equation (the Shepard filter is a
separate periodic pass in :mod:`sphflume.sph.rates`)."""

from __future__ import annotations

from typing import NamedTuple

from sphflume.sph.terms import role


class NoDensityDiffusion(NamedTuple):
    """Plain continuity equation."""


class DeltaSPH(NamedTuple):
    """Molteni & Colagrossi (2009): D_a += delta h c0 sum_b psi_ab . grad_a W_ab m_b/rho_b,
    psi_ab = 2 (rho_b - rho_a) r_ba / |r_ab|^2."""

    delta: float
    h: float
    c0: float


@role
def density_diffusion(diffusion, rho_i, rho_j, r2, F, volume_j):
    """Diffusive density rate of particle i from neighbour j (kg/m^3/s)."""


@density_diffusion.implements(NoDensityDiffusion)
def _no_diffusion(diffusion, rho_i, rho_j, r2, F, volume_j):
    return 0.0


@density_diffusion.implements(DeltaSPH)
def _delta_sph(diffusion, rho_i, rho_j, r2, F, volume_j):
    # psi_ij . grad_i W_ij = 2 (rho_j - rho_i) (-r_ij . F r_ij) / r^2 = -2 (rho_j - rho_i) F
    return diffusion.delta * diffusion.h * diffusion.c0 * (-2.0) * (rho_j - rho_i) * F * volume_j
