"""Output files: VTU snapshots and the PVD collection (read back with VTK), CSV series, JSON."""

from __future__ import annotations

import json
import math
import os
from pathlib import Path

import meshio
import numpy as np
import pytest

from sphflume.output import atomic, vtu
from sphflume.output.atomic import atomic_path, atomic_write_bytes, atomic_write_text
from sphflume.output.series import CsvSeries
from sphflume.output.summary import write_json
from sphflume.output.vtu import PvdCollection, PvdEntry, read_pvd, write_snapshot

vtk = pytest.importorskip("vtk")
from vtk.util.numpy_support import vtk_to_numpy  # noqa: E402  (needs the skip above)

VTK_VERTEX = 1


# ------------------------------------------------------------------------------------- helpers


def particles(n: int = 7, seed: int = 0) -> dict[str, np.ndarray]:
    """Arrays for write_snapshot; every kind occurs."""
    rng = np.random.default_rng(seed)
    fields = {name: rng.normal(size=n) for name in ("x", "z", "u", "w", "pressure")}
    fields["density"] = 1000.0 + rng.normal(size=n)
    fields["kind"] = np.arange(n) % 3
    return fields


def collect_problems(vtk_object) -> list[str]:
    """A list that fills with the errors and warnings ``vtk_object`` reports (VTK only prints)."""
    messages: list[str] = []

    def record(caller, event: str) -> None:
        messages.append(event)

    for event in ("ErrorEvent", "WarningEvent"):
        vtk_object.AddObserver(event, record)
    return messages


def read_vtu(path: Path):
    """Read a VTU file with VTK's own XML reader, failing on any reported problem."""
    reader = vtk.vtkXMLUnstructuredGridReader()
    problems = collect_problems(reader)
    reader.SetFileName(str(path))
    reader.Update()
    assert problems == []
    assert reader.GetErrorCode() == 0
    return reader.GetOutput()


def strings(array) -> list[str]:
    """The values of a vtkStringArray."""
    assert array.GetClassName() == "vtkStringArray"
    return [array.GetValue(i) for i in range(array.GetNumberOfValues())]


def units_label(array) -> str | None:
    """VTK's per-array UNITS_LABEL information key, if set."""
    info, key = array.GetInformation(), vtk.vtkDataArray.UNITS_LABEL()
    return info.Get(key) if info.Has(key) else None


def file_names(folder: Path) -> set[str]:
    """Every file under ``folder``, temporary ones included, as relative posix paths."""
    return {p.relative_to(folder).as_posix() for p in folder.rglob("*") if p.is_file()}


def parse_pvd_with_vtk(path: Path) -> list[tuple[float, str]]:
    """(timestep, file) of each DataSet, parsed by VTK's XML parser (no PVD reader in the wheel)."""
    parser = vtk.vtkXMLDataParser()
    parser.SetFileName(str(path))
    assert parser.Parse() == 1
    root = parser.GetRootElement()
    assert root.GetName() == "VTKFile" and root.GetAttribute("type") == "Collection"
    collection = root.GetNestedElement(0)
    assert collection.GetName() == "Collection"
    count = collection.GetNumberOfNestedElements()
    datasets = [collection.GetNestedElement(i) for i in range(count)]
    return [(float(d.GetAttribute("timestep")), d.GetAttribute("file")) for d in datasets]


# ------------------------------------------------------------------------------- VTU snapshot


