"""What the neighbour loops read and write: the particles, their rates and the scene's physics terms
(NamedTuples of arrays and numbers that numba types), and the passes, each a type that selects
the serial kernel of :func:`particle_pass`.
"""

from __future__ import annotations

from typing import Any, NamedTuple

import numpy as np

from sphflume.sph.terms import fast_role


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


PACKED_COLUMNS = 10


def allocate_rates(n: int) -> Rates:
    arrays = {name: np.zeros(n) for name in Rates._fields}
    arrays["packed"] = np.zeros((n, PACKED_COLUMNS))
    return Rates(**arrays)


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
