"""The run's outputs are writers of one interface (sphflume.output.writers.Writer), and the loop
calls them through it: the snapshots and the series of a short run land on their schedules."""

from __future__ import annotations

import inspect

import sphflume
from sphflume.output.snapshots import SnapshotWriter
from sphflume.output.writers import Writer
from sphflume.probes.recorder import Recorder
from sphflume.simulation.loop import Simulation

METHODS = [
    name for name, member in vars(Writer).items() if inspect.isfunction(member) and name[0] != "_"
]


def test_every_output_of_the_loop_has_the_writer_methods() -> None:
    assert set(METHODS) == {"start", "resume", "write", "flush", "state", "summary_items"}
    for writer in (SnapshotWriter, Recorder):
        assert isinstance(writer.name, str)
        for name in METHODS:
            method = getattr(writer, name)
            expected = inspect.signature(getattr(Writer, name)).parameters
            assert list(inspect.signature(method).parameters) == list(expected), (writer, name)


def test_the_loop_lands_on_each_writers_schedule(cases_dir, tmp_path) -> None:
    built = sphflume.setup(
        cases_dir / "hydrostatic_tank.toml",
        ["run.duration=0.02", "output.snapshot_interval=0.01", "output.probe_interval=0.005"],
    )
    simulation = Simulation(built, tmp_path, overwrite=False, resume=False)
    assert [writer.name for writer in simulation.writers] == ["snapshots", "recorder"]
    times = []
    write = simulation.snapshot_writer.write

    def recorded(run) -> None:
        times.append(run.t)
        write(run)

    simulation.snapshot_writer.write = recorded
    while simulation.t < 0.02:
        simulation.step(0.02)
    assert times == [0.01, 0.02]  # landed on exactly, not just passed
    assert simulation.snapshot_writer.summary_items(simulation) == {"snapshots": 3}
