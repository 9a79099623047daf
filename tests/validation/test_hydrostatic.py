"""Validation: water at rest in a closed tank stays at rest (DESIGN section 3.3).

Case: cases/hydrostatic_tank.toml (1 m deep, 1 m long, dx = 0.05 m, Wendland C2, dynamic walls,
delta-SPH,
artificial viscosity alpha = 0.1, c0 = 20 sqrt(g H)). After 5 s:
- the pressure at the bed (fluid particles within 1.5 dx of it, Shepard-free mean) within 3 % of
  rho0 g H;
- the largest fluid speed below 1 % of sqrt(g H);
- no fluid particle outside the tank; mass exactly conserved.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

import sphflume
from sphflume.output.vtu import read_pvd

pytestmark = pytest.mark.validation

H, G, RHO0 = 1.0, 9.81, 1000.0


# each integrator with the dynamic walls, and the modified dynamic walls (mDBC)
SCHEMES = [
    ("predictor_corrector", "dynamic"),
    ("leapfrog", "dynamic"),
    ("predictor_corrector", "modified_dynamic"),
]


@pytest.fixture(scope="module", params=SCHEMES, ids=["-".join(s) for s in SCHEMES])
def tank(request, tmp_path_factory, cases_dir):
    """The tank with either integrator (the leapfrog: one force evaluation per step), and with
    modified dynamic walls."""
    out = tmp_path_factory.mktemp("tank")
    integrator, walls = request.param
    scheme = [f'numerics.integrator="{integrator}"', f'walls.kind="{walls}"']
    return sphflume.run(cases_dir / "hydrostatic_tank.toml", out, overrides=scheme, threads=1)


def test_run_completes_without_losses(tank) -> None:
    assert tank.summary["status"] == "completed"
    assert tank.summary["simulated_time_s"] == pytest.approx(5.0, abs=1e-12)
    assert tank.summary["balance"]["particles_lost"] == 0


def test_water_stays_at_rest(tank) -> None:
    p = tank.particles
    fluid = p.kind == 0
    speed = np.hypot(p.u[fluid], p.w[fluid]).max()
    assert speed < 0.01 * math.sqrt(G * H)


def test_bed_pressure_is_hydrostatic(tank) -> None:
    p = tank.particles
    fluid = p.kind == 0
    dx = 0.05
    near_bed = fluid & (p.z < 1.5 * dx)
    pressure = 20.0**2 * G * H * RHO0 / 7.0 * ((p.rho[near_bed] / RHO0) ** 7 - 1.0)
    # extrapolate each particle's pressure to the bed with the hydrostatic gradient
    at_bed = pressure + RHO0 * G * p.z[near_bed]
    assert at_bed.mean() == pytest.approx(RHO0 * G * H, rel=0.03)


def test_no_particle_crossed_a_wall_and_mass_is_conserved(tank) -> None:
    p = tank.particles
    fluid = p.kind == 0
    assert np.all((p.x[fluid] > 0.0) & (p.x[fluid] < 1.0) & (p.z[fluid] > 0.0))
    balance = tank.summary["balance"]
    assert balance["fluid_mass_final_kg_per_m"] == balance["fluid_mass_initial_kg_per_m"]
    assert balance["fluid_particles_final"] == balance["fluid_particles_initial"]


def test_snapshots_cover_the_run(tank) -> None:
    times = [entry.time for entry in read_pvd(tank.out_dir / "particles.pvd")]
    assert times == pytest.approx([0.5 * k for k in range(11)], abs=1e-12)
