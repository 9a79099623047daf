"""The passes that set densities from the neighbours: the Shepard filter, the first-order moving-
least-squares filter and the modified dynamic walls' mirrored densities (a fit at each wall
particle's ghost node).
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from sphflume.geometry.lattice import FLUID, PADDLE, WALL
from sphflume.sph.kernels import kernel_value, support_radius
from sphflume.sph.state import MirrorPass, MLSPass, ShepardPass, particle_pass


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
