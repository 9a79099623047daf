"""The assembled neighbour loops: strain rate, momentum and continuity rates, density filters.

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
from typing import Any, NamedTuple

import numpy as np
from numba import njit, prange

from sphflume.geometry.lattice import FLUID, PADDLE, WALL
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
from sphflume.sph.kernels import kernel_gradient_factor, kernel_value, support_radius
from sphflume.sph.terms import FAST_MATH, fast_role


class Physics(NamedTuple):
    """The terms of a scene (each a NamedTuple whose type selects its code) and gravity."""

    kernel: Any
    eos: Any
    viscosity: Any
    turbulence: Any
    walls: Any
    diffusion: Any
    h: float
    eta2: float
    gx: float
    gz: float


class Particles(NamedTuple):
    """Particle arrays (structure of arrays). Wall normals are zero for fluid particles."""

    x: np.ndarray
    z: np.ndarray
    u: np.ndarray
    w: np.ndarray
    rho: np.ndarray
    m: np.ndarray
    kind: np.ndarray
    nx: np.ndarray
    nz: np.ndarray


class Rates(NamedTuple):
    """Time derivatives, the per-particle numbers the timestep needs (p, c, mu_max), the SPS
    stress tau/rho (txx, txz, tzz) that the rates use and the one the rates pass found for the
    next evaluation (txx_next, ...), the Shepard density, the per-particle factors of the
    pair loops (p_rho2 = P/rho^2, inv_rho = 1/rho), and ``packed``: what the rates pass reads
    of a neighbour, a row per particle (:data:`PACKED_COLUMNS`)."""

    ax: np.ndarray
    az: np.ndarray
    drho: np.ndarray
    p: np.ndarray
    c: np.ndarray
    mu_max: np.ndarray
    txx: np.ndarray
    txz: np.ndarray
    tzz: np.ndarray
    rho_filtered: np.ndarray
    p_rho2: np.ndarray
    inv_rho: np.ndarray
    txx_next: np.ndarray
    txz_next: np.ndarray
    tzz_next: np.ndarray
    packed: np.ndarray


# Columns of ``Rates.packed``, which the equation-of-state pass fills: the rates pass gathers
# a neighbour's numbers from one row, a cache line or two, rather than from ten arrays, ten
# lines (a fifth off the rates pass in the LNEC flume's developed flow on one thread; the
# results are the same to the bit).
(
    PACKED_X, PACKED_Z, PACKED_U, PACKED_W, PACKED_MASS, PACKED_P_RHO2, PACKED_RHO,
    PACKED_SOUND, PACKED_INV_RHO, PACKED_FLUID,
) = range(10)  # fmt: skip
PACKED_COLUMNS = 10


def allocate_rates(n: int) -> Rates:
    arrays = {name: np.zeros(n) for name in Rates._fields}
    arrays["packed"] = np.zeros((n, PACKED_COLUMNS))
    return Rates(**arrays)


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


class EquationOfStatePass(NamedTuple):
    """Pressure, sound speed, P/rho^2 and 1/rho of every particle from its density; and the
    particle's row of ``rates.packed``."""


class StrainRatePass(NamedTuple):
    """SPS stress tau/rho of the present state, for a fresh evaluation (runs only when the
    scene has SPS turbulence)."""


class RatesPass(NamedTuple):
    """Momentum and continuity rates; with SPS also the stress for the next evaluation."""


class ShepardPass(NamedTuple):
    """Shepard-filtered density into ``rates.rho_filtered``."""


class MLSPass(NamedTuple):
    """Moving-least-squares (first-order) filtered density into ``rates.rho_filtered``."""


class MirrorPass(NamedTuple):
    """Modified dynamic walls' densities from the fluid at their ghost nodes, into
    ``particles.rho`` (runs only when the scene has such walls)."""


@fast_role
def particle_pass(pass_, physics, particles, start, index, rates, first, last):
    """Do one pass's work for particles first <= i < last (the serial kernel under the parallel
    driver).

    The neighbour list may hold pairs farther apart than the kernel support (a list built with a
    skin, see :class:`sphflume.sph.neighbours.VerletList`): every pair loop skips them by the one
    test r_ij^2 < (2h)^2, so the sums are those of a list of radius 2h exactly.

    Each implementation takes its arrays out of the tuples once, before its loop over particles:
    a take is an atomic reference count shared by all threads, too dear to pay per particle.
    """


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


