"""The assembled neighbour loops: strain rate, momentum and continuity rates, Shepard filter.

Every loop gathers over a CSR neighbour list (each particle sums its own neighbours in a fixed
order), so results do not depend on the thread count. Which physics runs is decided by the term
types in :class:`Physics` when numba compiles the loop; no feature flag is tested per pair.
"""

from __future__ import annotations

import math
from typing import Any, NamedTuple

import numpy as np
from numba import njit, prange

from sphflume.physics.density import density_diffusion
from sphflume.physics.eos import pressure, sound_speed
from sphflume.physics.viscosity import sps_stress, uses_strain_rate, viscous_acceleration
from sphflume.physics.walls import boundary_acceleration, evolves_density, interacts_as_fluid
from sphflume.sph.kernels import kernel_gradient_factor, kernel_value
from sphflume.sph.terms import role

FLUID = 0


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
    """Time derivatives and per-particle numbers the timestep needs."""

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


def allocate_rates(n: int) -> Rates:
    return Rates(*(np.zeros(n) for _ in Rates._fields))


@role
def sps_acceleration(turb, txx_i, txz_i, tzz_i, txx_j, txz_j, tzz_j, rho_i, rho_j, F, dx, dz, m_j):
    """SPS stress divergence of pair ij: m_j (tau_i/rho_i^2 + tau_j/rho_j^2) . grad_i W_ij."""


def _no_sps(turb, txx_i, txz_i, tzz_i, txx_j, txz_j, tzz_j, rho_i, rho_j, F, dx, dz, m_j):
    return 0.0, 0.0


def _sps(turb, txx_i, txz_i, tzz_i, txx_j, txz_j, tzz_j, rho_i, rho_j, F, dx, dz, m_j):
    # tau/rho is stored, so tau/rho^2 = (tau/rho)/rho
    sxx = txx_i / rho_i + txx_j / rho_j
    sxz = txz_i / rho_i + txz_j / rho_j
    szz = tzz_i / rho_i + tzz_j / rho_j
    gx, gz = F * dx, F * dz
    return m_j * (sxx * gx + sxz * gz), m_j * (sxz * gx + szz * gz)


def _register_sps() -> None:
    from sphflume.physics.viscosity import NoTurbulence, SPSTurbulence

    sps_acceleration.implements(NoTurbulence)(_no_sps)
    sps_acceleration.implements(SPSTurbulence)(_sps)


_register_sps()


class EquationOfStatePass(NamedTuple):
    """Pressure and sound speed of every particle from its density."""


class StrainRatePass(NamedTuple):
    """SPS stress from the strain rate (runs only when the scene has SPS turbulence)."""


class RatesPass(NamedTuple):
    """Momentum and continuity rates."""


class ShepardPass(NamedTuple):
    """Shepard-filtered density into ``rates.rho_filtered``."""


@role(inline="always")
def particle_pass(pass_, physics, particles, start, index, rates, i):
    """Do one pass's work for particle i (the serial kernel under the parallel driver)."""


@particle_pass.implements(EquationOfStatePass)
def _equation_of_state_i(pass_, physics, particles, start, index, rates, i):
    rates.p[i] = pressure(physics.eos, particles.rho[i])
    rates.c[i] = sound_speed(physics.eos, particles.rho[i])


@particle_pass.implements(StrainRatePass)
def _strain_rate_stress_i(pass_, physics, particles, start, index, rates, i):
    """SPS stress tau/rho of a fluid particle from its SPH strain rate.

    grad v_i = -sum_j (m_j/rho_j) v_ij (x) grad_i W_ij; S = (grad v + grad v^T)/2.
    """
    x, z, u, w = particles.x, particles.z, particles.u, particles.w
    dudx = dudz = dwdx = dwdz = 0.0
    if particles.kind[i] == FLUID:
        for k in range(start[i], start[i + 1]):
            j = index[k]
            if not interacts_as_fluid(physics.walls, particles.kind[j]):
                continue
            dx, dz = x[i] - x[j], z[i] - z[j]
            F = kernel_gradient_factor(physics.kernel, math.sqrt(dx * dx + dz * dz))
            v_j = particles.m[j] / particles.rho[j]
            du, dw = u[i] - u[j], w[i] - w[j]
            dudx -= v_j * du * F * dx
            dudz -= v_j * du * F * dz
            dwdx -= v_j * dw * F * dx
            dwdz -= v_j * dw * F * dz
    txx, txz, tzz = sps_stress(physics.turbulence, dudx, 0.5 * (dudz + dwdx), dwdz)
    rates.txx[i] = txx
    rates.txz[i] = txz
    rates.tzz[i] = tzz


