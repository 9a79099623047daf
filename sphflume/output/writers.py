"""The interface between the simulation loop and its outputs: each output of a run is a writer
with a schedule, and the loop calls every writer through these methods alone.

A new output is one new module with a class of this shape, and one line where
:class:`~sphflume.simulation.loop.Simulation` lists its writers. The writers of today are the
particle snapshots (:class:`~sphflume.output.snapshots.SnapshotWriter`: VTU/PVD and the ParaView
state) and the measured series (:class:`~sphflume.probes.recorder.Recorder`: gauges.csv,
pressures.csv, overtopping.csv, paddle.csv and the overtopping statistics).
"""

from __future__ import annotations

from typing import Any, Protocol

from sphflume.time_stepping.schedule import Every


class Writer(Protocol):
    """An output of a run. ``run`` below is the running
    :class:`~sphflume.simulation.loop.Simulation`: its ``t``, ``model``, ``setup`` and
    ``pressures()`` are what a writer reads.

    The loop lands a step on every writer's next scheduled time, calls :meth:`write` at each
    (in the order the writers are listed), and flushes every writer at each snapshot, at each
    checkpoint and at the end of the run.
    """

    name: str  # the checkpoint keeps the state of the writer named "recorder" (its HDF5 group)
    schedule: Every  # when it writes, in simulated time

    def start(self, run: Any) -> None:
        """A fresh run at t = 0: create the files and write the first output."""

    def resume(self, t: float, state: dict[str, Any]) -> None:
        """Continue after a checkpoint at time t, with the :meth:`state` it kept."""

    def write(self, run: Any) -> None:
        """Write the output of the present state (at a scheduled time)."""

    def flush(self) -> None:
        """Put everything written so far into the files."""

    def state(self) -> dict[str, Any]:
        """What a checkpoint must hold to continue this output ({} if the files suffice)."""

    def summary_items(self, run: Any) -> dict[str, Any]:
        """This output's keys of summary.json."""