def test_snapshot_read_back_by_vtk(tmp_path: Path) -> None:
    p = particles()
    n = p["x"].size
    acceleration = np.column_stack([np.arange(n), -np.arange(n)]).astype(float)
    path = write_snapshot(
        tmp_path / "s.vtu",
        1.25,
        **p,
        extra={"id": np.arange(n), "acceleration": acceleration, "flag": np.arange(n) > 2},
        extra_units={"acceleration": "m/s^2"},
    )
    grid = read_vtu(path)

    assert grid.GetNumberOfPoints() == n
    assert grid.GetNumberOfCells() == n
    assert {grid.GetCellType(i) for i in range(n)} == {VTK_VERTEX}
    np.testing.assert_array_equal(
        vtk_to_numpy(grid.GetPoints().GetData()), np.column_stack([p["x"], np.zeros(n), p["z"]])
    )

    point_data = grid.GetPointData()
    names = [point_data.GetArrayName(i) for i in range(point_data.GetNumberOfArrays())]
    assert names == ["velocity", "pressure", "density", "kind", "id", "acceleration", "flag"]
    velocity = point_data.GetArray("velocity")
    assert velocity.GetNumberOfComponents() == 3
    np.testing.assert_array_equal(
        vtk_to_numpy(velocity), np.column_stack([p["u"], np.zeros(n), p["w"]])
    )
    for name in ("pressure", "density"):
        assert point_data.GetArray(name).GetNumberOfComponents() == 1
        np.testing.assert_array_equal(vtk_to_numpy(point_data.GetArray(name)), p[name])
    kind = point_data.GetArray("kind")
    assert kind.GetNumberOfComponents() == 1 and kind.IsIntegral()
    np.testing.assert_array_equal(vtk_to_numpy(kind), p["kind"])
    assert point_data.GetArray("acceleration").GetNumberOfComponents() == 3
    np.testing.assert_array_equal(
        vtk_to_numpy(point_data.GetArray("acceleration"))[:, [0, 2]], acceleration
    )
    np.testing.assert_array_equal(vtk_to_numpy(point_data.GetArray("flag")), np.arange(n) > 2)


def test_snapshot_metadata_time_and_units(tmp_path: Path) -> None:
    path = write_snapshot(
        tmp_path / "s.vtu",
        0.1 + 0.2,
        **particles(),
        extra={"id": np.arange(7), "vorticity": np.zeros(7)},
        extra_units={"vorticity": "1/s"},
    )
    grid = read_vtu(path)
    field_data = grid.GetFieldData()

    time_value = field_data.GetArray("TimeValue")
    assert time_value.GetNumberOfTuples() == 1
    assert time_value.GetValue(0) == 0.1 + 0.2  # exact: written with repr

    # String field data would break meshio's reader; the units travel as UNITS_LABEL keys.
    assert field_data.GetAbstractArray("units") is None
    units = {
        "velocity": "m/s",
        "pressure": "Pa",
        "density": "kg/m^3",
        "kind": "1",
        "vorticity": "1/s",
    }
    back = meshio.read(path)
    assert set(back.point_data) >= {"velocity", "pressure", "density", "kind", "id"}
    assert back.field_data["TimeValue"][0] == 0.1 + 0.2

    # Each array carries its unit as VTK's UNITS_LABEL information key.
    point_data = grid.GetPointData()
    assert units_label(grid.GetPoints().GetData()) == "m"
    for name in ("velocity", "pressure", "density", "kind", "vorticity"):
        assert units_label(point_data.GetArray(name)) == units[name]
    assert units_label(point_data.GetArray("id")) is None


def test_empty_snapshot_is_readable(tmp_path: Path) -> None:
    empty = {name: np.empty(0) for name in ("x", "z", "u", "w", "pressure", "density")}
    grid = read_vtu(write_snapshot(tmp_path / "e.vtu", 0.0, **empty, kind=np.empty(0, int)))
    assert grid.GetNumberOfPoints() == 0
    assert grid.GetPointData().GetArray("velocity").GetNumberOfComponents() == 3


@pytest.mark.parametrize(
    ("change", "error"),
    [
        ({"z": np.zeros(3)}, ValueError),
        ({"kind": np.full(7, 5)}, ValueError),
        ({"kind": np.full(7, 0.5)}, ValueError),
        ({"extra": {"pressure": np.zeros(7)}}, ValueError),
        ({"extra": {"bad name": np.zeros(7)}}, ValueError),
        ({"extra": {"label": np.array(["a"] * 7)}}, TypeError),
        ({"extra_units": {"missing": "m"}}, ValueError),
    ],
)
def test_snapshot_rejects_bad_input(tmp_path: Path, change: dict, error: type) -> None:
    arguments = {**particles(), **change}
    with pytest.raises(error):
        write_snapshot(tmp_path / "s.vtu", 0.0, **arguments)
    assert file_names(tmp_path) == set()


def test_failed_snapshot_keeps_previous_file(tmp_path: Path, monkeypatch) -> None:
    path = write_snapshot(tmp_path / "s.vtu", 1.0, **particles(seed=1))
    before = path.read_bytes()

    def fail(*args, **kwargs):
        raise RuntimeError("disk full")

    monkeypatch.setattr(vtu, "_add_metadata", fail)  # meshio has written the temporary by then
    with pytest.raises(RuntimeError, match="disk full"):
        write_snapshot(path, 2.0, **particles(seed=2))
    assert path.read_bytes() == before
    assert file_names(tmp_path) == {"s.vtu"}


