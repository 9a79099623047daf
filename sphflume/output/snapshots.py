"""Particle snapshots of a run: snapshots/*.vtu on the snapshot schedule, the particles.pvd
collection that lists them and the ParaView state that opens them (a
:class:`~sphflume.output.writers.Writer`)."""

from __future__ import annotations

import math
from pathlib import Path
from typing import Any

import numpy as np

from sphflume.output.paraview_state import write_paraview_state
from sphflume.output.vtu import PARTICLE_KINDS, PvdCollection
from sphflume.time_stepping.schedule import Every
from sphflume.version import __version__


class SnapshotWriter:
    """Writes every particle's position, velocity, pressure, density, kind, mass and smoothing
    length at each snapshot time."""

    name = "snapshots"

    def __init__(
        self,
        setup: Any,
        out_dir: Path,
        box: tuple[float, float, float, float],
        *,
        overwrite: bool,
    ):
        self.setup, self.out_dir, self.box, self.overwrite = setup, out_dir, box, overwrite
        self.schedule = Every(setup.case.output.snapshot_interval)
        self.collection: PvdCollection | None = None

    def start(self, run: Any) -> None:
        case = self.setup.case
        self.collection = PvdCollection(self.out_dir, overwrite=self.overwrite)
        write_paraview_state(
            self.out_dir,
            case=case.case.name,
            version=__version__,
            box=self.box,
            h=self.setup.h,
            kernel=case.numerics.kernel,
            kinds=PARTICLE_KINDS,
        )
        self.write(run)

    def resume(self, t: float, state: dict[str, Any]) -> None:
        self.collection = PvdCollection.resume(self.out_dir, after=t)

    def write(self, run: Any) -> None:
        p = run.model.particles
        # mass and h: what ParaView's SPH interpolators need besides the density
        smoothing = np.full(p.x.size, self.setup.h)
        self.collection.add(
            run.t,
            p.x,
            p.z,
            p.u,
            p.w,
            run.pressures(),
            p.rho,
            p.kind,
            {"mass": p.m, "smoothing_length": smoothing},
            extra_units={"mass": "kg/m", "smoothing_length": "m"},
        )

    def flush(self) -> None:
        """Nothing to do: each snapshot and the collection are written whole when added."""

    def state(self) -> dict[str, Any]:
        return {}  # the collection is read back from particles.pvd

    @property
    def last_time(self) -> float:
        """The time of the last snapshot written (-inf before the first)."""
        entries = self.collection.entries if self.collection is not None else ()
        return entries[-1].time if entries else -math.inf

    def summary_items(self, run: Any) -> dict[str, Any]:
        return {"snapshots": len(self.collection.entries)}