@particle_pass.implements(RatesPass)
def _momentum_continuity_i(pass_, physics, particles, start, index, rates, i):
    """Accelerations and density rates (DESIGN section 1, signs corrected):

    Dv_i/Dt = -sum_j m_j (P_i/rho_i^2 + P_j/rho_j^2 + Pi_ij) grad_i W_ij + viscous + SPS + walls + g
    Drho_i/Dt = sum_j m_j v_ij . grad_i W_ij (+ delta-SPH diffusion).
    mu_max_i = max_j |h v_ij . r_ij / (r_ij^2 + eta^2)| feeds the Monaghan-Kos timestep.
    """
    x, z, u, w, rho, m = (
        particles.x,
        particles.z,
        particles.u,
        particles.w,
        particles.rho,
        particles.m,
    )
    kind, p, c = particles.kind, rates.p, rates.c
    moves = kind[i] == FLUID
    ax = az = drho = mu_max = 0.0
    if moves or evolves_density(physics.walls, kind[i]):
        rho_i = rho[i]
        p_i = p[i] / (rho_i * rho_i)
        for k in range(start[i], start[i + 1]):
            j = index[k]
            dx, dz = x[i] - x[j], z[i] - z[j]
            du, dw = u[i] - u[j], w[i] - w[j]
            r2 = dx * dx + dz * dz
            if interacts_as_fluid(physics.walls, kind[j]):
                F = kernel_gradient_factor(physics.kernel, math.sqrt(r2))
                rho_j = rho[j]
                vr = du * dx + dw * dz
                drho += m[j] * vr * F
                if moves and kind[j] == FLUID:
                    # fluid-fluid only: a wall's density continues the hydrostatic profile
                    # below the bed, which diffusion would smear into the fluid
                    drho += density_diffusion(
                        physics.diffusion, rho_i, rho_j, dz, F, m[j] / rho_j
                    )
                mu_max = max(mu_max, abs(physics.h * vr / (r2 + physics.eta2)))
                if moves:
                    pressure_ij = m[j] * (p_i + p[j] / (rho_j * rho_j)) * F
                    vx, vz = viscous_acceleration(
                        physics.viscosity, du, dw, dx, dz, r2, F, rho_i, rho_j, c[i], c[j], m[j]
                    )
                    sx, sz = sps_acceleration(
                        physics.turbulence,
                        rates.txx[i],
                        rates.txz[i],
                        rates.tzz[i],
                        rates.txx[j],
                        rates.txz[j],
                        rates.tzz[j],
                        rho_i,
                        rho_j,
                        F,
                        dx,
                        dz,
                        m[j],
                    )
                    ax += -pressure_ij * dx + vx + sx
                    az += -pressure_ij * dz + vz + sz
            elif moves:
                bx, bz = boundary_acceleration(
                    physics.walls, kind[j], dx, dz, du, dw, particles.nx[j], particles.nz[j], z[i]
                )
                ax += bx
                az += bz
        if moves:
            ax += physics.gx
            az += physics.gz
    rates.ax[i] = ax
    rates.az[i] = az
    rates.drho[i] = drho
    rates.mu_max[i] = mu_max


@particle_pass.implements(ShepardPass)
def _shepard_density_i(pass_, physics, particles, start, index, rates, i):
    """Shepard filter of fluid densities: rho_i = sum_j m_j W_ij / sum_j (m_j/rho_j) W_ij, j
    including i. Wall densities are left to continuity: averaging them with the fluid's would
    lower the pressure that holds the fluid back."""
    x, z, rho, m, kind = particles.x, particles.z, particles.rho, particles.m, particles.kind
    if kind[i] != FLUID:
        rates.rho_filtered[i] = rho[i]
        return
    w0 = kernel_value(physics.kernel, 0.0)
    mass = m[i] * w0
    volume = m[i] / rho[i] * w0
    for k in range(start[i], start[i + 1]):
        j = index[k]
        if not interacts_as_fluid(physics.walls, kind[j]):
            continue
        dx, dz = x[i] - x[j], z[i] - z[j]
        wij = kernel_value(physics.kernel, math.sqrt(dx * dx + dz * dz))
        mass += m[j] * wij
        volume += m[j] / rho[j] * wij
    rates.rho_filtered[i] = mass / volume


# Particles per task of the parallel driver. Each task takes the ~30 arrays it reads out of their
# tuples, and each take is an atomic reference count on a counter shared by all threads: per
# particle that cost more than the particle's own arithmetic. 64 particles amortise it and still
# leave hundreds of tasks to balance between threads.
BLOCK = 64


@njit(cache=True)
def _pass_over_block(pass_, physics, particles, start, index, rates, first, last):
    # a serial loop: the pass is inlined here, where writes through tuple attributes are safe
    for i in range(first, last):
        particle_pass(pass_, physics, particles, start, index, rates, i)


@njit(parallel=True, cache=True)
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
    # lowering cannot pass a tuple nested in a tuple into the loop body.
    n = particles.x.size
    for block in prange((n + BLOCK - 1) // BLOCK):
        physics = Physics(kernel, eos, viscosity, turbulence, walls, diffusion, h, eta2, gx, gz)
        first = block * BLOCK
        _pass_over_block(
            pass_, physics, particles, start, index, rates, first, min(first + BLOCK, n)
        )


def run_pass(
    pass_: NamedTuple, physics: Physics, particles: Particles, start, index, rates: Rates
) -> None:
    """Run one pass over all particles in parallel."""
    _for_each_particle(pass_, *physics, particles, start, index, rates)


def equation_of_state(physics: Physics, particles: Particles, rates: Rates) -> None:
    """Pressure and sound speed of every particle (no neighbours needed)."""
    empty = np.zeros(1, dtype=np.int64)
    run_pass(EquationOfStatePass(), physics, particles, empty, empty.astype(np.int32), rates)


def shepard_filter(physics: Physics, particles: Particles, start, index, rates: Rates) -> None:
    """Re-initialise the density of every particle that carries one by the Shepard filter."""
    run_pass(ShepardPass(), physics, particles, start, index, rates)
    particles.rho[:] = rates.rho_filtered


def evaluate_rates(
    physics: Physics, particles: Particles, start: np.ndarray, index: np.ndarray, rates: Rates
) -> None:
    """One force evaluation: EOS, SPS stress (if the scene has it), momentum and continuity."""
    run_pass(EquationOfStatePass(), physics, particles, start, index, rates)
    if uses_strain_rate_py(physics.turbulence):
        run_pass(StrainRatePass(), physics, particles, start, index, rates)
    run_pass(RatesPass(), physics, particles, start, index, rates)


def uses_strain_rate_py(turbulence: Any) -> bool:
    """Whether the strain-rate pass must run (decided in Python, once per evaluation)."""
    return bool(uses_strain_rate.implementations[type(turbulence)](turbulence))