# ------------------------------------------------------------------------------ PVD collection


def test_collection_lists_snapshots_in_time_order(tmp_path: Path) -> None:
    collection = PvdCollection(tmp_path)
    assert parse_pvd_with_vtk(collection.pvd_path) == []  # openable before the first snapshot
    times = [0.0, 0.05, 0.1 + 0.2]
    for index, time in enumerate(times):
        collection.add(time, **particles(seed=index))
        # After every add the pvd is complete and lists every snapshot written so far.
        assert [t for t, _ in parse_pvd_with_vtk(collection.pvd_path)] == times[: index + 1]

    listed = parse_pvd_with_vtk(tmp_path / "particles.pvd")
    assert listed == [
        (0.0, "snapshots/particles_000000.vtu"),
        (0.05, "snapshots/particles_000001.vtu"),
        (0.1 + 0.2, "snapshots/particles_000002.vtu"),
    ]
    assert collection.entries == tuple(PvdEntry(t, f) for t, f in listed)
    for time, file in listed:
        grid = read_vtu(tmp_path / file)
        assert grid.GetFieldData().GetArray("TimeValue").GetValue(0) == time
    assert file_names(tmp_path) == {"particles.pvd"} | {file for _, file in listed}


def test_collection_requires_increasing_times(tmp_path: Path) -> None:
    collection = PvdCollection(tmp_path, name="fluid")
    collection.add(1.0, **particles())
    with pytest.raises(ValueError, match="not after"):
        collection.add(1.0, **particles())
    assert len(read_pvd(tmp_path / "fluid.pvd")) == 1


def test_collection_resume_and_truncate(tmp_path: Path) -> None:
    first = PvdCollection(tmp_path)
    for time in (0.0, 0.5, 1.0, 1.5):
        first.add(time, **particles())

    resumed = PvdCollection.resume(tmp_path, after=0.5)  # restart from a checkpoint at t = 0.5
    assert [e.time for e in resumed.entries] == [0.0, 0.5]
    assert read_pvd(resumed.pvd_path) == list(resumed.entries)
    assert not (tmp_path / "snapshots/particles_000002.vtu").exists()
    assert not (tmp_path / "snapshots/particles_000003.vtu").exists()

    resumed.add(0.75, **particles())
    assert resumed.entries[-1] == PvdEntry(0.75, "snapshots/particles_000002.vtu")
    assert [t for t, _ in parse_pvd_with_vtk(resumed.pvd_path)] == [0.0, 0.5, 0.75]

    removed = PvdCollection.resume(tmp_path).truncate_after(0.0)
    assert [e.time for e in removed] == [0.5, 0.75]
    assert file_names(tmp_path) == {"particles.pvd", "snapshots/particles_000000.vtu"}


def test_collection_refuses_to_overwrite_unless_asked(tmp_path: Path) -> None:
    PvdCollection(tmp_path).add(0.0, **particles())
    with pytest.raises(FileExistsError):
        PvdCollection(tmp_path)
    fresh = PvdCollection(tmp_path, overwrite=True)
    assert fresh.entries == ()
    assert file_names(tmp_path) == {"particles.pvd"}


def test_resume_without_collection_fails(tmp_path: Path) -> None:
    with pytest.raises(FileNotFoundError):
        PvdCollection.resume(tmp_path)


# -------------------------------------------------------------------------------- atomic writes


def test_atomic_writes_replace_content_and_leave_no_temporary(tmp_path: Path) -> None:
    target = tmp_path / "a.txt"
    atomic_write_text(target, "first\n")
    atomic_write_bytes(target, b"second\r\n")
    assert target.read_bytes() == b"second\r\n"
    atomic_write_text(target, "caf\u00e9\n")
    assert target.read_bytes() == "caf\u00e9\n".encode()
    assert file_names(tmp_path) == {"a.txt"}


def test_atomic_file_gets_umask_permissions(tmp_path: Path) -> None:
    if os.name != "posix":
        pytest.skip("POSIX permission bits")
    mask = os.umask(0o022)
    try:
        atomic_write_text(tmp_path / "a.txt", "x")
    finally:
        os.umask(mask)
    assert (tmp_path / "a.txt").stat().st_mode & 0o777 == 0o644