@particle_pass.implements(ShepardPass)
def _shepard_density(pass_, physics, particles, start, index, rates, first, last):
    """Shepard filter of fluid densities: rho_i = sum_j m_j W_ij / sum_j (m_j/rho_j) W_ij over
    the fluid particles j, i included.

    Wall particles, dynamic ones too, are left out of the sums and their densities to
    continuity. Under waves a dynamic wall's particles are denser than the fluid beside them
    (about 1 kg/m^3 at the Saville flume's bed); averaged into the fluid at every filtering,
    that excess spread up through the water column and swelled it, 5-14 % in deep water over
    100 s (docs/validation/water_swelling.md); with the fluid alone in the sums it keeps its
    packing within 1 %, as with delta-SPH."""
    x = particles.x
    z = particles.z
    rho = particles.rho
    m = particles.m
    kind = particles.kind
    rho_filtered = rates.rho_filtered
    r_max = support_radius(physics.kernel)
    r2_max = r_max * r_max
    w0 = kernel_value(physics.kernel, 0.0)
    for i in range(first, last):
        if kind[i] != FLUID:
            rho_filtered[i] = rho[i]
            continue
        mass = m[i] * w0
        volume = m[i] / rho[i] * w0
        for k in range(start[i], start[i + 1]):
            j = np.uint64(index[k])
            dx, dz = x[i] - x[j], z[i] - z[j]
            r2 = dx * dx + dz * dz
            if r2 >= r2_max or kind[j] != FLUID:
                continue
            wij = kernel_value(physics.kernel, math.sqrt(r2))
            mass += m[j] * wij
            volume += m[j] / rho[j] * wij
        rho_filtered[i] = mass / volume


# Below this det(A) / A_00^3 (A the MLS moment matrix, offsets in units of h) a particle's
# neighbours are too nearly on a line to fit a plane through (a jet one particle thick, a lone
# droplet: 0 for a straight row); it falls back to the Shepard weight. On a square lattice it
# is 0.07-0.15 inside the fluid (Wendland C2 at h = 1.3-2 dx, cubic spline, quadratic), half
# that on a flat surface and 0.015-0.03 at a corner.
MLS_SINGULAR = 1e-3


@njit(cache=True, inline="always")
def _plane_moments(kernel, x, z, rho, m, kind, index, first, last, x0, z0, inv_h, r2_max):
    """The moments of :func:`_linear_fit` about (x0, z0) over the fluid particles j of
    ``index[first:last]`` within the support: A = sum_j (m_j/rho_j) W (1, s)(1, s)^T and
    (m0, m1, m2) = sum_j m_j W (1, s), s = (r0 - r_j) / h; and the least and the largest of
    their densities."""
    a00 = a01 = a02 = a11 = a12 = a22 = 0.0
    m0 = m1 = m2 = 0.0
    lowest, highest = np.inf, -np.inf
    for k in range(first, last):
        j = np.uint64(index[k])
        dx, dz = x0 - x[j], z0 - z[j]
        r2 = dx * dx + dz * dz
        if r2 >= r2_max or kind[j] != FLUID:
            continue
        wij = kernel_value(kernel, math.sqrt(r2))
        sx, sz = dx * inv_h, dz * inv_h
        vw = m[j] / rho[j] * wij
        mw = m[j] * wij
        a00 += vw
        a01 += vw * sx
        a02 += vw * sz
        a11 += vw * sx * sx
        a12 += vw * sx * sz
        a22 += vw * sz * sz
        m0 += mw
        m1 += mw * sx
        m2 += mw * sz
        lowest = min(lowest, rho[j])
        highest = max(highest, rho[j])
    return a00, a01, a02, a11, a12, a22, m0, m1, m2, lowest, highest


@njit(cache=True, inline="always")
def _linear_fit(a00, a01, a02, a11, a12, a22, m0, m1, m2):
    """(b0, b1, b2) of the weighted least-squares plane rho = b0 + b1 s_x + b2 s_z through the
    neighbours' densities: A b = (m0, m1, m2) with the symmetric moment matrix A = (a..) (see
    :func:`_mls_density`). Where A is near singular (:data:`MLS_SINGULAR`), the Shepard value
    b0 = m0 / a00 and no slope."""
    c00 = a11 * a22 - a12 * a12
    c01 = a02 * a12 - a01 * a22
    c02 = a01 * a12 - a02 * a11
    det = a00 * c00 + a01 * c01 + a02 * c02
    if det <= MLS_SINGULAR * a00 * a00 * a00:
        return m0 / a00, 0.0, 0.0
    c11 = a00 * a22 - a02 * a02
    c12 = a01 * a02 - a00 * a12
    c22 = a00 * a11 - a01 * a01
    b0 = (c00 * m0 + c01 * m1 + c02 * m2) / det
    b1 = (c01 * m0 + c11 * m1 + c12 * m2) / det
    b2 = (c02 * m0 + c12 * m1 + c22 * m2) / det
    return b0, b1, b2


