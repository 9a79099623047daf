"""Plain NumPy reference implementations for the tests, written independently of the package.

They favour obviousness over speed: the brute-force neighbour search is O(N^2), and the kernel
formulas are the textbook piecewise polynomials in q = r/h.
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np

# ---------------------------------------------------------------------------------------------
# kernels: W(r, h) and dW/dr in 2D, support radius 2h


def quadratic_w(r: np.ndarray, h: float) -> np.ndarray:
    """Quadratic kernel (Johnson et al. 1996): 3/(2 pi h^2) (q^2/4 - q + 1) for q < 2."""
    q = np.asarray(r, dtype=float) / h
    return np.where(q < 2.0, 3.0 / (2.0 * np.pi * h**2) * (q**2 / 4.0 - q + 1.0), 0.0)


def quadratic_dwdr(r: np.ndarray, h: float) -> np.ndarray:
    """dW/dr of the quadratic kernel: 3/(2 pi h^3) (q/2 - 1) for q < 2."""
    q = np.asarray(r, dtype=float) / h
    return np.where(q < 2.0, 3.0 / (2.0 * np.pi * h**3) * (q / 2.0 - 1.0), 0.0)


def cubic_spline_w(r: np.ndarray, h: float) -> np.ndarray:
    """Cubic spline (Monaghan & Lattanzio 1985), 2D normalisation 10/(7 pi h^2)."""
    q = np.asarray(r, dtype=float) / h
    inner = 1.0 - 1.5 * q**2 + 0.75 * q**3
    outer = 0.25 * (2.0 - q) ** 3
    shape = np.where(q < 1.0, inner, np.where(q < 2.0, outer, 0.0))
    return 10.0 / (7.0 * np.pi * h**2) * shape


def cubic_spline_dwdr(r: np.ndarray, h: float) -> np.ndarray:
    """dW/dr of the cubic spline: 10/(7 pi h^3) dW/dq."""
    q = np.asarray(r, dtype=float) / h
    inner = -3.0 * q + 2.25 * q**2
    outer = -0.75 * (2.0 - q) ** 2
    shape = np.where(q < 1.0, inner, np.where(q < 2.0, outer, 0.0))
    return 10.0 / (7.0 * np.pi * h**3) * shape


def wendland_c2_w(r: np.ndarray, h: float) -> np.ndarray:
    """Wendland C2 (Wendland 1995), 2D, support 2h: 7/(4 pi h^2) (1 - q/2)^4 (2q + 1)."""
    q = np.asarray(r, dtype=float) / h
    shape = np.where(q < 2.0, (1.0 - q / 2.0) ** 4 * (2.0 * q + 1.0), 0.0)
    return 7.0 / (4.0 * np.pi * h**2) * shape


def wendland_c2_dwdr(r: np.ndarray, h: float) -> np.ndarray:
    """dW/dr of Wendland C2 by the product rule, left unsimplified on purpose."""
    q = np.asarray(r, dtype=float) / h
    s = 1.0 - q / 2.0
    dwdq = 4.0 * s**3 * (-0.5) * (2.0 * q + 1.0) + s**4 * 2.0
    return np.where(q < 2.0, 7.0 / (4.0 * np.pi * h**3) * dwdq, 0.0)


KERNEL_REFERENCES = {
    "quadratic": (quadratic_w, quadratic_dwdr),
    "cubic_spline": (cubic_spline_w, cubic_spline_dwdr),
    "wendland_c2": (wendland_c2_w, wendland_c2_dwdr),
}


def kernel_w(name: str, r: np.ndarray, h: float) -> np.ndarray:
    """W(r, h) of the kernel ``name``."""
    return KERNEL_REFERENCES[name][0](r, h)


def kernel_gradient_factor(name: str, r: np.ndarray, h: float) -> np.ndarray:
    """(1/r) dW/dr of the kernel ``name`` (r > 0 only)."""
    r = np.asarray(r, dtype=float)
    return KERNEL_REFERENCES[name][1](r, h) / r


# ---------------------------------------------------------------------------------------------
# neighbour search


def brute_force_neighbours(x: np.ndarray, z: np.ndarray, radius: float) -> list[set[int]]:
    """For each particle i, the set of j != i with (x_i - x_j)^2 + (z_i - z_j)^2 < radius^2."""
    x = np.asarray(x, dtype=float)
    z = np.asarray(z, dtype=float)
    r2 = radius * radius
    neighbours = []
    for i in range(x.size):
        # non-finite positions give NaN distances, which compare False: no neighbours
        with np.errstate(invalid="ignore"):
            dx = x[i] - x
            dz = z[i] - z
            close = dx * dx + dz * dz < r2
        close[i] = False
        neighbours.append(set(np.flatnonzero(close).tolist()))
    return neighbours


def csr_to_sets(start: np.ndarray, index: np.ndarray) -> list[set[int]]:
    """The CSR neighbour list as one set per particle."""
    return [set(index[start[i] : start[i + 1]].tolist()) for i in range(start.size - 1)]


def cell_indices(
    x: np.ndarray, z: np.ndarray, x_min: float, z_min: float, cell_size: float, n_x: int, n_z: int
) -> np.ndarray:
    """Column-major flat cell index ix * n_z + iz, indices clamped into the grid."""
    ix = np.clip(np.floor((np.asarray(x) - x_min) / cell_size), 0, n_x - 1).astype(np.int64)
    iz = np.clip(np.floor((np.asarray(z) - z_min) / cell_size), 0, n_z - 1).astype(np.int64)
    return ix * n_z + iz


# ---------------------------------------------------------------------------------------------
# equation of state (DESIGN section 1): Tait, P = B[(rho/rho0)^gamma - 1], B = c0^2 rho0 / gamma


def tait_pressure(rho: np.ndarray, rho0: float, c0: float, gamma: float = 7.0) -> np.ndarray:
    """Tait pressure [Pa]."""
    b = c0 * c0 * rho0 / gamma
    return b * ((np.asarray(rho, dtype=float) / rho0) ** gamma - 1.0)


def tait_sound_speed(rho: np.ndarray, rho0: float, c0: float, gamma: float = 7.0) -> np.ndarray:
    """c = sqrt(dP/drho), dP/drho = B gamma / rho0 (rho/rho0)^(gamma - 1) differentiated by hand."""
    b = c0 * c0 * rho0 / gamma
    return np.sqrt(b * gamma / rho0 * (np.asarray(rho, dtype=float) / rho0) ** (gamma - 1.0))


# ---------------------------------------------------------------------------------------------
# SPH sums by brute force over all pairs (N x N matrices, row i = the particle, column j = the
# neighbour). Every function takes a boolean matrix ``pairs[i, j]`` saying which pairs enter the
# sum; :func:`pair_geometry` gives the kernel support (i != j, r < 2h) to start it from.


class PairGeometry(NamedTuple):
    """r_ij = r_i - r_j by components, |r_ij|, W_ij and grad_i W_ij for every pair."""

    rx: np.ndarray
    rz: np.ndarray
    r: np.ndarray
    w: np.ndarray
    grad_x: np.ndarray
    grad_z: np.ndarray
    support: np.ndarray


def pair_geometry(name: str, h: float, x: np.ndarray, z: np.ndarray) -> PairGeometry:
    """grad_i W_ij = dW/dr (r_ij / |r_ij|): the unit vector times the slope, r > 0."""
    rx = x[:, None] - x[None, :]
    rz = z[:, None] - z[None, :]
    r = np.hypot(rx, rz)
    value, slope = KERNEL_REFERENCES[name]
    w = value(r, h)
    safe_r = np.where(r > 0.0, r, 1.0)
    dwdr = np.where(r > 0.0, slope(r, h), 0.0)
    support = (r < 2.0 * h) & ~np.eye(x.size, dtype=bool)
    return PairGeometry(rx, rz, r, w, dwdr * rx / safe_r, dwdr * rz / safe_r, support)


def _differences(a: np.ndarray) -> np.ndarray:
    return a[:, None] - a[None, :]


def _pair_sum(pairs: np.ndarray, terms: np.ndarray) -> np.ndarray:
    return np.where(pairs, terms, 0.0).sum(axis=1)


def continuity_rate(g: PairGeometry, pairs, u, w, m) -> np.ndarray:
    """D rho_i/Dt = sum_j m_j v_ij . grad_i W_ij."""
    vij_dot_grad = _differences(u) * g.grad_x + _differences(w) * g.grad_z
    return _pair_sum(pairs, m[None, :] * vij_dot_grad)


def pressure_acceleration(g: PairGeometry, pairs, p, rho, m) -> tuple[np.ndarray, np.ndarray]:
    """-sum_j m_j (P_i/rho_i^2 + P_j/rho_j^2) grad_i W_ij."""
    s = p / rho**2
    coefficient = m[None, :] * (s[:, None] + s[None, :])
    return -_pair_sum(pairs, coefficient * g.grad_x), -_pair_sum(pairs, coefficient * g.grad_z)


def approach_rate(g: PairGeometry, u, w, h: float, eta2: float) -> np.ndarray:
    """mu_ij = h v_ij . r_ij / (|r_ij|^2 + eta^2) (Monaghan 1992)."""
    vr = _differences(u) * g.rx + _differences(w) * g.rz
    return h * vr / (g.r**2 + eta2)


def mu_max(g: PairGeometry, pairs, u, w, h: float, eta2: float) -> np.ndarray:
    """max_j |mu_ij| over the pairs (0 for a particle without any), for the timestep."""
    return np.where(pairs, np.abs(approach_rate(g, u, w, h, eta2)), 0.0).max(axis=1)


def artificial_viscosity_acceleration(
    g: PairGeometry, pairs, u, w, rho, c, m, alpha: float, h: float, eta2: float
) -> tuple[np.ndarray, np.ndarray]:
    """-sum_j m_j Pi_ij grad_i W_ij, Pi_ij = -alpha cbar mu_ij / rhobar when v_ij . r_ij < 0."""
    mu = approach_rate(g, u, w, h, eta2)
    vr = _differences(u) * g.rx + _differences(w) * g.rz
    c_mean = (c[:, None] + c[None, :]) / 2.0
    rho_mean = (rho[:, None] + rho[None, :]) / 2.0
    big_pi = np.where(vr < 0.0, -alpha * c_mean * mu / rho_mean, 0.0)
    coefficient = m[None, :] * big_pi
    return -_pair_sum(pairs, coefficient * g.grad_x), -_pair_sum(pairs, coefficient * g.grad_z)


def laminar_viscosity_acceleration(
    g: PairGeometry, pairs, u, w, rho, m, nu0: float, eta2: float
) -> tuple[np.ndarray, np.ndarray]:
    """Lo & Shao (2002): sum_j m_j 4 nu0 r_ij . grad_i W_ij / ((rho_i + rho_j)(r^2 + eta^2)) v_ij
    (the velocity difference v_ij = v_i - v_j)."""
    r_dot_grad = g.rx * g.grad_x + g.rz * g.grad_z
    coefficient = (
        m[None, :] * 4.0 * nu0 * r_dot_grad / ((rho[:, None] + rho[None, :]) * (g.r**2 + eta2))
    )
    return (
        _pair_sum(pairs, coefficient * _differences(u)),
        _pair_sum(pairs, coefficient * _differences(w)),
    )


def velocity_gradient(g: PairGeometry, pairs, u, w, rho, m) -> np.ndarray:
    """grad v_i = -sum_j (m_j/rho_j) v_ij (x) grad_i W_ij as (N, 2, 2), [a, b] = d v_a / d x_b."""
    volume = (m / rho)[None, :]
    velocity = (_differences(u), _differences(w))
    gradient = (g.grad_x, g.grad_z)
    out = np.empty((u.size, 2, 2))
    for a in range(2):
        for b in range(2):
            out[:, a, b] = -_pair_sum(pairs, volume * velocity[a] * gradient[b])
    return out


def sps_stress_over_rho(grad_v: np.ndarray, cs: float, ci: float, delta: float) -> np.ndarray:
    """tau/rho = nu_t (2S - 2/3 tr S I) - 2/3 C_I Delta^2 |S|^2 I, nu_t = (C_s Delta)^2 |S|,
    |S| = sqrt(2 S:S), S = (grad v + grad v^T)/2; (N, 2, 2) in and out."""
    s = 0.5 * (grad_v + np.swapaxes(grad_v, 1, 2))
    s_norm = np.sqrt(2.0 * np.einsum("nab,nab->n", s, s))
    nu_t = (cs * delta) ** 2 * s_norm
    trace = np.trace(s, axis1=1, axis2=2)
    eye = np.eye(2)[None, :, :]
    deviatoric = 2.0 * s - (2.0 / 3.0) * trace[:, None, None] * eye
    isotropic = (2.0 / 3.0) * ci * delta**2 * s_norm**2
    return nu_t[:, None, None] * deviatoric - isotropic[:, None, None] * eye


def sps_acceleration(
    g: PairGeometry, pairs, tau: np.ndarray, rho, m
) -> tuple[np.ndarray, np.ndarray]:
    """sum_j m_j (tau_i/rho_i^2 + tau_j/rho_j^2) . grad_i W_ij, tau the stress (N, 2, 2) [Pa]."""
    t = tau / (rho**2)[:, None, None]
    out = []
    for a in range(2):
        total = 0.0
        for b, grad in enumerate((g.grad_x, g.grad_z)):
            total = total + (t[:, None, a, b] + t[None, :, a, b]) * grad
        out.append(_pair_sum(pairs, m[None, :] * total))
    return out[0], out[1]


def repulsive_wall_acceleration(
    x, z, u, w, kind, nx, nz, *, A, h, db, c0, still_water_level, h0, cutoff=None
) -> tuple[np.ndarray, np.ndarray]:
    """Force per unit mass of every wall particle (kind != 0) on every fluid particle, summed,
    by the RepulsiveWalls docstring: f = n R(psi) P(xi) eps(z, u_perp), applied for 0 < q < 1,
    q = psi/(2h), R = A (1 - q)/sqrt(q), P = (1 + cos(pi xi/db))/2 for |xi| < db, eps = eps(z) +
    eps(u_perp).

    With ``cutoff=None`` there is no distance limit other than the formula's own (psi < 2h,
    |xi| < db, so pairs up to sqrt(4h^2 + db^2) apart); a number drops the pairs at distance
    >= cutoff (what a neighbour list of that radius does)."""
    ax = np.zeros(x.size)
    az = np.zeros(x.size)
    walls = np.flatnonzero(kind != 0)
    for i in np.flatnonzero(kind == 0):
        depth = still_water_level - z[i]
        if depth <= 0.0:
            eps_z = 0.02
        elif depth <= h0:
            eps_z = abs(depth / h0) + 0.02
        else:
            eps_z = 1.0
        for j in walls:
            offset = np.array([x[i] - x[j], z[i] - z[j]])
            normal = np.array([nx[j], nz[j]])
            psi = float(offset @ normal)
            xi = float(np.linalg.norm(offset - psi * normal))
            q = psi / (2.0 * h)
            if not (0.0 < q < 1.0 and xi < db):
                continue
            if cutoff is not None and np.hypot(psi, xi) >= cutoff:
                continue
            u_perp = float(np.array([u[i] - u[j], w[i] - w[j]]) @ normal)
            eps_u = min(1.0, 20.0 * abs(u_perp) / c0) if u_perp < 0.0 else 0.0
            along = 0.5 * (1.0 + np.cos(np.pi * xi / db))
            magnitude = A * (1.0 - q) / np.sqrt(q) * along * (eps_z + eps_u)
            ax[i] += magnitude * normal[0]
            az[i] += magnitude * normal[1]
    return ax, az


def delta_sph_rate(g: PairGeometry, pairs, z, rho, m, *, delta, h, c0, rho0, gravity) -> np.ndarray:
    """delta h c0 sum_j psi_ij . grad_i W_ij m_j/rho_j with the hydrostatic correction:
    psi_ij = 2 [(rho_j - rho_i) - (rho_j^H - rho_i^H)] r_ji / |r_ij|^2,
    rho_j^H - rho_i^H = rho0 g (z_i - z_j) / c0^2 (g > 0 the magnitude of gravity)."""
    hydrostatic_step = rho0 * gravity * _differences(z) / c0**2
    jump = -_differences(rho) - hydrostatic_step
    r2 = np.where(g.r > 0.0, g.r**2, 1.0)
    psi_x = 2.0 * jump * (-g.rx) / r2
    psi_z = 2.0 * jump * (-g.rz) / r2
    terms = (psi_x * g.grad_x + psi_z * g.grad_z) * (m / rho)[None, :]
    return delta * h * c0 * _pair_sum(pairs, terms)


def shepard_density(g: PairGeometry, pairs, rho, m, w0: float) -> np.ndarray:
    """sum_j m_j W_ij / sum_j (m_j/rho_j) W_ij over the pairs plus the particle itself (W(0))."""
    mass = _pair_sum(pairs, m[None, :] * g.w) + m * w0
    volume = _pair_sum(pairs, (m / rho)[None, :] * g.w) + m / rho * w0
    return mass / volume


def mls_density(g: PairGeometry, pairs, rho, m, w0: float, h: float) -> np.ndarray:
    """sum_j m_j W_ij (b0 + b1 x_ij + b2 z_ij), A b = (1, 0, 0) with
    A = sum_j (m_j/rho_j) W_ij (1, x_ij, z_ij)(1, x_ij, z_ij)^T, over the pairs plus the particle
    itself (W(0)), by a linear solve per particle; the Shepard density where A (offsets in
    units of h) has det(A)/A_00^3 below 1e-3."""
    out = np.empty(rho.size)
    for i in range(rho.size):
        j = np.flatnonzero(pairs[i])
        basis = np.vstack([np.ones(j.size + 1), np.r_[0.0, g.rx[i, j]], np.r_[0.0, g.rz[i, j]]])
        basis[1:] /= h
        weight = np.r_[w0, g.w[i, j]]
        mass = np.r_[m[i], m[j]] * weight
        volume = np.r_[m[i] / rho[i], m[j] / rho[j]] * weight
        moments = (basis * volume) @ basis.T
        if np.linalg.det(moments) <= 1e-3 * moments[0, 0] ** 3:
            out[i] = mass.sum() / volume.sum()
            continue
        b = np.linalg.solve(moments, np.array([1.0, 0.0, 0.0]))
        out[i] = np.sum(mass * (b @ basis))
    return out


def monaghan_kos_timestep(h, cfl, fluid, ax, az, c, mu, evolves) -> float:
    """CFL min(min_fluid sqrt(h/|F_a|), min_evolving h/(c_a + mu_max_a)), as in timestep.py
    (F with gravity, the local sound speed c_a); a particle with F = 0 sets no force limit."""
    acc = np.hypot(ax, az)[fluid]
    acc = acc[acc > 0.0]
    dt_f = np.min(np.sqrt(h / acc)) if acc.size else np.inf
    dt_cv = np.min(h / (c + mu)[evolves]) if np.any(evolves) else np.inf
    return cfl * min(dt_f, dt_cv)


# ---------------------------------------------------------------------------------------------
# the rates of one scene, assembled with the conventions of sphflume.sph.rates


class Scene(NamedTuple):
    """Particle arrays; kind 0 fluid, 1 wall, 2 paddle; (nx, nz) the walls' inward normals."""

    x: np.ndarray
    z: np.ndarray
    u: np.ndarray
    w: np.ndarray
    rho: np.ndarray
    m: np.ndarray
    kind: np.ndarray
    nx: np.ndarray
    nz: np.ndarray


