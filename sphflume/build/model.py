"""A built case's model: its physics, particles, domain, paddle and density filter assembled into a
:class:`~sphflume.simulation.model.Model`.
"""

from __future__ import annotations

from typing import Any

from sphflume.build.paddle import paddle_motion
from sphflume.build.scene import domain_box, initial_particles, make_physics
from sphflume.build.setup import Setup
from sphflume.case.schema import MLSFilter, ShepardFilter
from sphflume.simulation.model import Model
from sphflume.sph.state import MLSPass, ShepardPass


def make_model(setup: Setup) -> Model:
    numerics = setup.case.numerics
    treatment = numerics.density_treatment
    return Model(
        make_physics(setup),
        initial_particles(setup),
        domain_box(setup),
        paddle_motion(setup),
        cfl=numerics.cfl,
        integrator=numerics.integrator,
        density_filter=density_filter(treatment),
        bed_z=float(setup.profile.bed[0, 1]),
        drain_zone=setup.drain_zone,
        return_zone=setup.return_zone,
        spacing=setup.dx,
    )


def density_filter(treatment: Any) -> tuple[Any, int] | None:
    """The filter pass and its interval in steps of a periodic density re-initialisation."""
    if isinstance(treatment, ShepardFilter):
        return ShepardPass(), treatment.interval
    if isinstance(treatment, MLSFilter):
        return MLSPass(), treatment.interval
    return None
