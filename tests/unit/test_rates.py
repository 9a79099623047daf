"""The rates of sphflume.sph.rates against the brute-force NumPy sums of tests/naive.py.

Scenes are a jittered fluid lattice in the corner of a bed (kind 1, normal +z) and a moving
paddle (kind 2, normal +x), one row of wall particles for repulsive walls and three for dynamic
walls, with random velocities, densities near rho0 and masses. Every option of every role runs
in at least one scene; what interacts with the wall model in the pair loop (SPS's strain-rate
pass, artificial viscosity, delta-SPH, the kernel) runs with both wall models, and each kernel
with and without delta-SPH. The whole product would compile 48 specialisations of the pair loops
(3 to 7 s each without a warm numba cache); these 6 keep the file near 30 s from a cold cache
and near 2 s from a warm one. The other tests reuse the term types of these scenes, so they
compile nothing new.

The numbers are chosen so that every term the scene has is far above the tolerance of the
comparison: the laminar viscosity is 1000 times water's and velocities are of order 1 m/s.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from sphflume.physics import density as density_terms
from sphflume.physics import viscosity as viscosity_terms
from sphflume.physics import walls as wall_terms
from sphflume.physics.eos import make_tait_eos
from sphflume.sph.cells import make_cell_grid
from sphflume.sph.kernels import make_kernel
from sphflume.sph.neighbours import build_neighbour_list
from sphflume.sph.rates import evaluate_rates, mls_filter, shepard_filter
from sphflume.sph.state import Particles, Physics, Rates, allocate_rates
from tests import naive

DX = 0.01  # particle spacing [m]
H = 1.3 * DX
REACH = math.sqrt(4.0 * H * H + DX * DX)  # the repulsive wall force range, db = dx
ETA2 = 0.01 * H * H
RHO0 = 1000.0
C0 = 20.0
G = 9.81
GX = 0.3  # a horizontal gravity component, so that gx is seen to be added too
ALPHA = 0.1
NU0 = 1e-3  # 1000 x water: the laminar term then stands well above the tolerance
CS, CI = 0.12, 0.0066
DELTA = 0.1
SWL = 0.08  # still water below the lattice top (0.10), so eps(z) takes all three branches
H0 = 0.06
WALL_A = 0.01 * C0 * C0 / H
DRY_RATE = C0 / (2.0 * H)  # a dry dynamic wall's return to rho0 [1/s], as sphflume.build sets
PADDLE_U = 0.3

RTOL = 1e-10
FIELDS = ("ax", "az", "drho", "p", "c", "mu_max", "txx", "txz", "tzz")

# (kernel, viscosity, walls, delta-SPH)
COMBOS = [
    ("quadratic", "laminar_sps", "repulsive", True),
    ("wendland_c2", "laminar_sps", "dynamic", False),
    ("wendland_c2", "artificial", "repulsive", True),
    ("cubic_spline", "artificial", "dynamic", True),
    ("cubic_spline", "laminar", "repulsive", False),
    ("quadratic", "none", "dynamic", False),
]
COMBO_IDS = ["-".join([k, v, w, "delta" if d else "plain"]) for k, v, w, d in COMBOS]


def make_scene(walls: str, seed: int, *, n_x: int = 16, n_z: int = 10) -> naive.Scene:
    """Jittered fluid lattice in the corner of a bed row (z = 0) and a paddle column (x = 0)."""
    rng = np.random.default_rng(seed)
    xs, zs = np.meshgrid(DX * (np.arange(n_x) + 0.5), DX * (np.arange(n_z) + 0.5), indexing="ij")
    x = [xs.ravel() + rng.uniform(-0.2, 0.2, xs.size) * DX]
    z = [zs.ravel() + rng.uniform(-0.2, 0.2, xs.size) * DX]
    kind = [np.zeros(xs.size, dtype=np.int8)]
    nx = [np.zeros(xs.size)]
    nz = [np.zeros(xs.size)]
    layers = 1 if walls == "repulsive" else 3
    for layer in range(layers):
        offset = -layer * DX
        bed_x = DX * np.arange(-layer, n_x + 3)
        paddle_z = DX * np.arange(1, n_z + 2)
        x += [bed_x, np.full(paddle_z.size, offset)]
        z += [np.full(bed_x.size, offset), paddle_z]
        kind += [np.full(bed_x.size, 1, dtype=np.int8), np.full(paddle_z.size, 2, dtype=np.int8)]
        nx += [np.zeros(bed_x.size), np.ones(paddle_z.size)]
        nz += [np.ones(bed_x.size), np.zeros(paddle_z.size)]
    x, z, kind, nx, nz = (np.concatenate(a) for a in (x, z, kind, nx, nz))
    corner = (x == 0.0) & (z == 0.0)
    nx[corner] = nz[corner] = np.sqrt(0.5)
    n = x.size
    fluid = kind == 0
    u = np.where(fluid, rng.normal(0.0, 0.5, n), np.where(kind == 2, PADDLE_U, 0.0))
    w = np.where(fluid, rng.normal(0.0, 0.5, n), 0.0)
    rho = RHO0 * (1.0 + 0.005 * rng.normal(size=n))
    m = RHO0 * DX * DX * (1.0 + 0.1 * rng.uniform(-1.0, 1.0, n))
    return naive.Scene(x, z, u, w, rho, m, kind, nx, nz)


def make_terms(
    kernel: str, viscosity: str, walls: str, delta: bool, *, gx: float = GX, gz: float = -G
) -> tuple[Physics, dict]:
    """The solver's Physics and the reference's parameters, from the same numbers."""
    visc = viscosity_terms.NoViscosity()
    if viscosity == "artificial":
        visc = viscosity_terms.ArtificialViscosity(ALPHA, H, ETA2)
    elif viscosity in ("laminar", "laminar_sps"):
        visc = viscosity_terms.LaminarViscosity(NU0, ETA2)
    turbulence = viscosity_terms.NoTurbulence()
    if viscosity == "laminar_sps":
        turbulence = viscosity_terms.SPSTurbulence(CS, CI, DX)
    if walls == "repulsive":
        wall_term = wall_terms.RepulsiveWalls(WALL_A, H, DX, C0, SWL, H0)
    else:
        wall_term = wall_terms.DynamicWalls(RHO0, DRY_RATE)
    diffusion = density_terms.NoDensityDiffusion()
    if delta:
        diffusion = density_terms.DeltaSPH(DELTA, H, C0, RHO0 * G / C0**2)
    physics = Physics(
        make_kernel(kernel, H),
        make_tait_eos(RHO0, C0),
        visc,
        turbulence,
        wall_term,
        diffusion,
        H,
        ETA2,
        gx,
        gz,
    )
    params = dict(
        kernel=kernel,
        h=H,
        eta2=ETA2,
        rho0=RHO0,
        c0=C0,
        gamma=7.0,
        gx=gx,
        gz=gz,
        viscosity=viscosity,
        alpha=ALPHA,
        nu0=NU0,
        Cs=CS,
        CI=CI,
        sps_delta=DX,
        walls=walls,
        wall_A=WALL_A,
        wall_db=DX,
        still_water_level=SWL,
        wall_h0=H0,
        wall_cutoff=None,  # the documented range sqrt(4h^2 + db^2)
        wall_dry_rate=DRY_RATE,
        delta=DELTA if delta else None,
        gravity=G,
    )
    return physics, params


def particles_of(scene: naive.Scene) -> Particles:
    return Particles(*(np.array(a, copy=True) for a in scene))


def neighbours(particles: Particles, radius: float = REACH) -> tuple[np.ndarray, np.ndarray]:
    """The list the Model builds: the kernel support and the repulsive walls' reach."""
    x, z = particles.x, particles.z
    grid = make_cell_grid(x.min(), x.max(), z.min(), z.max(), radius)
    return build_neighbour_list(grid, x, z, radius)


