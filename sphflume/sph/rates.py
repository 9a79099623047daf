"""The assembled neighbour loops: strain rate, momentum and continuity rates, density filters
(the passes that set densities are :mod:`sphflume.sph.density_passes`; the types the passes
share, :mod:`sphflume.sph.state`).

Every loop gathers over a CSR neighbour list (each particle sums its own neighbours in a fixed
order), so results do not depend on the thread count. Which physics runs is decided by the term
types in :class:`Physics` when numba compiles the loop; no feature flag is tested per pair.

What the pair loops do once per particle rather than once per pair: P/rho^2 and 1/rho come from
the equation-of-state pass. With SPS the rates pass also sums each particle's strain rate and
leaves the stress it implies for the next evaluation (one pair loop per evaluation, as
DualSPHysics does); a *fresh* evaluation first computes the stress of the present state in a
pass of its own, so that its result depends on the state alone. Neighbour numbers are read as
unsigned integers, which spares every gather numba's negative-index wrap-around.
"""

from __future__ import annotations

import math
from typing import NamedTuple

import numpy as np
from numba import njit, prange

from sphflume.geometry.lattice import FLUID
from sphflume.physics.density import density_diffusion, diffuses
from sphflume.physics.eos import pressure_and_sound_speed
from sphflume.physics.viscosity import (
    NoTurbulence,
    SPSTurbulence,
    sps_stress,
    uses_sound_speed,
    uses_strain_rate,
    viscous_acceleration,
)
from sphflume.physics.walls import (
    boundary_acceleration,
    dry_density_rate,
    evolves_density,
    interacts_as_fluid,
    reads_neighbour_kind,
    wall_pressure_term,
    wall_reach2,
)
from sphflume.runtime.threads import CHUNK_BLOCKS, scheduled

# registers the Shepard, MLS and mirror implementations of particle_pass before the driver compiles
from sphflume.sph import density_passes  # noqa: F401
from sphflume.sph.kernels import kernel_gradient_factor, support_radius
from sphflume.sph.state import (
    EquationOfStatePass,
    MirrorPass,
    MLSPass,
    Particles,
    Physics,
    Rates,
    RatesPass,
    ShepardPass,
    StrainRatePass,
    particle_pass,
)
from sphflume.sph.terms import FAST_MATH, fast_role

# Columns of ``Rates.packed``, which the equation-of-state pass fills: the rates pass gathers
# a neighbour's numbers from one row, a cache line or two, rather than from ten arrays, ten
# lines (a fifth off the rates pass in the LNEC flume's developed flow on one thread; the
# results are the same to the bit).
(
    PACKED_X, PACKED_Z, PACKED_U, PACKED_W, PACKED_MASS, PACKED_P_RHO2, PACKED_RHO,
    PACKED_SOUND, PACKED_INV_RHO, PACKED_FLUID,
) = range(10)  # fmt: skip


@fast_role
def sps_acceleration(
    turb, txx_i, txz_i, tzz_i, txx_j, txz_j, tzz_j, inv_rho_i, inv_rho_j, F, dx, dz, m_j
):
    """SPS stress divergence of pair ij: m_j (tau_i/rho_i^2 + tau_j/rho_j^2) . grad_i W_ij.

    txx.. are tau/rho; inv_rho = 1/rho.
    """


def _no_sps(turb, txx_i, txz_i, tzz_i, txx_j, txz_j, tzz_j, inv_rho_i, inv_rho_j, F, dx, dz, m_j):
    return 0.0, 0.0


def _sps(turb, txx_i, txz_i, tzz_i, txx_j, txz_j, tzz_j, inv_rho_i, inv_rho_j, F, dx, dz, m_j):
    # tau/rho is stored, so tau/rho^2 = (tau/rho) (1/rho)
    sxx = txx_i * inv_rho_i + txx_j * inv_rho_j
    sxz = txz_i * inv_rho_i + txz_j * inv_rho_j
    szz = tzz_i * inv_rho_i + tzz_j * inv_rho_j
    gx, gz = F * dx, F * dz
    return m_j * (sxx * gx + sxz * gz), m_j * (sxz * gx + szz * gz)