def test_atomic_path_failure_keeps_old_file_and_removes_temporary(tmp_path: Path) -> None:
    target = tmp_path / "state.bin"
    target.write_bytes(b"complete old content")
    with pytest.raises(RuntimeError, match="writer crashed"), atomic_path(target) as temporary:
        assert temporary.parent == tmp_path and temporary.exists()
        assert temporary.suffix == ".bin"  # writers that look at the extension still work
        temporary.write_bytes(b"half of the new")
        raise RuntimeError("writer crashed")
    assert target.read_bytes() == b"complete old content"
    assert file_names(tmp_path) == {"state.bin"}


def test_atomic_path_kill_before_rename_keeps_old_file(tmp_path: Path, monkeypatch) -> None:
    target = tmp_path / "state.bin"
    target.write_bytes(b"old")

    def interrupted(source, destination):
        raise KeyboardInterrupt

    monkeypatch.setattr(atomic.os, "replace", interrupted)
    with pytest.raises(KeyboardInterrupt), atomic_path(target) as temporary:
        temporary.write_bytes(b"new")
    assert target.read_bytes() == b"old"
    assert file_names(tmp_path) == {"state.bin"}


def test_atomic_path_creates_new_file(tmp_path: Path) -> None:
    with atomic_path(tmp_path / "new.dat") as temporary:
        assert not (tmp_path / "new.dat").exists()
        temporary.write_text("data")
    assert (tmp_path / "new.dat").read_text() == "data"
    assert file_names(tmp_path) == {"new.dat"}


# ----------------------------------------------------------------------------------- CSV series


TRICKY = [0.1 + 0.2, 1e-300, -2.5e300, 5e-324, 1 / 3, math.nan, math.inf, -math.inf, -0.0]


def test_csv_round_trip_is_exact(tmp_path: Path) -> None:
    path = tmp_path / "gauges.csv"
    series = CsvSeries(path, ["t", "eta_1", "eta_2"], description="wave gauges [m]")
    series.append([0.0, 1, np.float32(0.5)])
    series.extend([[0.1 * k, value, -value] for k, value in enumerate(TRICKY, start=1)])
    series.append({"eta_2": 7.0, "t": 99.0, "eta_1": np.float64(0.2)})
    assert not path.exists()  # buffered until flush
    series.flush()

    lines = path.read_text().splitlines()
    assert lines[0] == "t,eta_1,eta_2"  # the header first: default readers find it
    assert lines[1] == "0.0,1.0,0.5"
    assert lines[2] == f"0.1,{0.1 + 0.2!r},{-(0.1 + 0.2)!r}"

    loaded = CsvSeries.load(path)
    assert loaded.columns == ("t", "eta_1", "eta_2")
    assert loaded.description is None  # the description is the summary's, not the file's
    assert len(loaded) == len(series) == 11
    np.testing.assert_array_equal(loaded.to_array(), series.to_array())  # NaN-aware equality
    assert np.signbit(loaded.column("eta_1")[-2])  # -0.0 kept
    assert loaded.last_time == 99.0
    np.testing.assert_array_equal(np.loadtxt(path, delimiter=",", skiprows=1), series.to_array())
    named = np.genfromtxt(path, names=True, delimiter=",")  # default arguments otherwise
    assert named.dtype.names == ("t", "eta_1", "eta_2")
    np.testing.assert_array_equal(named["t"], series.column("t"))


def test_csv_of_an_older_version_with_comment_lines_still_loads(tmp_path: Path) -> None:
    path = tmp_path / "gauges.csv"
    path.write_text(
        "# free-surface elevation (m); t (s); toe x = 24.6 m\nt,toe\n0.0,0.0\n0.5,0.25\n"
    )
    loaded = CsvSeries.load(path)
    assert loaded.columns == ("t", "toe") and loaded.rows == [(0.0, 0.0), (0.5, 0.25)]
    assert loaded.description == "free-surface elevation (m); t (s); toe x = 24.6 m"
    loaded.append([1.0, 0.5])
    loaded.flush()
    assert path.read_text().splitlines()[0] == "t,toe"