def solver_rates(physics: Physics, scene: naive.Scene) -> Rates:
    particles = particles_of(scene)
    start, index = neighbours(particles)
    rates = evaluate_rates(physics, particles, start, index, allocate_rates(scene.x.size))
    for before, after in zip(scene, particles, strict=True):
        np.testing.assert_array_equal(before, after)  # evaluate_rates leaves the state alone
    return rates


def assert_close(actual: np.ndarray, expected: np.ndarray, name: str) -> None:
    """rtol 1e-10 with an atol of 1e-10 of the field's largest magnitude (sums cancel)."""
    atol = RTOL * float(np.max(np.abs(expected), initial=0.0))
    np.testing.assert_allclose(actual, expected, rtol=RTOL, atol=atol, err_msg=name)


# ---------------------------------------------------------------------------------------------
# every field against the reference


@pytest.mark.parametrize(("kernel", "viscosity", "walls", "delta"), COMBOS, ids=COMBO_IDS)
def test_rates_match_the_naive_sums(kernel: str, viscosity: str, walls: str, delta: bool) -> None:
    scene = make_scene(walls, seed=1)
    physics, params = make_terms(kernel, viscosity, walls, delta)
    rates = solver_rates(physics, scene)
    expected = naive.reference_rates(scene, params)
    for name in FIELDS:
        assert_close(getattr(rates, name), expected[name], name)

    # each term of the scene is far above the tolerance, so a wrong term cannot hide in it
    scale = max(np.abs(expected["ax"]).max(), np.abs(expected["az"]).max())
    active = ["pressure"]
    active += ["viscous"] if viscosity != "none" else []
    active += ["sps"] if viscosity == "laminar_sps" else []
    active += ["wall"] if walls == "repulsive" else []
    for term in active:
        size = np.hypot(expected[f"{term}_x"], expected[f"{term}_z"]).max()
        assert size > 1e4 * RTOL * scale, term
    if viscosity == "laminar_sps":
        assert np.abs(expected["txx"]).max() > 0.0
    if delta:  # the diffusion changes drho well above the tolerance
        plain = dict(params, delta=None)
        change = expected["drho"] - naive.reference_rates(scene, plain)["drho"]
        assert np.abs(change).max() > 1e4 * RTOL * np.abs(expected["drho"]).max()

    # the conventions, stated once more on the solver's own output
    walls_mask = scene.kind != 0
    assert np.all(rates.ax[walls_mask] == 0.0) and np.all(rates.az[walls_mask] == 0.0)
    if walls == "repulsive":  # walls carry no density rate and set no timestep limit
        assert np.all(rates.drho[walls_mask] == 0.0) and np.all(rates.mu_max[walls_mask] == 0.0)
    else:  # dynamic walls integrate continuity; the scene's dry ones return to rho0
        assert np.count_nonzero(rates.drho[walls_mask]) > walls_mask.sum() // 2
        assert expected["dry_walls"] > 0


