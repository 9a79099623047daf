"""Validation: dam break on a dry bed against Martin & Moyce (1952), DESIGN section 3.3.

Case: cases/dam_break.toml (a = 0.05715 m, column a x 2a, dx = a/20, Wendland C2 kernel,
dynamic walls, delta-SPH, alpha = 0.05, c0 = 20 sqrt(g 2a)). The surge front is the largest x
of the fluid particles, sampled from the snapshots (every 0.01 s) and interpolated to the
data's T* = t sqrt(2 g / a).

Measured (docs: dam break, machine, commit): the front leads the data at every point with
T* <= 3. With the defaults (h = 2 dx) the RMS relative error is 4.96 % at dx = a/20 but 9.7 %
at a/40 (at h = 1.3 dx: 8.5 %, quadratic kernel 7.6 % and 11.6 % at a/40): the front converges
to a position about 10 % ahead of the data, the known lead of a simulated instantaneous release
over the experiment, whose gate took time to lift (DESIGN section 3.3), and the a/20 figure
meets the issue's 5 % only because the coarse run's lag offsets that lead. This test guards the
measured behaviour (leads the data, RMS below 10 %) and is not a claim that 5 % holds.
"""

from __future__ import annotations

import math

import meshio
import numpy as np
import pytest

import sphflume
from sphflume.output.vtu import read_pvd

pytestmark = pytest.mark.validation

A, G = 0.05715, 9.81


def reference(data_dir):
    data = np.loadtxt(data_dir / "dam_break_martin_moyce_n2_2.csv", delimiter=",", skiprows=6)
    return data[data[:, 0] <= 3.0]


# each integrator with the dynamic walls, and the modified dynamic walls (mDBC)
SCHEMES = [
    ("predictor_corrector", "dynamic"),
    ("leapfrog", "dynamic"),
    ("predictor_corrector", "modified_dynamic"),
]


@pytest.fixture(scope="module", params=SCHEMES, ids=["-".join(s) for s in SCHEMES])
def front(request, tmp_path_factory, cases_dir):
    """The front with either integrator (the leapfrog: one force evaluation per step), and with
    modified dynamic walls."""
    out = tmp_path_factory.mktemp("dam_break")
    integrator, walls = request.param
    scheme = [f'numerics.integrator="{integrator}"', f'walls.kind="{walls}"']
    result = sphflume.run(cases_dir / "dam_break.toml", out, overrides=scheme, threads=1)
    assert result.summary["status"] == "completed"
    t_star, z_star = [], []
    for entry in read_pvd(out / "particles.pvd"):
        mesh = meshio.read(out / entry.file)
        fluid = mesh.point_data["kind"] == 0
        t_star.append(entry.time * math.sqrt(2.0 * G / A))
        z_star.append(mesh.points[fluid, 0].max() / A)
    return np.array(t_star), np.array(z_star), result


def test_no_particle_lost(front) -> None:
    assert front[2].summary["balance"]["particles_lost"] == 0


def test_front_against_martin_moyce(front, data_dir) -> None:
    t_star, z_star, _ = front
    ref = reference(data_dir)
    simulated = np.interp(ref[:, 0], t_star, z_star)
    relative = (simulated - ref[:, 1]) / ref[:, 1]
    rms = math.sqrt(np.mean(relative**2))
    assert np.all(relative > 0.0), "the simulated front is expected to lead the experiment"
    assert rms < 0.10, f"RMS relative error {rms:.1%}"