def test_csv_resume_truncate_and_continue(tmp_path: Path) -> None:
    path = tmp_path / "pressure.csv"
    series = CsvSeries(path, ["t", "p"])
    series.extend([[t, 10 * t] for t in (0.0, 0.5, 1.0, 1.5)])
    series.flush()

    resumed = CsvSeries.load(path)
    assert resumed.truncate_after(0.5) == 2
    resumed.flush()
    assert CsvSeries.load(path).rows == [(0.0, 0.0), (0.5, 5.0)]
    resumed.append([0.75, 7.5])
    resumed.flush()
    assert path.read_text() == "t,p\n0.0,0.0\n0.5,5.0\n0.75,7.5\n"
    assert resumed.truncate_after(10.0) == 0
    assert file_names(tmp_path) == {"pressure.csv"}


def test_csv_flush_failure_keeps_previous_complete_file(tmp_path: Path, monkeypatch) -> None:
    path = tmp_path / "overtopping.csv"
    series = CsvSeries(path, ["t", "q"])
    series.append([0.0, 0.0])
    series.flush()
    before = path.read_text()

    def killed(source, destination):
        raise KeyboardInterrupt  # stands for a SIGKILL between writing and renaming

    monkeypatch.setattr(atomic.os, "replace", killed)
    series.extend([[1.0, 1.0], [2.0, 2.0]])
    with pytest.raises(KeyboardInterrupt):
        series.flush()
    assert path.read_text() == before
    assert file_names(tmp_path) == {"overtopping.csv"}


def test_csv_empty_series_writes_header(tmp_path: Path) -> None:
    series = CsvSeries(tmp_path / "empty.csv", ["t", "a"])
    series.flush()
    assert (tmp_path / "empty.csv").read_text() == "t,a\n"
    loaded = CsvSeries.load(tmp_path / "empty.csv")
    assert len(loaded) == 0 and loaded.to_array().shape == (0, 2) and loaded.last_time is None


@pytest.mark.parametrize("columns", [["time", "a"], ["t", "a", "a"], ["t", "a,b"], ["t", " a"]])
def test_csv_rejects_bad_columns(tmp_path: Path, columns: list[str]) -> None:
    with pytest.raises(ValueError):
        CsvSeries(tmp_path / "x.csv", columns)


@pytest.mark.parametrize("row", [[0.0], [0.0, 1.0, 2.0], {"t": 0.0}, [math.nan, 1.0]])
def test_csv_rejects_bad_rows(tmp_path: Path, row) -> None:
    with pytest.raises(ValueError):
        CsvSeries(tmp_path / "x.csv", ["t", "a"]).append(row)


def test_csv_load_reports_malformed_line(tmp_path: Path) -> None:
    path = tmp_path / "bad.csv"
    path.write_text("t,a\n0.0,1.0\n0.5\n")
    with pytest.raises(ValueError, match=r"bad.csv:3"):
        CsvSeries.load(path)


# ------------------------------------------------------------------------------------- JSON


def strict_json(path: Path):
    """Parse JSON rejecting the non-standard NaN / Infinity tokens."""

    def reject(token: str):
        raise AssertionError(f"invalid JSON token {token}")

    return json.loads(path.read_text(encoding="utf-8"), parse_constant=reject)


def test_write_json_numpy_and_non_finite(tmp_path: Path) -> None:
    path = tmp_path / "summary.json"
    data = {
        "case": "regular waves",
        "dx": np.float32(0.5),
        "steps": np.int64(12),
        "converged": np.bool_(True),
        "bad": math.nan,
        "limits": (math.inf, -np.inf, 1.5),
        "gauges": np.array([[1.0, np.nan], [2.0, 3.0]]),
        "nested": {"ids": np.arange(3, dtype=np.int32), np.int64(4): None, 2.5: [np.float64(-0.0)]},
        "folder": tmp_path,
    }
    write_json(path, data)
    assert strict_json(path) == {
        "case": "regular waves",
        "dx": 0.5,
        "steps": 12,
        "converged": True,
        "bad": None,
        "limits": [None, None, 1.5],
        "gauges": [[1.0, None], [2.0, 3.0]],
        "nested": {"ids": [0, 1, 2], "4": None, "2.5": [-0.0]},
        "folder": str(tmp_path),
    }
    text = path.read_text()
    assert text.startswith('{\n  "case"') and text.endswith("}\n")  # pretty-printed
    assert file_names(tmp_path) == {"summary.json"}


def test_write_json_rejects_unknown_types_without_writing(tmp_path: Path) -> None:
    with pytest.raises(TypeError, match=r"data\['x'\]\[1\]"):
        write_json(tmp_path / "s.json", {"x": [1, object()]})
    assert file_names(tmp_path) == set()