@particle_pass.implements(MLSPass)
def _mls_density(pass_, physics, particles, start, index, rates, first, last):
    """MLS filter of fluid densities (Dilts 1999; Colagrossi & Landrini 2003, SPHysics's other
    filter): rho_i = sum_j m_j W_ij^MLS with W_ij^MLS = (b0 + b1 x_ij + b2 z_ij) W_ij and
    A b = (1, 0, 0), A = sum_j (m_j/rho_j) W_ij (1, x_ij, z_ij)(1, x_ij, z_ij)^T over the fluid
    particles j, i included (walls left out, as in the Shepard filter). It reproduces a
    density linear in x and z exactly, also where the kernel is cut by the free surface or a
    wall, so that it leaves the hydrostatic density of still water alone; the Shepard filter,
    exact for a uniform density only, raises a surface particle's density to its neighbours'
    mean below it, and the pressure that gives lifts the surface a little at each filtering
    (docs/validation/still_water_level.md)."""
    x = particles.x
    z = particles.z
    rho = particles.rho
    m = particles.m
    kind = particles.kind
    rho_filtered = rates.rho_filtered
    r_max = support_radius(physics.kernel)
    r2_max = r_max * r_max
    inv_h = 1.0 / physics.h
    w0 = kernel_value(physics.kernel, 0.0)
    for i in range(first, last):
        if kind[i] != FLUID:
            rho_filtered[i] = rho[i]
            continue
        a00, a01, a02, a11, a12, a22, m0, m1, m2, _, _ = _plane_moments(
            physics.kernel, x, z, rho, m, kind, index, start[i], start[i + 1], x[i], z[i],
            inv_h, r2_max,
        )  # fmt: skip
        a00 += m[i] / rho[i] * w0  # i itself, at no offset
        m0 += m[i] * w0
        rho_filtered[i] = _linear_fit(a00, a01, a02, a11, a12, a22, m0, m1, m2)[0]


# How far beyond the ghost node's value a wall's density may be continued, in units of the
# spread of the densities it was fitted to. The spread of a hydrostatic profile over the
# ghost's support is its slope times the support's height, which the continuation over twice
# a wall particle's depth never exceeds by half. Unbounded, the continuation over up to 7 dx
# gave walls at a structure's face and crest 1.37 rho0 (Saville configuration 1, dx 0.1 m;
# likely a plane barely determined across a sheet of water a few particles thick).
MIRROR_REACH = 2.0


@particle_pass.implements(MirrorPass)
def _mirrored_density(pass_, physics, particles, start, index, rates, first, last):
    """Modified dynamic walls (English et al. 2022): the density of each wall particle b from
    the fluid near its ghost node g = r_b + (nx_b, nz_b) (``start, index``: the ghost list,
    :class:`sphflume.sph.neighbours.FollowingPointList`). The fluid's density is fitted about
    g by the first-order MLS plane of :func:`_mls_density` (exact for the hydrostatic
    profile, also where the kernel is cut by the free surface) and continued to b along the
    plane's slope: rho_b = rho_g + (r_b - r_g) . grad rho. English et al. correct the kernel
    sums with its gradients instead; both reproduce a linear density. A ghost node with no
    fluid (a dry wall), or a density below rho0, gives rho0; rho_g is kept within the
    densities it was fitted to, and rho_b within :data:`MIRROR_REACH` times their spread of
    it."""
    x = particles.x
    z = particles.z
    rho = particles.rho
    m = particles.m
    kind = particles.kind
    nx = particles.nx
    nz = particles.nz
    r_max = support_radius(physics.kernel)
    r2_max = r_max * r_max
    inv_h = 1.0 / physics.h
    rho0 = physics.walls.rho0
    for i in range(first, last):
        if kind[i] != WALL and kind[i] != PADDLE:
            continue
        a00, a01, a02, a11, a12, a22, m0, m1, m2, lowest, highest = _plane_moments(
            physics.kernel, x, z, rho, m, kind, index, start[i], start[i + 1], x[i] + nx[i],
            z[i] + nz[i], inv_h, r2_max,
        )  # fmt: skip
        if a00 == 0.0:
            rho[i] = rho0
            continue
        rho_g, slope_x, slope_z = _linear_fit(a00, a01, a02, a11, a12, a22, m0, m1, m2)
        rho_g = min(max(rho_g, lowest), highest)
        # the plane's offsets are r_g - r_j in units of h: r_g - r_b = (nx, nz)
        rho_b = rho_g + (slope_x * nx[i] + slope_z * nz[i]) * inv_h
        rho[i] = max(rho0, min(rho_b, rho_g + MIRROR_REACH * (highest - lowest)))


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
