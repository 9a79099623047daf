"""Modified dynamic walls (mDBC, English et al. 2022): a wall particle's density is the fluid's
at its ghost node, continued across the wall along the fluid's density gradient."""

from __future__ import annotations

import numpy as np
import pytest

from sphflume.build.model import make_model
from sphflume.build.setup import build_setup
from sphflume.case.io import validate_case
from sphflume.geometry.lattice import FLUID, PADDLE, WALL
from sphflume.sph.cells import make_cell_grid
from sphflume.sph.neighbours import build_point_neighbour_list
from sphflume.sph.rates import run_pass
from sphflume.sph.state import MirrorPass
from sphflume.studies.standing_wave import tank_case

DX, DEPTH, LENGTH = 0.05, 0.5, 1.5


def test_the_point_list_holds_the_particles_within_the_radius_of_each_point() -> None:
    rng = np.random.default_rng(3)
    x, z = rng.uniform(0.0, 2.0, 400), rng.uniform(0.0, 1.0, 400)
    qx, qz = rng.uniform(-0.1, 2.1, 60), rng.uniform(-0.1, 1.1, 60)
    qx[7] = qz[7] = np.nan
    radius = 0.23
    grid = make_cell_grid(0.0, 2.0, 0.0, 1.0, cell_size=0.25)
    start, index = build_point_neighbour_list(grid, x, z, qx, qz, radius)
    for q in range(qx.size):
        near = np.flatnonzero(np.hypot(x - qx[q], z - qz[q]) < radius)
        assert sorted(index[start[q] : start[q + 1]]) == sorted(near)
    assert start[8] == start[7]  # the NaN point has no particle near it


def tank_model(walls: dict):
    """A tank with its walls 0.5 m above the water (tank_case's margin is 4 amplitudes)."""
    case = tank_case(DX, DEPTH, LENGTH, 0.1, {"walls": walls})
    return make_model(build_setup(validate_case(case)))


def mirrored(model, fluid_rho) -> np.ndarray:
    """Wall densities after the mirror pass, the fluid's densities set to ``fluid_rho(z)``."""
    p = model.particles
    fluid = p.kind == FLUID
    p.rho[fluid] = fluid_rho(p.z[fluid])
    start, index = model.neighbour_list(p)
    ghosts = model._ghost_list(p)
    run_pass(MirrorPass(), model.physics, p, *ghosts, model.rates)
    return p.rho


def test_a_wall_continues_a_density_linear_in_depth_below_the_bed_and_beside_the_walls() -> None:
    """The first-order fit at the ghost node is exact for a linear density: every wall
    particle whose ghost node's support lies in the water, away from the corners, takes the
    linear profile's value at its own position (below the bed, behind the end walls)."""
    model = tank_model({"kind": "modified_dynamic"})
    p, h = model.particles, model.physics.h
    rho0 = model.physics.eos.rho0
    surface = float(p.z[p.kind == FLUID].max()) + 0.5 * DX

    def profile(z):
        return rho0 * (1.0 + 0.02 * (surface - z))

    rho = mirrored(model, profile)
    walls = np.flatnonzero((p.kind == WALL) | (p.kind == PADDLE))
    gx, gz = p.x[walls] + p.nx[walls], p.z[walls] + p.nz[walls]
    under_water = gz < surface - 2 * h
    off_the_ends, off_the_bed = (gx > 2 * h) & (gx < LENGTH - 2 * h), gz > 2 * h
    inside = under_water & (off_the_ends | off_the_bed) & (gx > -DX) & (gx < LENGTH + DX)
    assert inside.sum() > 30
    checked = walls[inside]
    assert np.allclose(rho[checked], profile(p.z[checked]), rtol=1e-9, atol=0.0)
    assert np.any(p.z[checked] < 0.0) and np.any(p.x[checked] < 0.0)


def test_a_dry_wall_and_one_under_tension_take_rho0() -> None:
    model = tank_model({"kind": "modified_dynamic"})
    p, h = model.particles, model.physics.h
    rho0 = model.physics.eos.rho0
    walls = (p.kind == WALL) | (p.kind == PADDLE)
    rho = mirrored(model, lambda z: np.full(z.size, 0.99 * rho0))  # water in tension
    assert np.all(rho[walls] == rho0)
    rho = mirrored(model, lambda z: np.full(z.size, 1.02 * rho0))
    dry = walls & (p.z > DEPTH + 2 * h)  # no water within 2h of its ghost node
    assert dry.sum() > 20 and np.all(rho[dry] == rho0)
    assert np.allclose(rho[walls & (p.z < DEPTH - 2 * h)], 1.02 * rho0, rtol=1e-12)