def _register_sps() -> None:

    sps_acceleration.implements(NoTurbulence)(_no_sps)
    sps_acceleration.implements(SPSTurbulence)(_sps)


_register_sps()


@particle_pass.implements(EquationOfStatePass)
def _equation_of_state(pass_, physics, particles, start, index, rates, first, last):
    x = particles.x
    z = particles.z
    u = particles.u
    w = particles.w
    rho = particles.rho
    m = particles.m
    kind = particles.kind
    p = rates.p
    c = rates.c
    p_rho2 = rates.p_rho2
    inv_rho = rates.inv_rho
    packed = rates.packed
    for i in range(first, last):
        p_i, c_i = pressure_and_sound_speed(physics.eos, rho[i])
        inv_rho_i = 1.0 / rho[i]
        p[i] = p_i
        c[i] = c_i
        # per particle, so that the pair loops multiply where they would divide
        p_rho2[i] = p_i * inv_rho_i * inv_rho_i  # P_i / rho_i^2
        inv_rho[i] = inv_rho_i
        packed[i, PACKED_X] = x[i]
        packed[i, PACKED_Z] = z[i]
        packed[i, PACKED_U] = u[i]
        packed[i, PACKED_W] = w[i]
        packed[i, PACKED_MASS] = m[i]
        packed[i, PACKED_P_RHO2] = p_rho2[i]
        packed[i, PACKED_RHO] = rho[i]
        packed[i, PACKED_SOUND] = c_i
        packed[i, PACKED_INV_RHO] = inv_rho_i
        packed[i, PACKED_FLUID] = 1.0 if kind[i] == FLUID else 0.0


@njit(cache=True, inline="always")
def _strain_rate(sums):
    """S_xx, S_xz, S_zz from the sums (du/dx, du/dz, dw/dx, dw/dz) of the SPH velocity
    gradient grad v_i = -sum_j (m_j/rho_j) v_ij (x) grad_i W_ij."""
    dudx, dudz, dwdx, dwdz = sums
    return dudx, 0.5 * (dudz + dwdx), dwdz


@particle_pass.implements(StrainRatePass)
def _strain_rate_stress(pass_, physics, particles, start, index, rates, first, last):
    """SPS stress tau/rho of every fluid particle from its SPH strain rate at the present state
    (the sums of the rates pass, alone)."""
    x = particles.x
    z = particles.z
    u = particles.u
    w = particles.w
    m = particles.m
    kind = particles.kind
    inv_rho = rates.inv_rho
    txx = rates.txx
    txz = rates.txz
    tzz = rates.tzz
    r_max = support_radius(physics.kernel)
    r2_max = r_max * r_max
    for i in range(first, last):
        dudx = dudz = dwdx = dwdz = 0.0
        if kind[i] == FLUID:
            x_i, z_i, u_i, w_i = x[i], z[i], u[i], w[i]
            for k in range(start[i], start[i + 1]):
                j = np.uint64(index[k])
                dx, dz = x_i - x[j], z_i - z[j]
                r2 = dx * dx + dz * dz
                if r2 >= r2_max or not interacts_as_fluid(physics.walls, kind[j]):
                    continue
                vF_j = m[j] * inv_rho[j] * kernel_gradient_factor(physics.kernel, math.sqrt(r2))
                du, dw = u_i - u[j], w_i - w[j]
                dudx -= vF_j * du * dx
                dudz -= vF_j * du * dz
                dwdx -= vF_j * dw * dx
                dwdz -= vF_j * dw * dz
        sxx, sxz, szz = _strain_rate((dudx, dudz, dwdx, dwdz))
        txx_i, txz_i, tzz_i = sps_stress(physics.turbulence, sxx, sxz, szz)
        txx[i] = txx_i
        txz[i] = txz_i
        tzz[i] = tzz_i


# Rows of the rates pass's pair buffer: what the gather of a particle's neighbours leaves for the
# pair arithmetic, which then reads contiguous memory and runs in SIMD lanes.
DX, DZ, DU, DW, MASS, P_RHO2, RHO, SOUND, INV_RHO, FLUID_J, TXX, TXZ, TZZ, MU = range(14)


PAIR_ROWS = 14


