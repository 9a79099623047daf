"""The OpenFOAM flume written from a case file: its mesh against the profile it comes from,
and the reader's series against closed forms of made-up function-object outputs."""

from __future__ import annotations

import json
import shutil
import subprocess
from pathlib import Path

import numpy as np
import pytest

from sphflume.case.io import read_case
from sphflume.export.openfoam import (
    GAUGE_SAMPLE,
    OVERTOPPING_ZONE,
    THICKNESS,
    ExportSettings,
    export_openfoam,
)
from sphflume.export.openfoam_mesh import build_flume_mesh
from sphflume.export.openfoam_reader import read_openfoam_run
from sphflume.geometry.profile import make_profile

ROOT = Path(__file__).resolve().parents[2]
CONFIG1 = ROOT / "cases" / "saville" / "config1.toml"


@pytest.fixture(scope="module")
def saville():
    from sphflume.export import openfoam

    case = openfoam._with_basin_depth(read_case(CONFIG1), 5.0)
    profile = make_profile(case.flume)
    spacing = openfoam._spacing(case, profile, 0.2, 0.1)
    crest_x = openfoam._crest_x(case)
    mesh = build_flume_mesh(profile, spacing, {OVERTOPPING_ZONE: crest_x})
    return case, profile, mesh, crest_x


def _polygon_area(points: np.ndarray) -> float:
    x, z = points[:, 0], points[:, 1]
    return 0.5 * float(np.dot(x, np.roll(z, -1)) - np.dot(z, np.roll(x, -1)))


def _length(points: np.ndarray, chain) -> float:
    p = points[list(chain)]
    return float(np.linalg.norm(np.diff(p, axis=0), axis=1).sum())


def test_cells_fill_the_flume_above_the_bed_exactly(saville):
    _, profile, mesh, _ = saville
    bed = profile.bed
    outline = np.vstack([bed, [[bed[-1, 0], profile.wall_top], [bed[0, 0], profile.wall_top]]])
    areas = [_polygon_area(mesh.points_xz[c]) for c in mesh.cells]
    assert min(areas) > 0.0  # every polygon counter-clockwise, none degenerate
    assert sum(areas) == pytest.approx(_polygon_area(outline), rel=1e-12)


def test_every_cell_is_closed_by_its_faces(saville):
    """Each face's chain runs counter-clockwise round its owner and clockwise round its
    neighbour: the chains of a cell's faces add up to its whole outline."""
    _, _, mesh, _ = saville
    outline = np.zeros((mesh.n_cells, 2))
    p = mesh.points_xz
    for owner, neighbour, chain in mesh.internal:
        step = p[chain[-1]] - p[chain[0]]
        outline[owner] += step
        outline[neighbour] -= step
    for faces in mesh.boundary.values():
        for cell, chain in faces:
            outline[cell] += p[chain[-1]] - p[chain[0]]
    np.testing.assert_allclose(outline, 0.0, atol=1e-12)


def test_internal_faces_are_in_openfoam_order_and_unique_per_pair(saville):
    _, _, mesh, _ = saville
    pairs = [(o, n) for o, n, _ in mesh.internal]
    assert all(o < n for o, n in pairs)
    assert pairs == sorted(pairs)
    assert len(set(pairs)) == len(pairs)  # two cells share one face at most


def test_the_bed_is_the_profile_not_a_staircase(saville):
    """The wall faces lie on the bed polyline and the end wall, and their lengths add up to
    the profile's."""
    _, profile, mesh, _ = saville
    bed = profile.bed
    p = mesh.points_xz
    solid = mesh.boundary["walls"]
    for _, chain in solid:
        for point in p[list(chain)]:
            assert _distance_to_polyline(point, bed) < 1e-9 or point[0] == bed[-1, 0]
    bed_length = float(np.linalg.norm(np.diff(bed, axis=0), axis=1).sum())
    end_wall = profile.wall_top - bed[-1, 1]
    assert sum(_length(p, c) for _, c in solid) == pytest.approx(bed_length + end_wall, rel=1e-12)
    assert sum(_length(p, c) for _, c in mesh.boundary["inlet"]) == pytest.approx(
        profile.wall_top - bed[0, 1], rel=1e-12
    )