def test_the_wall_scene_has_wall_pairs_beyond_2h() -> None:
    """Fluid particles at psi < 2h, |xi| < db but r >= 2h from a wall particle: there the
    documented force and the force cut at 2h differ (by up to ~0.01 A eps per pair)."""
    scene = make_scene("repulsive", seed=1)
    _, params = make_terms("cubic_spline", "laminar", "repulsive", False)
    documented = naive.reference_rates(scene, dict(params, wall_cutoff=None))
    truncated = naive.reference_rates(scene, dict(params, wall_cutoff=2.0 * H))
    jump = np.hypot(documented["ax"] - truncated["ax"], documented["az"] - truncated["az"])
    assert jump.max() > 1.0  # m/s^2, with A = 0.01 c0^2/h = 308 m/s^2 here


def test_repulsive_wall_force_reaches_its_documented_range() -> None:
    scene = make_scene("repulsive", seed=1)
    physics, params = make_terms("cubic_spline", "laminar", "repulsive", False)
    rates = solver_rates(physics, scene)
    documented = naive.reference_rates(scene, dict(params, wall_cutoff=None))
    assert_close(rates.ax, documented["ax"], "ax")
    assert_close(rates.az, documented["az"], "az")


@pytest.mark.parametrize(("kernel", "viscosity", "walls", "delta"), COMBOS[:2], ids=COMBO_IDS[:2])
def test_a_neighbour_list_with_a_skin_gives_the_same_rates(
    kernel: str, viscosity: str, walls: str, delta: bool
) -> None:
    """Pairs farther apart than 2h in the list (a Verlet skin) are skipped by every pass."""
    scene = make_scene(walls, seed=7)
    physics, _ = make_terms(kernel, viscosity, walls, delta)
    exact = solver_rates(physics, scene)
    particles = particles_of(scene)
    x, z = particles.x, particles.z
    radius = 1.3 * 2.0 * H
    grid = make_cell_grid(x.min(), x.max(), z.min(), z.max(), radius)
    start, index = build_neighbour_list(grid, x, z, radius)
    skinned = evaluate_rates(physics, particles, start, index, allocate_rates(x.size))
    for name in FIELDS:
        assert_close(getattr(skinned, name), getattr(exact, name), name)
    shepard_exact = particles_of(scene)
    shepard_filter(physics, shepard_exact, *neighbours(shepard_exact), allocate_rates(x.size))
    shepard_filter(physics, particles, start, index, skinned)
    np.testing.assert_allclose(particles.rho, shepard_exact.rho, rtol=1e-13)