@particle_pass.implements(RatesPass)
def _momentum_continuity(pass_, physics, particles, start, index, rates, first, last):
    """Accelerations and density rates (DESIGN section 1, signs corrected):

    Dv_i/Dt = -sum_j m_j (P_i/rho_i^2 + P_j/rho_j^2 + Pi_ij) grad_i W_ij + viscous + SPS + walls + g
    Drho_i/Dt = sum_j m_j v_ij . grad_i W_ij (+ delta-SPH diffusion).
    mu_max_i = max_j |h v_ij . r_ij / (r_ij^2 + eta^2)| feeds the Monaghan-Kos timestep.
    With SPS, the strain rate of the same pairs gives the stress of the next evaluation
    (txx_next, ...); the SPS term here uses txx, ...

    Each particle's pairs are done in two loops: a gather of the neighbours' numbers (from
    their rows of ``rates.packed``, which the equation-of-state pass of this evaluation wrote)
    into the rows of a buffer (and the repulsive walls' force, which is no sum of kernel
    terms), then the arithmetic over the buffer with no branch: a pair outside the support, or
    one that does not interact as fluid, has F = 0 and so adds nothing. That second loop is
    what the compiler can vectorise; over the neighbour list itself it cannot.
    """
    x = particles.x
    z = particles.z
    u = particles.u
    w = particles.w
    rho = particles.rho
    kind = particles.kind
    nx = particles.nx
    nz = particles.nz
    c = rates.c
    p_rho2 = rates.p_rho2
    inv_rho = rates.inv_rho
    txx = rates.txx
    txz = rates.txz
    tzz = rates.tzz
    txx_next = rates.txx_next
    txz_next = rates.txz_next
    tzz_next = rates.tzz_next
    packed = rates.packed
    ax_out = rates.ax
    az_out = rates.az
    drho_out = rates.drho
    mu_max_out = rates.mu_max
    r_max = support_radius(physics.kernel)
    r2_max = r_max * r_max
    wall_r2 = wall_reach2(physics.walls)
    # what the terms read of a neighbour beyond its position, velocity, mass, P/rho^2 and
    # density (compile-time constants: a scene gathers only what its terms use)
    strain = uses_strain_rate(physics.turbulence)
    sound = uses_sound_speed(physics.viscosity)
    diffusion = diffuses(physics.diffusion)
    kinds = reads_neighbour_kind(physics.walls)
    most = 0
    for i in range(first, last):
        most = max(most, start[i + 1] - start[i])
    pairs = np.empty((PAIR_ROWS, most))
    pdx, pdz, pdu, pdw = pairs[DX], pairs[DZ], pairs[DU], pairs[DW]
    pm, pp, prho, pc, pinv = pairs[MASS], pairs[P_RHO2], pairs[RHO], pairs[SOUND], pairs[INV_RHO]
    pfluid, pxx, pxz, pzz, pmu = pairs[FLUID_J], pairs[TXX], pairs[TXZ], pairs[TZZ], pairs[MU]
    outside = 2.0 * r_max  # where a pair that must add nothing is put
    for i in range(first, last):
        moves = kind[i] == FLUID
        ax = az = drho = mu_max = 0.0
        dudx = dudz = dwdx = dwdz = 0.0
        if moves or evolves_density(physics.walls, kind[i]):
            x_i, z_i, u_i, w_i, rho_i = x[i], z[i], u[i], w[i], rho[i]
            c_i, p_rho2_i, inv_rho_i = c[i], p_rho2[i], inv_rho[i]
            txx_i, txz_i, tzz_i = txx[i], txz[i], tzz[i]
            first_pair = start[i]
            count = start[i + 1] - first_pair
            fluid_mask = diffusion or kinds or not moves
            for k in range(count):
                j = np.uint64(index[first_pair + k])
                dx, dz = x_i - packed[j, PACKED_X], z_i - packed[j, PACKED_Z]
                du, dw = u_i - packed[j, PACKED_U], w_i - packed[j, PACKED_W]
                if not interacts_as_fluid(physics.walls, kind[j]):
                    if moves and dx * dx + dz * dz < wall_r2:
                        bx, bz = boundary_acceleration(
                            physics.walls, kind[j], dx, dz, du, dw, nx[j], nz[j], z_i
                        )
                        ax += bx
                        az += bz
                    dx = outside
                pdx[k], pdz[k], pdu[k], pdw[k] = dx, dz, du, dw
                pm[k], pp[k] = packed[j, PACKED_MASS], packed[j, PACKED_P_RHO2]
                prho[k], pinv[k] = packed[j, PACKED_RHO], packed[j, PACKED_INV_RHO]
                if sound:
                    pc[k] = packed[j, PACKED_SOUND]
                if fluid_mask:
                    pfluid[k] = packed[j, PACKED_FLUID]
                if strain:
                    pxx[k], pxz[k], pzz[k] = txx[j], txz[j], tzz[j]
            if moves:
                for k in range(count):
                    dx, dz, du, dw = pdx[k], pdz[k], pdu[k], pdw[k]
                    m_j, rho_j = pm[k], prho[k]
                    r2 = dx * dx + dz * dz
                    inside = r2 < r2_max
                    F = kernel_gradient_factor(physics.kernel, math.sqrt(r2)) if inside else 0.0
                    volume_j = m_j * pinv[k]
                    vr = du * dx + dw * dz
                    drho += m_j * vr * F
                    # fluid-fluid only: a wall's density continues the hydrostatic profile
                    # below the bed, which diffusion would smear into the fluid
                    if diffusion:
                        drho += pfluid[k] * density_diffusion(
                            physics.diffusion, rho_i, rho_j, dz, F, volume_j
                        )
                    mu = abs(physics.h * vr / (r2 + physics.eta2))
                    pmu[k] = mu if inside else 0.0
                    # m_j (P_i/rho_i^2 + P_j/rho_j^2) F_ij
                    # (pfluid is gathered only where the walls read it, ``kinds``)
                    p_term_i = wall_pressure_term(physics.walls, p_rho2_i, pfluid[k])
                    pressure_ij = m_j * (p_term_i + pp[k]) * F
                    c_j = pc[k] if sound else 0.0
                    vx, vz = viscous_acceleration(
                        physics.viscosity, du, dw, dx, dz, r2, F, rho_i, rho_j, c_i, c_j, m_j
                    )
                    ax += -pressure_ij * dx + vx
                    az += -pressure_ij * dz + vz
                    if strain:
                        sx, sz = sps_acceleration(
                            physics.turbulence,
                            txx_i,
                            txz_i,
                            tzz_i,
                            pxx[k],
                            pxz[k],
                            pzz[k],
                            inv_rho_i,
                            pinv[k],
                            F,
                            dx,
                            dz,
                            m_j,
                        )
                        ax += sx
                        az += sz
                        vF_j = volume_j * F
                        dudx -= vF_j * du * dx
                        dudz -= vF_j * du * dz
                        dwdx -= vF_j * dw * dx
                        dwdz -= vF_j * dw * dz
                ax += physics.gx
                az += physics.gz
            else:
                # a wall's density answers the fluid only (Crespo et al. 2007; DualSPHysics has
                # no wall-wall pairs): a paddle sliding over the bed would otherwise compress
                # both with no fluid involved
                wet = 0.0
                for k in range(count):
                    dx, dz, du, dw = pdx[k], pdz[k], pdu[k], pdw[k]
                    r2 = dx * dx + dz * dz
                    inside = r2 < r2_max
                    F = kernel_gradient_factor(physics.kernel, math.sqrt(r2)) if inside else 0.0
                    vr = du * dx + dw * dz
                    drho += pfluid[k] * pm[k] * vr * F
                    wet += pfluid[k] if inside else 0.0
                    mu = abs(physics.h * vr / (r2 + physics.eta2))
                    pmu[k] = mu if inside else 0.0
                if wet == 0.0:
                    drho = dry_density_rate(physics.walls, rho_i)
            for k in range(count):
                mu_max = max(mu_max, pmu[k])
        ax_out[i] = ax
        az_out[i] = az
        drho_out[i] = drho
        mu_max_out[i] = mu_max
        if strain:
            sxx, sxz, szz = _strain_rate((dudx, dudz, dwdx, dwdz))
            txx_i, txz_i, tzz_i = sps_stress(physics.turbulence, sxx, sxz, szz)
            txx_next[i] = txx_i
            txz_next[i] = txz_i
            tzz_next[i] = tzz_i