def test_the_water_at_rest_is_the_still_water(saville):
    """Each cell's water fraction is its area below still water, in the water's extent: the
    water's area is that of the still water over the profile, and only the cells the
    still-water level or the contact line cut are partly wet."""
    _, profile, mesh, _ = saville
    alpha = mesh.water_fractions(profile.still_water_level, profile.water_x_range)
    partly = (alpha > 1e-12) & (alpha < 1.0 - 1e-12)
    assert 0 < partly.sum() <= 3
    areas = np.array([_polygon_area(mesh.points_xz[c]) for c in mesh.cells])
    x0, x1 = profile.water_x_range
    xs = np.linspace(x0, x1, 200001)
    depth = np.maximum(profile.still_water_level - profile.bed_levels(xs), 0.0)
    expected = float(np.sum(0.5 * (depth[1:] + depth[:-1]) * np.diff(xs)))
    assert float(np.dot(alpha, areas)) == pytest.approx(expected, rel=1e-6)


def test_the_overtopping_line_is_a_zone_from_crest_to_top(saville):
    _, profile, mesh, crest_x = saville
    faces = [mesh.internal[k] for k in mesh.zones[OVERTOPPING_ZONE]]
    p = mesh.points_xz
    assert all(np.all(p[list(chain), 0] == crest_x) for _, _, chain in faces)
    # the owner is seaward of the line: the faces' normals point landward (+x)
    centres = mesh.centres()
    assert all(centres[o, 0] < crest_x < centres[n, 0] for o, n, _ in faces)
    crest_z = profile.bed_level_at(crest_x)
    assert sum(_length(p, c) for _, _, c in faces) == pytest.approx(profile.wall_top - crest_z)


def _distance_to_polyline(point: np.ndarray, line: np.ndarray) -> float:
    best = np.inf
    for a, b in zip(line[:-1], line[1:], strict=True):
        ab = b - a
        t = np.clip(np.dot(point - a, ab) / np.dot(ab, ab), 0.0, 1.0)
        best = min(best, float(np.linalg.norm(point - (a + t * ab))))
    return best


def test_export_writes_a_case_folder(tmp_path):
    case = read_case(CONFIG1)
    exported = export_openfoam(case, tmp_path, ExportSettings(dx=0.3, wave_height=1.09))
    for name in ("points", "faces", "owner", "neighbour", "boundary", "faceZones"):
        assert (tmp_path / "constant" / "polyMesh" / name).exists()
    for name in (
        "0/U",
        "0/p_rgh",
        "0/alpha.water",
        "constant/waveProperties",
        "system/controlDict",
        "system/fvSchemes",
        "system/fvSolution",
        "run.sh",
    ):
        assert (tmp_path / name).exists(), name
    waves = (tmp_path / "constant" / "waveProperties").read_text()
    assert "waveHeight 1.09;" in waves and "wavePeriod 4.73;" in waves
    assert "activeAbsorption yes;" in waves
    assert "UMax 20;" in (tmp_path / "system" / "fvOptions").read_text()
    record = json.loads((tmp_path / "sphflume_case.json").read_text())
    assert record["mesh"]["cells"] == exported.cells
    assert record["crest_x"] == pytest.approx(28.35)
    assert record["case"]["flume"]["shape"]["basin_depth"] == 5.0  # holds what overtops


@pytest.mark.skipif(shutil.which("checkMesh") is None, reason="OpenFOAM is not installed")
def test_openfoam_accepts_the_mesh(tmp_path):
    export_openfoam(read_case(CONFIG1), tmp_path, ExportSettings(dx=0.3))
    env = {"WM_PROJECT_DIR": "/usr/share/openfoam", "PATH": "/usr/bin:/bin"}
    result = subprocess.run(
        ["checkMesh", "-case", str(tmp_path)], capture_output=True, text=True, env=env, check=False
    )
    assert "Mesh OK." in result.stdout, result.stdout[-3000:]


def _fake_run(folder: Path, case, t: np.ndarray, eta, flux, restart_at: float) -> None:
    """Function-object files as interFoam writes them, in two pieces (a restart)."""
    record = json.loads((folder / "sphflume_case.json").read_text())
    profile = make_profile(case.flume)
    for gauge in [*case.gauges, None]:
        name = "crest_line" if gauge is None else f"gauge_{gauge.name}"
        x = record["crest_x"] + 0.01 if gauge is None else gauge.x
        bottom = profile.bed_level_at(x)
        zs = np.arange(bottom + 0.5 * GAUGE_SAMPLE, profile.wall_top, GAUGE_SAMPLE)
        surface = profile.still_water_level + eta(t) if gauge else np.full_like(t, bottom + 0.2)
        for start, piece in ((0.0, t < restart_at + 0.1), (restart_at, t >= restart_at)):
            out = folder / "postProcessing" / name / f"{start:g}"
            out.mkdir(parents=True, exist_ok=True)
            header = "".join(f"# Probe {k} ({x} 0.05 {z})\n" for k, z in enumerate(zs))
            rows = [
                f"{tk} " + " ".join("1" if z < s else "0" for z in zs)
                for tk, s in zip(t[piece], surface[piece], strict=True)
            ]
            (out / "alpha.water").write_text(header + "#  Time\n" + "\n".join(rows) + "\n")
            vec = [f"{tk} " + " ".join("(2 0 0)" for _ in zs) for tk in t[piece]]
            if gauge is None:
                (out / "U").write_text(header + "#  Time\n" + "\n".join(vec) + "\n")
    steps = np.arange(1, 200001) * 2e-4
    for start, piece in ((0.0, steps < restart_at + 0.1), (restart_at, steps >= restart_at)):
        out = folder / "postProcessing" / "overtopping" / f"{start:g}"
        out.mkdir(parents=True, exist_ok=True)
        np.savetxt(
            out / "surfaceFieldValue.dat",
            np.column_stack([steps[piece], flux(steps[piece]) * THICKNESS]),
            header="Time sum(alphaPhi0.water)",
        )


