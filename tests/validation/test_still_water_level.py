"""Validation: still water keeps its level under each density re-initialisation.

Case: cases/hydrostatic_tank.toml (1 m deep, 1 m long, dx = 0.05 m, Wendland C2 at h = 2 dx,
dynamic walls, artificial viscosity 0.1) at the Saville cases' stiffness, c0 = 10 sqrt(g H),
for 10 s, with each density treatment. The level is the mean over the tank's inner columns
(one dx wide, 0.2-0.8 m) of the highest fluid particle.

- delta-SPH 0.1 (with its hydrostatic correction), the default: the level moves by less than
  0.1 dx (measured 2026-12-17: -0.07 dx by 10 s, -0.09 dx by 20 s, levelling off: it settles
  a little at the start).
- The periodic filters, with the fluid alone in their sums, drift, each its own way (pinned
  here so that a change to either is seen):
  - Shepard every 30 steps *lifts* the level by more than 0.1 dx (measured +0.15 dx by 10 s,
    +0.32 dx by 20 s, on and on): it gives each surface particle its neighbours' mean
    density, all from below, so the pressure of some depth below the surface, which lifts
    it at each filtering (tests/unit/test_rates.py); at the bed the bias is the other way.
  - MLS every 30 steps, exact for the hydrostatic density, *lowers* it by more than 0.1 dx
    (measured -0.15 dx by 10 s, -0.26 dx by 20 s); likely (not checked) because it resets
    the fluid beside the walls to the linear density of the fluid above, below the density
    with which that fluid stands off the wall particles, so the water settles a little
    towards the walls each time.
  With the walls in the sums (before 2026-12-17) the MLS filter kept this tank's level
  (+0.05 dx) but both filters swelled the water under waves (docs/validation/
  water_swelling.md).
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


def test_delta_sph_keeps_the_level_and_the_filters_drift(rise) -> None:
    treatment, lift = rise
    if treatment == "shepard":
        assert lift > 0.1
    elif treatment == "mls":
        assert lift < -0.1
    else:
        assert abs(lift) < 0.1
