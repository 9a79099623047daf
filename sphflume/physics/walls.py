"""Wall models: repulsive-force wall particles, dynamic wall particles, or dynamic wall particles
whose density is mirrored from the fluid (modified dynamic walls).

Roles decide, per pair, whether a wall particle takes part in the SPH sums like fluid
(:func:`interacts_as_fluid`), which wall force it exerts (:func:`boundary_acceleration`) and
whether it carries a density of its own (:func:`evolves_density`).
"""

from __future__ import annotations

import math
from typing import NamedTuple

import numpy as np

from sphflume.geometry.lattice import PADDLE, WALL
from sphflume.sph.terms import fast_role

FLUID = 0


class RepulsiveWalls(NamedTuple):
    """Monaghan & Kos (1999) repulsive wall particles with SPHysics's epsilon factors.

    A wall particle at spacing db with inward normal n pushes a fluid particle at normal distance
    psi and tangential offset xi with f = n R(psi) P(xi) eps(z, u_perp):
    R = A (1 - q)/sqrt(q), q = psi/(2h) < 1, A = 0.01 c0^2 / h;
    P = (1 + cos(pi xi / db)) / 2 for |xi| < db (a partition of unity along the wall);
    eps = eps(z) + eps(u_perp): eps(z) = 0.02 above still water, |z/h0| + 0.02 down to depth h0,
    1 deeper; eps(u_perp) = min(1, 20 |u_perp| / c0) when approaching the wall, else 0.
    """

    A: float
    h: float
    db: float
    c0: float
    still_water_level: float
    h0: float


class DynamicWalls(NamedTuple):
    """Crespo et al. (2007): wall particles obey continuity and the EOS but move as prescribed.

    A wall particle with no fluid within its kernel support (a dry wall) returns to rho0 at
    ``dry_rate`` [1/s] (:func:`dry_density_rate`): continuity raises a wall's density where a
    jet strikes it, and gives it back only if the water leaves along the wall's normal. Water
    that slides off or falls away leaves it dense, and nothing else lowers it; the next jet
    raises it further. In a Saville basin struck by every wave (configuration 3, dx 0.075 m)
    a dry particle of the far wall ratcheted from rho0 to 1.3 rho0 in 16 waves, its sound
    speed (c0 (rho / rho0)^3) halved the time step, and the run stopped at a density error
    of 0.3 (cases/saville/VALIDATION.md). A dry wall has no fluid to press on it, so its
    pressure is zero: rho0.
    """

    rho0: float
    dry_rate: float


class ModifiedDynamicWalls(NamedTuple):
    """English et al. (2022)'s modified dynamic boundary condition (mDBC): wall particles as
    :class:`DynamicWalls` (in the fluid's sums, moving as prescribed), but a wall particle's
    density is not integrated: at each force evaluation it is the density of the fluid at its
    ghost node (the wall particle mirrored through the solid surface into the water),
    interpolated to first order, continued back across the surface along the fluid's density
    gradient (:class:`sphflume.sph.state.MirrorPass`). A wall then presses on the water with
    the pressure the water has beside it, rather than with what continuity has accumulated in
    the wall; the dynamic walls' water stands off them and runs up and down them as if the
    tank were shorter (docs/validation/standing-wave.md).

    A wall particle's ghost node is at r + (nx, nz): in place of its normal it keeps the way
    to its mirror image, twice the way to the surface's nearest point (a corner's, for the
    particles that fill the wedge behind a square corner: :func:`sphflume.geometry.lattice.
    corner_fill`).
    Below rho0 (a ghost at the free surface, or dry) the density is rho0: a wall in tension
    would pull the water onto it.
    """

    rho0: float


@fast_role
def interacts_as_fluid(walls, kind_j):
    """Whether neighbour j enters the pressure, viscosity and continuity sums."""


@fast_role
def evolves_density(walls, kind_i):
    """Whether particle i integrates the continuity equation."""


@fast_role
def boundary_acceleration(walls, kind_j, dx, dz, du, dw, nx_j, nz_j, z_i):
    """Wall force per unit mass (ax, az) on fluid particle i from wall particle j.

    dx, dz = r_i - r_j; du, dw = v_i - v_j; (nx_j, nz_j) the wall's inward unit normal.
    """


@fast_role
def wall_pressure_term(walls, p_rho2_i, fluid_j):
    """P_i / rho_i^2 as fluid particle i's pressure term takes it against neighbour j
    (``fluid_j`` 1.0 for a fluid neighbour, 0.0 for a wall)."""


@fast_role
def reads_neighbour_kind(walls):
    """Whether :func:`wall_pressure_term` needs to know which neighbours are fluid."""


@fast_role
def dry_density_rate(walls, rho_i):
    """Density rate of a wall particle i with no fluid within its kernel support."""