@pytest.mark.parametrize(("kernel", "viscosity", "walls", "delta"), COMBOS[:4], ids=COMBO_IDS[:4])
def test_a_list_without_pairs_of_fixed_walls_gives_the_same_rates(
    kernel: str, viscosity: str, walls: str, delta: bool
) -> None:
    """The simulation's list leaves out the pairs of two fixed wall particles (kind 1): no
    term has one. The fluid's lists are unchanged, and so are its rates, to the bit; a wall's
    sums lose only zeros (and may add them in another order)."""
    scene = make_scene(walls, seed=9)
    physics, _ = make_terms(kernel, viscosity, walls, delta)
    exact = solver_rates(physics, scene)
    particles = particles_of(scene)
    x, z = particles.x, particles.z
    grid = make_cell_grid(x.min(), x.max(), z.min(), z.max(), REACH)
    start, index = build_neighbour_list(grid, x, z, REACH, scene.kind == 1)
    assert index.size < neighbours(particles)[1].size  # the scene has such pairs
    without = evaluate_rates(physics, particles, start, index, allocate_rates(x.size))
    fluid = scene.kind == 0
    for name in FIELDS:
        np.testing.assert_array_equal(getattr(without, name)[fluid], getattr(exact, name)[fluid])
        assert_close(getattr(without, name), getattr(exact, name), name)
    for density_filter in (shepard_filter, mls_filter):
        filtered_exact = particles_of(scene)
        density_filter(physics, filtered_exact, *neighbours(filtered_exact), allocate_rates(x.size))
        filtered = particles_of(scene)
        density_filter(physics, filtered, start, index, allocate_rates(x.size))
        np.testing.assert_array_equal(filtered.rho, filtered_exact.rho)


@pytest.mark.parametrize("n", [1, 63, 64, 65, 130])
def test_the_parallel_driver_visits_every_particle(n: int) -> None:
    """The passes run over blocks of particles: none may be left out at any count."""
    scene = make_scene("repulsive", seed=8)
    scene = naive.Scene(*(a[:n] for a in scene))
    physics, params = make_terms(*COMBOS[0])
    rates = allocate_rates(n)
    for name in Rates._fields:
        getattr(rates, name)[:] = np.nan
    rates = evaluate_rates(physics, particles_of(scene), *neighbours(particles_of(scene)), rates)
    expected = naive.reference_rates(scene, params)
    for name in FIELDS:
        assert_close(getattr(rates, name), expected[name], name)


# ---------------------------------------------------------------------------------------------
# conservation and exact invariants


@pytest.mark.parametrize(
    ("kernel", "viscosity"), [("wendland_c2", "artificial"), ("quadratic", "laminar_sps")]
)
def test_internal_forces_conserve_momentum(kernel: str, viscosity: str) -> None:
    """Pressure, artificial or laminar viscosity and SPS are antisymmetric in the pair."""
    scene = make_scene("repulsive", seed=2)
    fluid = scene.kind == 0
    scene = naive.Scene(*(a[fluid] for a in scene))  # no walls at all
    physics, _ = make_terms(kernel, viscosity, "repulsive", True, gx=0.0, gz=0.0)
    rates = solver_rates(physics, scene)
    for a in (rates.ax, rates.az):
        total = np.sum(scene.m * a)
        scale = np.sum(scene.m * np.abs(a))
        assert scale > 0.0
        assert abs(total) <= 1e-13 * scale
    if viscosity == "laminar_sps":
        assert np.abs(rates.txx).max() > 0.0


