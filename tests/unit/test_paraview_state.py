"""view_in_paraview.py, the ParaView script beside particles.pvd, run against a stand-in for
paraview.simple that records what the script asks of ParaView (ParaView itself is not a test
dependency): the series it opens, the two kind thresholds, the colouring and the camera."""

from __future__ import annotations

import runpy
import sys
import types
from pathlib import Path

import meshio
import numpy as np
import pytest

import sphflume


class Proxy:
    """A ParaView proxy: accepts any property, records the calls made on it."""

    def __init__(self, name: str, **properties):
        self.__dict__.update(properties, _name=name, calls=[])

    def __getattr__(self, attribute):
        if attribute.startswith("__"):
            raise AttributeError(attribute)
        child = Proxy(f"{self._name}.{attribute}")
        if attribute not in ("SetRepresentationType", "SetScalarBarVisibility", "UpdatePipeline"):
            self.__dict__[attribute] = child
        return child

    def __call__(self, *args, **kwargs):
        self.calls.append((args, kwargs))
        return None


class RangedArrays:
    def __getitem__(self, name):
        return types.SimpleNamespace(GetRange=lambda component: (0.0, 1.5))


@pytest.fixture
def stand_in(monkeypatch):
    made: dict[str, list] = {"readers": [], "thresholds": [], "shown": [], "colours": []}
    simple = types.ModuleType("paraview.simple")
    view = Proxy("view")
    transfer = {}

    def pvd_reader(registrationName, FileName):
        made["readers"].append(FileName)
        return Proxy(registrationName)

    def threshold(registrationName, Input):
        proxy = Proxy(registrationName, PointData=RangedArrays())
        made["thresholds"].append(proxy)
        return proxy

    def show(source, view_):
        display = Proxy(f"display of {source._name}")
        made["shown"].append((source._name, display))
        return display

    simple.PVDReader = pvd_reader
    simple.Threshold = threshold
    simple.Show = show
    simple.ColorBy = lambda display, value: made["colours"].append((display._name, value))
    simple.GetActiveViewOrCreate = lambda kind: view
    simple.GetColorTransferFunction = lambda name: transfer.setdefault(name, Proxy(name))
    simple.GetScalarBar = lambda lut, view_: Proxy("bar")
    simple.Render = lambda view_: None
    package = types.ModuleType("paraview")
    package.simple = simple
    monkeypatch.setitem(sys.modules, "paraview", package)
    monkeypatch.setitem(sys.modules, "paraview.simple", simple)
    return made, view, transfer


@pytest.fixture(scope="module")
def run_folder(tmp_path_factory, cases_dir) -> Path:
    out = tmp_path_factory.mktemp("paraview") / "tank"
    sphflume.run(
        cases_dir / "hydrostatic_tank.toml",
        out,
        overrides=["run.duration=0.01", "output.snapshot_interval=0.01"],
        threads=1,
    )
    return out


def test_the_script_opens_the_series_and_shows_fluid_and_walls_apart(stand_in, run_folder):
    made, view, transfer = stand_in
    runpy.run_path(str(run_folder / "view_in_paraview.py"))
    assert made["readers"] == [str(run_folder / "particles.pvd")]
    fluid, solids = made["thresholds"]
    assert fluid.Scalars == solids.Scalars == ["POINTS", "kind"]
    assert (fluid.LowerThreshold, fluid.UpperThreshold) == (0, 0)
    assert (solids.LowerThreshold, solids.UpperThreshold) == (1, 2)
    assert ("display of fluid", ("POINTS", "velocity", "Magnitude")) in made["colours"]
    assert ("display of walls and paddle", None) in made["colours"]
    walls = dict(made["shown"])["walls and paddle"]
    assert walls.DiffuseColor == [0.55, 0.55, 0.55]
    # the speed range from the fluid alone
    assert transfer["velocity"].RescaleTransferFunction.calls == [((0.0, 1.5), {})]
    assert transfer["kind"].InterpretValuesAsCategories == 1
    assert transfer["kind"].Annotations[:4] == ["0", "fluid", "1", "wall"]
    # looking along +y with z up, axes in metres
    assert view.CameraViewUp == [0.0, 0.0, 1.0]
    assert view.CameraPosition[1] < 0.0 and view.CameraFocalPoint[1] == 0.0
    assert view.AxesGrid.XTitle == "x (m)" and view.AxesGrid.ZTitle == "z (m)"


def test_snapshots_carry_mass_and_smoothing_length(run_folder) -> None:
    setup = sphflume.setup(Path(__file__).resolve().parents[2] / "cases" / "hydrostatic_tank.toml")
    mesh = meshio.read(sorted((run_folder / "snapshots").glob("*.vtu"))[-1])
    np.testing.assert_allclose(mesh.point_data["mass"], setup.m)
    np.testing.assert_allclose(mesh.point_data["smoothing_length"], setup.h)
    text = (run_folder / "view_in_paraview.py").read_text()
    assert f"Spatial Step {setup.h:g}" in text and "WendlandQuinticKernel" in text