# Particles per task of the parallel driver: enough to amortise a task's taking its arrays out of
# their tuples, few enough to leave hundreds of tasks to balance between threads.
BLOCK = 64


@njit(parallel=True, cache=True, fastmath=FAST_MATH, error_model="numpy")
def _for_each_particle(
    pass_,
    kernel,
    eos,
    viscosity,
    turbulence,
    walls,
    diffusion,
    h,
    eta2,
    gx,
    gz,
    particles,
    start,
    index,
    rates,
):
    # The terms arrive one by one and Physics is rebuilt inside the loop: numba's parallel
    # lowering cannot pass a tuple nested in a tuple into the loop body. The pass itself is a
    # call, not inlined: its writes through tuple attributes would be dropped in a prange body.
    n = particles.x.size
    for block in prange((n + BLOCK - 1) // BLOCK):
        physics = Physics(kernel, eos, viscosity, turbulence, walls, diffusion, h, eta2, gx, gz)
        first = block * BLOCK
        last = min(first + BLOCK, n)
        particle_pass(pass_, physics, particles, start, index, rates, first, last)


_scheduled_for_each_particle = scheduled(CHUNK_BLOCKS, _for_each_particle)


def run_pass(
    pass_: NamedTuple, physics: Physics, particles: Particles, start, index, rates: Rates
) -> None:
    """Run one pass over all particles in parallel."""
    _scheduled_for_each_particle(pass_, *physics, particles, start, index, rates)


def equation_of_state(physics: Physics, particles: Particles, rates: Rates) -> None:
    """Pressure and sound speed of every particle (no neighbours needed)."""
    empty = np.zeros(1, dtype=np.int64)
    run_pass(EquationOfStatePass(), physics, particles, empty, empty.astype(np.int32), rates)


def filter_density(
    pass_: NamedTuple, physics: Physics, particles: Particles, start, index, rates: Rates
) -> None:
    """Re-initialise the fluid densities by a filter pass (ShepardPass or MLSPass)."""
    run_pass(pass_, physics, particles, start, index, rates)
    particles.rho[:] = rates.rho_filtered


def shepard_filter(physics: Physics, particles: Particles, start, index, rates: Rates) -> None:
    """Re-initialise the density of every particle that carries one by the Shepard filter."""
    filter_density(ShepardPass(), physics, particles, start, index, rates)


def mls_filter(physics: Physics, particles: Particles, start, index, rates: Rates) -> None:
    """Re-initialise the fluid densities by the first-order MLS filter."""
    filter_density(MLSPass(), physics, particles, start, index, rates)


def evaluate_rates(
    physics: Physics,
    particles: Particles,
    start: np.ndarray,
    index: np.ndarray,
    rates: Rates,
    *,
    fresh: bool = True,
    ghosts: tuple[np.ndarray, np.ndarray] | None = None,
) -> Rates:
    """One force evaluation: EOS, momentum and continuity (one pair loop) into ``rates``;
    first, with modified dynamic walls, their densities (:class:`MirrorPass`) from the ghost
    list ``ghosts`` (start, index).

    With SPS the stress in ``rates.txx, ...`` is that of the previous evaluation, and this one
    finds the stress of the present state for the next: the returned Rates hold it as their
    ``txx, ...`` (the arrays swap roles, nothing is copied). ``fresh`` first computes the
    present stress in a pass of its own, so that the rates depend on the state alone (the
    first evaluation of a run, and wherever a checkpoint may be taken).
    """
    if ghosts is not None:
        run_pass(MirrorPass(), physics, particles, *ghosts, rates)
    run_pass(EquationOfStatePass(), physics, particles, start, index, rates)
    if not uses_strain_rate(physics.turbulence):
        run_pass(RatesPass(), physics, particles, start, index, rates)
        return rates
    if fresh:
        run_pass(StrainRatePass(), physics, particles, start, index, rates)
    run_pass(RatesPass(), physics, particles, start, index, rates)
    return rates._replace(
        txx=rates.txx_next,
        txz=rates.txz_next,
        tzz=rates.tzz_next,
        txx_next=rates.txx,
        txz_next=rates.txz,
        tzz_next=rates.tzz,
    )