@pytest.mark.parametrize(
    ("kernel", "viscosity", "walls"),
    [("cubic_spline", "laminar", "repulsive"), ("quadratic", "none", "dynamic")],
)
def test_uniform_translation_leaves_density_and_viscosity_unchanged(
    kernel: str, viscosity: str, walls: str
) -> None:
    scene = make_scene(walls, seed=3)
    n = scene.x.size
    # walls at rho0, so that the dry ones among them have no density of their own to give back
    rho = np.where(scene.kind == 0, scene.rho, RHO0)
    scene = scene._replace(u=np.full(n, 0.7), w=np.full(n, -0.2), rho=rho)
    physics, _ = make_terms(kernel, viscosity, walls, False)
    rates = solver_rates(physics, scene)
    assert np.all(rates.drho == 0.0)
    assert np.all(rates.mu_max == 0.0)
    # no viscous force either: the accelerations are those of the fluid at rest
    resting = solver_rates(physics, scene._replace(u=np.zeros(n), w=np.zeros(n)))
    np.testing.assert_array_equal(rates.ax[scene.kind == 0], resting.ax[scene.kind == 0])
    np.testing.assert_array_equal(rates.az[scene.kind == 0], resting.az[scene.kind == 0])


def dry_walls(scene: naive.Scene, kernel: str) -> np.ndarray:
    """Which particles are walls with no fluid within the kernel's support."""
    g = naive.pair_geometry(kernel, H, scene.x, scene.z)
    fluid = scene.kind == 0
    return ~fluid & ~np.any(g.support & fluid[None, :], axis=1)


def test_a_dry_dynamic_wall_returns_to_rho0_and_a_wet_one_obeys_continuity() -> None:
    """A wall struck by a jet and left dry keeps the density the jet gave it unless something
    takes it back (its continuity sum is empty): it relaxes to rho0 at DRY_RATE. A fluid
    particle inside its support makes it wet again, and continuity alone sets its rate."""
    physics, _ = make_terms("quadratic", "none", "dynamic", False)
    scene = naive.Scene(
        x=np.array([0.0, 1.5 * H]),
        z=np.zeros(2),
        u=np.array([0.0, -0.5]),
        w=np.zeros(2),
        rho=np.array([1.2 * RHO0, RHO0]),
        m=np.full(2, RHO0 * DX * DX),
        kind=np.array([1, 0]),
        nx=np.array([1.0, 0.0]),
        nz=np.zeros(2),
    )
    wet = solver_rates(physics, scene)
    g = naive.pair_geometry("quadratic", H, scene.x, scene.z)
    continuity = naive.continuity_rate(g, g.support, scene.u, scene.w, scene.m)
    assert wet.drho[0] == pytest.approx(continuity[0], rel=1e-12) and continuity[0] != 0.0
    far = scene._replace(x=np.array([0.0, 2.5 * H]))
    dry = solver_rates(physics, far)
    assert dry.drho[0] == pytest.approx(-0.2 * RHO0 * DRY_RATE, rel=1e-12)


def test_a_paddle_sliding_over_the_bed_compresses_no_wall() -> None:
    """Dynamic walls: wall densities answer the fluid only, not other walls moving past."""
    scene = make_scene("dynamic", seed=5)
    walls = scene.kind != 0
    scene = scene._replace(
        x=scene.x[walls],
        z=scene.z[walls],
        u=scene.u[walls],
        w=scene.w[walls],
        rho=np.full(walls.sum(), RHO0),
        m=scene.m[walls],
        kind=scene.kind[walls],
        nx=scene.nx[walls],
        nz=scene.nz[walls],
    )  # fmt: skip  (at rho0: a dry wall's own return to rho0 is then zero too)
    assert np.any(scene.u != 0.0)  # the paddle moves, the bed does not
    physics, _ = make_terms("wendland_c2", "none", "dynamic", False)
    assert np.all(solver_rates(physics, scene).drho == 0.0)


