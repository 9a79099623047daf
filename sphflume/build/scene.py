"""A built case's runtime objects: the physics terms, the initial particles and the domain box."""

from __future__ import annotations

from typing import Any

import numpy as np

from sphflume.build.setup import Setup
from sphflume.case import schema
from sphflume.case.schema import (
    DynamicWalls,
    ModifiedDynamicWalls,
)
from sphflume.physics import density as density_terms
from sphflume.physics import viscosity as viscosity_terms
from sphflume.physics import walls as wall_terms
from sphflume.physics.eos import make_tait_eos
from sphflume.sph.kernels import make_kernel
from sphflume.sph.state import Particles, Physics


def make_physics(setup: Setup) -> Physics:
    """The scene's terms: each option of the case becomes the NamedTuple whose type selects it."""
    case, h = setup.case, setup.h
    eta2 = 0.01 * h * h
    viscosity_case = case.viscosity
    viscosity: Any = viscosity_terms.NoViscosity()
    turbulence: Any = viscosity_terms.NoTurbulence()
    if isinstance(viscosity_case, schema.ArtificialViscosity):
        viscosity = viscosity_terms.ArtificialViscosity(viscosity_case.alpha, h, eta2)
    elif isinstance(viscosity_case, schema.LaminarViscosity | schema.LaminarSPSViscosity):
        viscosity = viscosity_terms.LaminarViscosity(case.fluid.kinematic_viscosity, eta2)
    if isinstance(viscosity_case, schema.LaminarSPSViscosity):
        turbulence = viscosity_terms.SPSTurbulence(
            viscosity_case.smagorinsky_constant, viscosity_case.isotropic_constant, setup.dx
        )
    if isinstance(case.walls, DynamicWalls):
        # a dry wall's way back to rho0 takes a sound crossing of the kernel support, 2h / c0:
        # at most a tenth of it per step (dt <= CFL h / c0, CFL <= 0.2 here: stable, no overshoot)
        walls: Any = wall_terms.DynamicWalls(rho0=setup.rho0, dry_rate=setup.c0 / (2.0 * h))
    elif isinstance(case.walls, ModifiedDynamicWalls):
        walls = wall_terms.ModifiedDynamicWalls(rho0=setup.rho0)
    else:
        walls = wall_terms.RepulsiveWalls(
            A=0.01 * setup.c0**2 / h,
            h=h,
            db=setup.dx,
            c0=setup.c0,
            still_water_level=setup.profile.still_water_level,
            h0=setup.H_ref,
        )
    treatment = case.numerics.density_treatment
    diffusion: Any = density_terms.NoDensityDiffusion()
    if isinstance(treatment, schema.DeltaSPH):
        diffusion = density_terms.DeltaSPH(
            treatment.delta, h, setup.c0, setup.rho0 * setup.g / setup.c0**2
        )
    return Physics(
        kernel=make_kernel(case.numerics.kernel, h),
        eos=make_tait_eos(setup.rho0, setup.c0, setup.gamma),
        viscosity=viscosity,
        turbulence=turbulence,
        walls=walls,
        diffusion=diffusion,
        h=h,
        eta2=eta2,
        gx=0.0,
        gz=-setup.g,
    )


def initial_particles(setup: Setup) -> Particles:
    """Particles at rest with the hydrostatic density of their depth below still water."""
    lattice = setup.lattice
    depth = np.maximum(setup.profile.still_water_level - lattice.z, 0.0)
    rho = setup.rho0 * (1.0 + setup.rho0 * setup.g * depth / setup.B) ** (1.0 / setup.gamma)
    n = lattice.x.size
    # modified dynamic walls keep, where the normal is, the way to their ghost node
    mirrors = isinstance(setup.case.walls, ModifiedDynamicWalls)
    return Particles(
        x=lattice.x.copy(),
        z=lattice.z.copy(),
        u=np.zeros(n),
        w=np.zeros(n),
        rho=rho,
        m=np.full(n, setup.m),
        kind=lattice.kind.copy(),
        nx=(lattice.mirror_x if mirrors else lattice.normal_x).copy(),
        nz=(lattice.mirror_z if mirrors else lattice.normal_z).copy(),
    )


def domain_box(setup: Setup) -> tuple[float, float, float, float]:
    """(x_min, x_max, z_min, z_max) that fluid particles must stay in: the walls' extent plus
    2h, and above the wall top by the deepest water depth (room for splash)."""
    x, z = setup.lattice.x, setup.lattice.z
    margin = 2.0 * setup.h
    return (
        float(x.min() - margin),
        float(x.max() + margin),
        float(z.min() - margin),
        float(setup.profile.wall_top + setup.H_ref + margin),
    )