def test_modified_dynamic_walls_keep_their_densities_out_of_the_integration() -> None:
    """Only the fluid integrates continuity; the walls' densities are the mirror's."""
    modified = tank_model({"kind": "modified_dynamic"})
    assert np.array_equal(modified.evolves, modified.particles.kind == FLUID)
    assert tank_model({"kind": "dynamic"}).evolves.all()


def test_a_square_tank_s_walls_are_the_fluid_lattice_continued_and_mirror_into_the_water():
    """Centred along each side and filled behind the square corners, the wall particles are
    the lattice points of the four layers around the tank, each once; each one's ghost node is
    its mirror image through the nearest point of the tank's outline."""
    model = tank_model({"kind": "modified_dynamic"})
    p = model.particles
    walls = p.kind != FLUID
    x, z = p.x[walls], p.z[walls]
    i, j = np.round(x / DX - 0.5), np.round(z / DX - 0.5)
    assert np.allclose(x, (i + 0.5) * DX) and np.allclose(z, (j + 0.5) * DX)
    top = round(float(z.max()) / DX - 0.5)
    expected = {
        (a, b)
        for a in range(-4, round(LENGTH / DX) + 4)
        for b in range(-4, top + 1)
        if not (0 <= a < round(LENGTH / DX) and b >= 0)
    }
    assert sorted(zip(i.astype(int), j.astype(int), strict=True)) == sorted(expected)
    ghost_x, ghost_z = x + p.nx[walls], z + p.nz[walls]
    nearest_x = np.clip(x, 0.0, LENGTH)
    nearest_z = np.maximum(z, 0.0)
    side = (x < 0.0) | (x > LENGTH)
    nearest_z[~side] = 0.0
    assert np.allclose(ghost_x, 2 * nearest_x - x) and np.allclose(ghost_z, 2 * nearest_z - z)


@pytest.mark.parametrize("integrator", ["predictor_corrector", "leapfrog"])
def test_still_water_between_modified_dynamic_walls_stays_still(integrator: str) -> None:
    """A tank at rest stays at rest: from 1.5 s to 2 s (after the surface has settled against
    the walls: up to 8 % of sqrt(g d) in the first half second) no fluid particle moves faster
    than 5 % of sqrt(g d) (2-3.5 % at dx = d/10), and the bed below the water carries its
    hydrostatic pressure: the bed's wall particles continue the water's density profile below
    the bed, within 2 % of its excess over rho0."""
    case = tank_case(DX, DEPTH, LENGTH, 0.0, {"walls": {"kind": "modified_dynamic"}})
    case["numerics"]["integrator"] = integrator
    setup = build_setup(validate_case(case))
    model = make_model(setup)
    t, fastest = 0.0, 0.0
    while t < 2.0:
        dt = model.rates_and_timestep(t)
        model.advance(t, dt)
        t += dt
        if t > 1.5:
            p = model.particles
            fluid = p.kind == FLUID
            fastest = max(fastest, float(np.hypot(p.u[fluid], p.w[fluid]).max()))
    assert fastest < 0.05 * np.sqrt(setup.g * DEPTH), fastest
    p = model.particles
    rho0 = model.physics.eos.rho0
    bed = (p.kind == WALL) & (p.z < 0.0) & (p.x > 0.3) & (p.x < LENGTH - 0.3)
    model.rates_and_timestep(t)  # the walls' densities of the present state
    column = (p.kind == FLUID) & (p.x > 0.3) & (p.x < LENGTH - 0.3) & (p.z < DEPTH - 4 * DX)
    profile = np.polyfit(p.z[column], p.rho[column], 1)  # the water's, hydrostatic: linear
    assert profile[0] < 0.0
    expected = np.polyval(profile, p.z[bed])
    assert np.allclose(p.rho[bed] - rho0, expected - rho0, rtol=0.02)


def test_the_layers_behind_a_convex_corner_are_not_doubled(cases_dir) -> None:
    """Behind the Saville structure's crest edges the two sides' layers overlap (on the
    lattice, at the same points): no two wall particles are left closer than dx/2."""
    from sphflume.case.io import read_case

    data = read_case(cases_dir / "saville" / "config1.toml").model_dump()
    data["walls"] = {"kind": "modified_dynamic"}
    data["numerics"]["particle_spacing"] = 0.1
    lattice = build_setup(validate_case(data)).lattice
    walls = lattice.kind != FLUID
    x, z = lattice.x[walls], lattice.z[walls]
    gaps = np.hypot(x[:, None] - x[None, :], z[:, None] - z[None, :])
    np.fill_diagonal(gaps, np.inf)
    assert gaps.min() >= 0.05 * (1 - 1e-9)