def test_delta_sph_leaves_a_hydrostatic_fluid_at_rest_alone() -> None:
    """With the density rho0 + rho0 g (SWL - z)/c0^2 the corrected diffusion vanishes."""
    scene = make_scene("dynamic", seed=4)
    n = scene.x.size
    rho = RHO0 + RHO0 * G * (SWL - scene.z) / C0**2
    # the walls out of the fluid's reach at rho0: a dry wall returns to it, a test of its own
    rho = np.where(dry_walls(scene, "cubic_spline"), RHO0, rho)
    scene = scene._replace(u=np.zeros(n), w=np.zeros(n), rho=rho)
    physics, params = make_terms("cubic_spline", "artificial", "dynamic", True)
    rates = solver_rates(physics, scene)
    # without the hydrostatic correction the diffusion would not vanish
    uncorrected = naive.reference_rates(scene, dict(params, gravity=0.0))["drho"]
    scale = np.abs(uncorrected).max()
    assert scale > 1.0
    assert np.abs(rates.drho).max() <= 1e-10 * scale


# ---------------------------------------------------------------------------------------------
# Density filters (Shepard, MLS)


FILTERS = {
    "shepard": (shepard_filter, naive.shepard_density),
    "mls": (mls_filter, lambda *args: naive.mls_density(*args, H)),
}


@pytest.mark.parametrize("name", list(FILTERS))
@pytest.mark.parametrize(
    ("kernel", "walls"), [("wendland_c2", "repulsive"), ("cubic_spline", "dynamic")]
)
def test_density_filter_matches_the_naive_sums(name: str, kernel: str, walls: str) -> None:
    solver_filter, reference = FILTERS[name]
    scene = make_scene(walls, seed=5)
    physics, _ = make_terms(kernel, "artificial", walls, True)
    particles = particles_of(scene)
    start, index = neighbours(particles)
    rates = allocate_rates(scene.x.size)
    solver_filter(physics, particles, start, index, rates)

    fluid = scene.kind == 0
    g = naive.pair_geometry(kernel, H, scene.x, scene.z)
    pairs = g.support & fluid[None, :]  # the filters sum over fluid particles only
    w0 = float(naive.kernel_w(kernel, np.array(0.0), H))
    expected = np.where(fluid, reference(g, pairs, scene.rho, scene.m, w0), scene.rho)
    np.testing.assert_allclose(particles.rho, expected, rtol=1e-11, atol=0.0)
    np.testing.assert_array_equal(particles.rho, rates.rho_filtered)
    np.testing.assert_array_equal(particles.rho[~fluid], scene.rho[~fluid])  # walls untouched
    assert np.abs(particles.rho - scene.rho)[fluid].max() > 1.0  # the filter did something


@pytest.mark.parametrize("name", list(FILTERS))
@pytest.mark.parametrize("walls", ["repulsive", "dynamic"])
def test_density_filter_keeps_uniform_fluid_at_rho0_beside_denser_walls(name: str, walls: str):
    """A regular lattice at rho0 with equal masses stays at rho0 everywhere, beside walls 2 %
    denser too: wall particles, dynamic ones included, do not enter the sums (averaged in,
    a dynamic bed's excess density under waves swelled the water column)."""
    scene = make_scene(walls, seed=6)
    fluid = scene.kind == 0
    xs, zs = np.meshgrid(DX * (np.arange(16) + 0.5), DX * (np.arange(10) + 0.5), indexing="ij")
    x, z = scene.x.copy(), scene.z.copy()
    x[fluid], z[fluid] = xs.ravel(), zs.ravel()
    rho = np.where(fluid, RHO0, 1.02 * RHO0)
    scene = scene._replace(x=x, z=z, rho=rho, m=np.full(x.size, RHO0 * DX * DX))
    kernel = "wendland_c2" if walls == "repulsive" else "cubic_spline"
    physics, _ = make_terms(kernel, "artificial", walls, True)
    particles = particles_of(scene)
    start, index = neighbours(particles)
    FILTERS[name][0](physics, particles, start, index, allocate_rates(x.size))

    np.testing.assert_allclose(particles.rho[fluid], RHO0, rtol=1e-13)
    np.testing.assert_array_equal(particles.rho[~fluid], 1.02 * RHO0)