@fast_role
def wall_reach2(walls):
    """Squared distance within which a wall particle exerts its wall force (0: no wall force).

    The repulsive force acts for psi < 2h and |xi| < db, so up to sqrt(4 h^2 + db^2): a little
    beyond the kernel support, and the neighbour search must reach that far.
    """


@interacts_as_fluid.implements(RepulsiveWalls)
def _repulsive_interacts(walls, kind_j):
    return kind_j == FLUID


@evolves_density.implements(RepulsiveWalls)
def _repulsive_density(walls, kind_i):
    return kind_i == FLUID


@boundary_acceleration.implements(RepulsiveWalls)
def _repulsive_force(walls, kind_j, dx, dz, du, dw, nx_j, nz_j, z_i):
    if kind_j == FLUID:
        return 0.0, 0.0
    psi = dx * nx_j + dz * nz_j
    q = psi / (2.0 * walls.h)
    xi = abs(dz * nx_j - dx * nz_j)
    if q <= 0.0 or q >= 1.0 or xi >= walls.db:
        return 0.0, 0.0
    depth = walls.still_water_level - z_i
    if depth <= 0.0:
        eps_z = 0.02
    elif depth <= walls.h0:
        eps_z = depth / walls.h0 + 0.02
    else:
        eps_z = 1.0
    u_perp = du * nx_j + dw * nz_j
    eps_u = min(1.0, 20.0 * abs(u_perp) / walls.c0) if u_perp < 0.0 else 0.0
    along = 0.5 * (1.0 + math.cos(math.pi * xi / walls.db))
    force = walls.A * (1.0 - q) / math.sqrt(q) * along * (eps_z + eps_u)
    return force * nx_j, force * nz_j


@dry_density_rate.implements(RepulsiveWalls)
def _repulsive_dry_rate(walls, rho_i):
    return 0.0  # repulsive walls carry no density


@wall_reach2.implements(RepulsiveWalls)
def _repulsive_reach2(walls):
    return 4.0 * walls.h * walls.h + walls.db * walls.db


@wall_reach2.implements(DynamicWalls)
@wall_reach2.implements(ModifiedDynamicWalls)
def _dynamic_reach2(walls):
    return 0.0


@interacts_as_fluid.implements(DynamicWalls)
@interacts_as_fluid.implements(ModifiedDynamicWalls)
def _dynamic_interacts(walls, kind_j):
    return True


@evolves_density.implements(DynamicWalls)
def _dynamic_density(walls, kind_i):
    return True


@boundary_acceleration.implements(DynamicWalls)
@boundary_acceleration.implements(ModifiedDynamicWalls)
def _dynamic_force(walls, kind_j, dx, dz, du, dw, nx_j, nz_j, z_i):
    return 0.0, 0.0


@wall_pressure_term.implements(RepulsiveWalls)
@wall_pressure_term.implements(DynamicWalls)
def _own_pressure(walls, p_rho2_i, fluid_j):
    return p_rho2_i


@reads_neighbour_kind.implements(RepulsiveWalls)
@reads_neighbour_kind.implements(DynamicWalls)
def _no_kind(walls):
    return False


@wall_pressure_term.implements(ModifiedDynamicWalls)
def _no_tension_against_a_wall(walls, p_rho2_i, fluid_j):
    # a fluid particle in tension (a thin sheet, a jet) would pull itself onto a wall whose
    # density, the water's beside it, is held at rho0: in Saville configuration 1 at dx 0.1 m
    # and c0 = 20 sqrt(gH) a sheet falling down the crest's back wall went through it. It does
    # not make these walls fit for a structure yet (docs/limitations.md)
    return fluid_j * p_rho2_i + (1.0 - fluid_j) * max(p_rho2_i, 0.0)


@reads_neighbour_kind.implements(ModifiedDynamicWalls)
def _reads_kind(walls):
    return True


@dry_density_rate.implements(DynamicWalls)
def _dynamic_dry_rate(walls, rho_i):
    return (walls.rho0 - rho_i) * walls.dry_rate


@evolves_density.implements(ModifiedDynamicWalls)
def _modified_density(walls, kind_i):
    return kind_i == FLUID  # a wall's density is mirrored from the fluid, not integrated


@dry_density_rate.implements(ModifiedDynamicWalls)
def _modified_dry_rate(walls, rho_i):
    return 0.0  # never asked: its density does not evolve


def mirrors_density(walls: object) -> bool:
    """Whether the walls' densities come from the fluid at their ghost nodes."""
    return isinstance(walls, ModifiedDynamicWalls)


def ghost_nodes(x, z, kind, nx, nz):
    """The ghost node of each wall and paddle particle of modified dynamic walls, r + (nx, nz)
    (:class:`ModifiedDynamicWalls`); NaN (no node) for every other particle."""

    wall = (kind == WALL) | (kind == PADDLE)  # not a retired particle
    qx = np.where(wall, x + nx, np.nan)
    qz = np.where(wall, z + nz, np.nan)
    return qx, qz
