"""End to end: `sphflume run` writes what ParaView opens, a complete summary, and the same
numbers on 1 and 2 threads."""

from __future__ import annotations

import json
import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
import vtk
from vtk.util.numpy_support import vtk_to_numpy

SHORT = ["--set", "run.duration=0.02", "--set", "output.snapshot_interval=0.01"]
SUMMARY_KEYS = {
    "status",
    "steps",
    "simulated_time_s",
    "wall_time_s",
    "compile_time_s",
    "particles",
    "particle_steps_per_s",
    "balance",
}


def run_cli(case: Path, out: Path, threads: int, *extra: str) -> subprocess.CompletedProcess:
    env = dict(os.environ, NUMBA_NUM_THREADS=str(threads))
    command = [sys.executable, "-m", "sphflume", "run", str(case), "--out", str(out), *extra]
    return subprocess.run(command, env=env, capture_output=True, text=True, timeout=600)


@pytest.fixture(scope="module")
def runs(tmp_path_factory, cases_dir):
    root = tmp_path_factory.mktemp("runs")
    done = {}
    for threads in (1, 2):
        out = root / f"threads{threads}"
        result = run_cli(cases_dir / "dam_break.toml", out, threads, *SHORT)
        assert result.returncode == 0, result.stderr
        done[threads] = out
    return done


def read_vtu(path: Path):
    reader = vtk.vtkXMLUnstructuredGridReader()
    reader.SetFileName(str(path))
    reader.Update()
    return reader.GetOutput()


def assert_same_snapshot(one, two) -> None:
    """Bit-identical positions, velocities, pressures and densities."""
    np.testing.assert_array_equal(
        vtk_to_numpy(one.GetPoints().GetData()), vtk_to_numpy(two.GetPoints().GetData())
    )
    for name in ("velocity", "pressure", "density"):
        np.testing.assert_array_equal(
            vtk_to_numpy(one.GetPointData().GetArray(name)),
            vtk_to_numpy(two.GetPointData().GetArray(name)),
        )


def pvd_entries(path: Path) -> list[tuple[float, str]]:
    parser = vtk.vtkXMLDataParser()
    parser.SetFileName(str(path))
    assert parser.Parse() == 1
    collection = parser.GetRootElement().GetNestedElement(0)
    entries = []
    for k in range(collection.GetNumberOfNestedElements()):
        element = collection.GetNestedElement(k)
        entries.append((float(element.GetAttribute("timestep")), element.GetAttribute("file")))
    return entries


def test_summary_has_the_contract_keys(runs) -> None:
    summary = json.loads((runs[1] / "summary.json").read_text())
    assert set(summary) >= SUMMARY_KEYS
    assert summary["status"] == "completed"
    assert summary["simulated_time_s"] == pytest.approx(0.02, abs=1e-15)
    assert summary["balance"]["particles_lost"] == 0
    assert summary["compile_time_s"] >= 0.0
    assert summary["particles"]["total"] == summary["particles"]["fluid"] + (
        summary["particles"]["wall"] + summary["particles"]["paddle"]
    )


def test_paraview_reads_the_time_series(runs) -> None:
    entries = pvd_entries(runs[1] / "particles.pvd")
    assert [t for t, _ in entries] == pytest.approx([0.0, 0.01, 0.02], abs=1e-15)
    for time, file in entries:
        grid = read_vtu(runs[1] / file)
        assert grid.GetFieldData().GetArray("TimeValue").GetValue(0) == pytest.approx(time)
        data = grid.GetPointData()
        assert data.GetArray("velocity").GetNumberOfComponents() == 3
        for name, unit in (("velocity", "m/s"), ("pressure", "Pa"), ("density", "kg/m^3")):
            array = data.GetArray(name)
            assert array.GetInformation().Get(vtk.vtkDataArray.UNITS_LABEL()) == unit
        kinds = set(np.unique(vtk_to_numpy(data.GetArray("kind"))))
        assert kinds == {0, 1}
        assert (
            grid.GetNumberOfPoints()
            == json.loads((runs[1] / "summary.json").read_text())["particles"]["total"]
        )


def test_results_do_not_depend_on_the_thread_count(runs) -> None:
    last = pvd_entries(runs[1] / "particles.pvd")[-1][1]
    assert_same_snapshot(read_vtu(runs[1] / last), read_vtu(runs[2] / last))


def test_an_existing_run_is_not_overwritten(runs, cases_dir) -> None:
    result = run_cli(cases_dir / "dam_break.toml", runs[1], 1, *SHORT)
    assert result.returncode == 2
    assert "--overwrite" in result.stderr
    assert "Traceback" not in result.stderr


def test_the_sps_and_paddle_path_does_not_depend_on_the_thread_count(tmp_path, data_dir) -> None:
    """The flat flume takes the SPS pair path, repulsive walls and a moving paddle."""
    outputs = []
    for threads in (1, 2):
        out = tmp_path / f"flume{threads}"
        extra = ["--set", "run.duration=0.01", "--set", "output.snapshot_interval=0.01"]
        result = run_cli(data_dir / "flat_flume.toml", out, threads, *extra)
        assert result.returncode == 0, result.stderr
        outputs.append(read_vtu(out / pvd_entries(out / "particles.pvd")[-1][1]))
    assert_same_snapshot(*outputs)