# ---------------------------------------------------------------------------------------------
# MLS filter against the Shepard filter at a free surface


def hydrostatic_column(kernel: str) -> tuple[Physics, Particles, np.ndarray]:
    """A jittered fluid block with random masses whose densities are the linearised
    hydrostatic rho0 + rho0 g (top - z)/c0^2; its top, right and paddle-side edges are free
    surfaces for the filters (repulsive walls do not enter their sums)."""
    scene = make_scene("repulsive", seed=7)
    fluid = scene.kind == 0
    top = scene.z[fluid].max()
    hydrostatic = RHO0 + RHO0 * G * (top - scene.z) / C0**2
    scene = scene._replace(rho=np.where(fluid, hydrostatic, RHO0))
    physics, _ = make_terms(kernel, "artificial", "repulsive", False)
    return physics, particles_of(scene), hydrostatic


@pytest.mark.parametrize("kernel", ["wendland_c2", "quadratic"])
def test_mls_filter_leaves_a_hydrostatic_density_alone_up_to_the_surface(kernel: str) -> None:
    """First-order MLS reproduces a density linear in z exactly, at the surface too."""
    physics, particles, hydrostatic = hydrostatic_column(kernel)
    fluid = particles.kind == 0
    mls_filter(physics, particles, *neighbours(particles), allocate_rates(fluid.size))
    np.testing.assert_allclose(particles.rho[fluid], hydrostatic[fluid], rtol=1e-12)


def test_shepard_filter_raises_the_density_of_the_surface() -> None:
    """The Shepard filter is exact for a uniform density only: a surface particle takes its
    neighbours' mean, all below it, and so a density of some depth below the surface (the
    pressure that gives lifts the surface: the swelling of docs/validation/water_swelling.md).
    Within the fluid the weights are near symmetric: the jitter scatters the density either
    way, with no bias."""
    physics, particles, hydrostatic = hydrostatic_column("wendland_c2")
    fluid = particles.kind == 0
    shepard_filter(physics, particles, *neighbours(particles), allocate_rates(fluid.size))
    top = particles.z[fluid].max()
    surface = fluid & (particles.z > top - 0.5 * DX)
    excess_depth = (particles.rho - hydrostatic)[surface] * C0**2 / (RHO0 * G)
    assert np.all(excess_depth > 0.1 * H)  # as if each sat a tenth of h deeper or more
    interior = fluid & (particles.z < top - 2.5 * H) & (particles.z > 2.5 * H)
    interior &= (particles.x > 2.5 * H) & (particles.x < particles.x[fluid].max() - 2.5 * H)
    assert np.count_nonzero(interior) > 10
    interior_excess = (particles.rho - hydrostatic)[interior] * C0**2 / (RHO0 * G)
    assert abs(interior_excess.mean()) < 0.1 * excess_depth.mean()


def test_sps_stress_lags_one_evaluation_unless_fresh() -> None:
    """A non-fresh evaluation uses the stress the previous one found and leaves the stress of
    its own state for the next; a fresh one computes its own first."""
    scene = make_scene("dynamic", seed=9)
    physics, _ = make_terms("wendland_c2", "laminar_sps", "dynamic", True)
    particles = particles_of(scene)
    start, index = neighbours(particles)
    first = evaluate_rates(physics, particles, start, index, allocate_rates(scene.x.size))
    again = evaluate_rates(physics, particles, start, index, first, fresh=False)
    for name in FIELDS:  # the same state: the lagged stress is the present one
        np.testing.assert_array_equal(getattr(again, name), getattr(first, name), err_msg=name)
    stirred = particles._replace(u=particles.u * 1.7 + 0.1 * particles.z)
    lagged = evaluate_rates(physics, stirred, start, index, again, fresh=False)
    exact = evaluate_rates(physics, stirred, start, index, allocate_rates(scene.x.size))
    fluid = scene.kind == 0
    assert not np.allclose(lagged.ax[fluid], exact.ax[fluid], rtol=1e-12, atol=0.0)
    for name in ("txx", "txz", "tzz"):  # the stress it leaves is the stirred state's
        np.testing.assert_allclose(getattr(lagged, name), getattr(exact, name), rtol=1e-12)
