"""Validation: still water keeps its level under each density re-initialisation.

Case: cases/hydrostatic_tank.toml (1 m deep, 1 m long, dx = 0.05 m, Wendland C2 at h = 2 dx,
dynamic walls, artificial viscosity 0.1) at the Saville cases' stiffness, c0 = 10 sqrt(g H),
for 10 s, with each density treatment. The level is the mean over the tank's inner columns
(one dx wide, 0.2-0.8 m) of the highest fluid particle.

- MLS filter every 30 steps and delta-SPH 0.1: the level moves by less than 0.1 dx
  (measured 2026-12-17: +0.05 dx and -0.07 dx; delta-SPH settles a little at the start).
- Shepard filter every 30 steps: the level *rises* by more than 0.2 dx (measured +0.33 dx by
  10 s, +0.65 dx by 20 s, and on): the filter gives the surface particles the density of
  their neighbours below them, the pressure that gives lifts them, and each filtering lifts
  them again (tests/unit/test_rates.py; docs/validation/water_swelling.md). This pins the
  defect down; it is why the Shepard filter is no longer the default.
"""

from __future__ import annotations

import meshio
import numpy as np
import pytest

import sphflume
from sphflume.output.vtu import read_pvd

pytestmark = pytest.mark.validation

DX = 0.05
INNER = (0.2, 0.8)  # m: the columns away from the side walls
TREATMENTS = {
    "mls": '{kind="mls", interval=30}',
    "delta_sph": '{kind="delta_sph", delta=0.1}',
    "shepard": '{kind="shepard", interval=30}',
}


def level(x: np.ndarray, z: np.ndarray) -> float:
    """Mean over the inner one-dx columns of the highest particle's z."""
    inner = (x > INNER[0]) & (x < INNER[1])
    columns = np.floor(x[inner] / DX).astype(int)
    tops = [z[inner][columns == c].max() for c in np.unique(columns)]
    return float(np.mean(tops))


@pytest.fixture(scope="module", params=list(TREATMENTS))
def rise(request, tmp_path_factory, cases_dir) -> tuple[str, float]:
    """(treatment, rise of the level over 10 s in units of dx)."""
    out = tmp_path_factory.mktemp(f"still_{request.param}")
    overrides = [
        f"numerics.density_treatment={TREATMENTS[request.param]}",
        "fluid.sound_speed_coefficient=10",
        "run.duration=10",
        "output.snapshot_interval=10",
    ]
    result = sphflume.run(cases_dir / "hydrostatic_tank.toml", out, overrides=overrides, threads=1)
    assert result.summary["status"] == "completed"
    first = meshio.read(out / read_pvd(out / "particles.pvd")[0].file)
    fluid0 = first.point_data["kind"] == 0
    x0, z0 = first.points[fluid0, 0], first.points[fluid0, 2]
    p = result.particles
    fluid = p.kind == 0
    lift = level(p.x[fluid], p.z[fluid]) - level(x0, z0)
    return request.param, lift / DX


def test_the_level_stays_or_the_shepard_filter_lifts_it(rise) -> None:
    treatment, lift = rise
    if treatment == "shepard":
        assert lift > 0.2
    else:
        assert abs(lift) < 0.1