def test_reader_gives_sphflume_series_and_summary(tmp_path):
    case = read_case(CONFIG1, ["run.duration=40.0"])
    folder = tmp_path / "foam"
    export_openfoam(case, folder, ExportSettings(dx=0.5, wave_height=1.09, duration=40.0))
    t = np.round(np.arange(0.0, 40.0 + 1e-9, 0.02), 10)
    period = 4.73

    def eta(time):
        return 0.5 * np.sin(2 * np.pi * time / period) * np.minimum(time / period, 1.0)

    def flux(time):  # 0.05 m^2/s steady from t = 5 s
        return np.where(time > 5.0, 0.05, 0.0)

    _fake_run(folder, case, t, eta, flux, restart_at=20.0)
    summary = read_openfoam_run(folder, tmp_path / "run")
    gauges = np.genfromtxt(tmp_path / "run" / "gauges.csv", delimiter=",", names=True, comments="#")
    np.testing.assert_allclose(gauges["offshore"], eta(gauges["t"]), atol=GAUGE_SAMPLE)
    line = np.genfromtxt(
        tmp_path / "run" / "overtopping.csv", delimiter=",", names=True, comments="#"
    )
    np.testing.assert_allclose(
        line["volume_m2"], 0.05 * np.maximum(line["t"] - 5.0, 0.0), atol=2e-4
    )
    crest = np.genfromtxt(tmp_path / "run" / "crest.csv", delimiter=",", names=True, comments="#")
    np.testing.assert_allclose(crest["depth_m"], 0.2, atol=GAUGE_SAMPLE)
    np.testing.assert_allclose(crest["velocity_m_s"], 2.0, rtol=1e-9)
    assert summary["status"] == "completed"
    block = summary["overtopping"]
    assert block["mean_discharge_m2_s"] == pytest.approx(0.05, rel=1e-3)
    assert block["q_star"] == pytest.approx(0.05 / (1.0 * np.sqrt(9.81)), rel=1e-3)


def _sphflume(*args: str) -> subprocess.CompletedProcess:
    import sys

    return subprocess.run(
        [sys.executable, "-m", "sphflume", *args],
        capture_output=True,
        text=True,
        cwd=ROOT,
        check=False,
    )


def test_export_command_writes_the_case(tmp_path):
    result = _sphflume(
        "export",
        "openfoam",
        str(CONFIG1),
        "--out",
        str(tmp_path / "foam"),
        "--dx",
        "0.3",
        "--set",
        "run.duration=12",
    )
    assert result.returncode == 0, result.stderr
    assert "run.sh" in result.stdout
    assert "endTime 12;" in (tmp_path / "foam" / "system" / "controlDict").read_text()


@pytest.mark.parametrize(
    ("args", "message"),
    [
        (("openfoam", "cases/dam_break.toml", "--out", "X"), "makes regular waves only"),
        (("openfoam", "cases/lnec_seawall_irregular.toml", "--out", "X"), "regular waves only"),
        (("openfoam", str(CONFIG1), "--out", "X", "--dx", "-1"), "--dx must be positive"),
        (("openfoam", str(CONFIG1), "--out", "X", "--set", "numerics.cfl=7"), "numerics.cfl"),
        (("openfoam-results", "nowhere", "--out", "X"), "not a case folder written by"),
    ],
)
def test_export_command_refuses_bad_input_with_exit_2(tmp_path, args, message):
    args = tuple(str(tmp_path / a) if a in ("X", "nowhere") else a for a in args)
    result = _sphflume("export", *args)
    assert result.returncode == 2
    assert message in result.stderr
    assert "Traceback" not in result.stderr