def reference_rates(scene: Scene, params: dict) -> dict[str, np.ndarray]:
    """All rates of one evaluation by brute force.

    ``params``: kernel, h, eta2, rho0, c0, gamma, gx, gz, viscosity ("none", "artificial",
    "laminar", "laminar_sps"), alpha, nu0, Cs, CI, sps_delta, walls ("repulsive" or "dynamic"),
    wall_A, wall_db, still_water_level, wall_h0, wall_cutoff (optional, see
    :func:`repulsive_wall_acceleration`), wall_dry_rate (dynamic walls), delta (None for no
    delta-SPH), gravity.

    Conventions: repulsive wall particles enter no SPH sum and push fluid by the wall force;
    dynamic wall particles enter every sum, integrate continuity (over their fluid neighbours
    only: no wall-wall pairs; one with no fluid within 2h returns to rho0 at wall_dry_rate
    instead) but have no acceleration; only
    fluid has a strain rate (a wall's stress is zero); delta-SPH acts between fluid particles;
    gravity is added to the fluid's accelerations. Returns ax, az, drho, p, c, mu_max, txx,
    txz, tzz (tau/rho) and the separate terms (keys ending in _x/_z, e.g. "pressure_x").
    """
    s = scene
    fluid = s.kind == 0
    n = s.x.size
    g = pair_geometry(params["kernel"], params["h"], s.x, s.z)
    # who enters the SPH sums: fluid only with repulsive walls, everybody with dynamic walls
    members = fluid if params["walls"] == "repulsive" else np.ones(n, dtype=bool)
    sums = g.support & members[:, None] & members[None, :]
    fluid_rows = sums & fluid[:, None]
    h, eta2 = params["h"], params["eta2"]
    p = tait_pressure(s.rho, params["rho0"], params["c0"], params["gamma"])
    c = tait_sound_speed(s.rho, params["rho0"], params["c0"], params["gamma"])
    zero = np.zeros(n)
    out = {"p": p, "c": c}
    out["pressure_x"], out["pressure_z"] = pressure_acceleration(g, fluid_rows, p, s.rho, s.m)
    viscosity = params["viscosity"]
    visc = (zero, zero)
    if viscosity == "artificial":
        visc = artificial_viscosity_acceleration(
            g, fluid_rows, s.u, s.w, s.rho, c, s.m, params["alpha"], h, eta2
        )
    elif viscosity in ("laminar", "laminar_sps"):
        visc = laminar_viscosity_acceleration(
            g, fluid_rows, s.u, s.w, s.rho, s.m, params["nu0"], eta2
        )
    out["viscous_x"], out["viscous_z"] = visc
    tau_over_rho = np.zeros((n, 2, 2))
    if viscosity == "laminar_sps":
        grad_v = velocity_gradient(g, fluid_rows, s.u, s.w, s.rho, s.m)
        tau_over_rho = sps_stress_over_rho(grad_v, params["Cs"], params["CI"], params["sps_delta"])
        tau_over_rho[~fluid] = 0.0
    out["txx"], out["txz"], out["tzz"] = (
        tau_over_rho[:, 0, 0],
        tau_over_rho[:, 0, 1],
        tau_over_rho[:, 1, 1],
    )
    out["sps_x"], out["sps_z"] = sps_acceleration(
        g, fluid_rows, tau_over_rho * s.rho[:, None, None], s.rho, s.m
    )
    wall = (zero, zero)
    if params["walls"] == "repulsive":
        wall = repulsive_wall_acceleration(
            s.x,
            s.z,
            s.u,
            s.w,
            s.kind,
            s.nx,
            s.nz,
            A=params["wall_A"],
            h=h,
            db=params["wall_db"],
            c0=params["c0"],
            still_water_level=params["still_water_level"],
            h0=params["wall_h0"],
            cutoff=params.get("wall_cutoff"),
        )
    out["wall_x"], out["wall_z"] = wall
    out["ax"] = np.where(
        fluid,
        out["pressure_x"] + out["viscous_x"] + out["sps_x"] + out["wall_x"] + params["gx"],
        0.0,
    )
    out["az"] = np.where(
        fluid,
        out["pressure_z"] + out["viscous_z"] + out["sps_z"] + out["wall_z"] + params["gz"],
        0.0,
    )
    drho = continuity_rate(g, sums & (fluid[:, None] | fluid[None, :]), s.u, s.w, s.m)
    if params["delta"] is not None:
        fluid_pairs = g.support & fluid[:, None] & fluid[None, :]
        drho = drho + delta_sph_rate(
            g,
            fluid_pairs,
            s.z,
            s.rho,
            s.m,
            delta=params["delta"],
            h=h,
            c0=params["c0"],
            rho0=params["rho0"],
            gravity=params["gravity"],
        )
    if params["walls"] == "dynamic":  # a dry wall (no fluid within 2h) returns to rho0
        dry = ~fluid & ~np.any(g.support & fluid[None, :], axis=1)
        drho = np.where(dry, (params["rho0"] - s.rho) * params["wall_dry_rate"], drho)
    out["drho"] = drho
    out["dry_walls"] = int(np.sum(dry)) if params["walls"] == "dynamic" else 0
    out["mu_max"] = mu_max(g, sums, s.u, s.w, h, eta2)
    return out
