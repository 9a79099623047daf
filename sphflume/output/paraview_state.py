"""A ParaView Python script written beside ``particles.pvd``: the run as a coastal engineer
wants to see it at once.

Opened as it is, a run shows little in ParaView: the particles lie in the x-z plane, which the
default camera (looking down -z) sees edge on as a line; pressure takes its colour range from
the wall particles under the paddle's sweep, so the water is one colour; ``kind`` gets a
continuous colour map. ``view_in_paraview.py`` (``paraview --script=view_in_paraview.py`` or
``pvpython view_in_paraview.py``) loads the series, looks along +y with z up, shows the fluid
(coloured by speed, its range from the fluid alone) and the walls and paddle (grey) as two
thresholds of ``kind``, makes ``kind`` a categorical colour map and labels the axes in metres.
"""

from __future__ import annotations

from pathlib import Path

from sphflume.output.atomic import atomic_write_text

SCRIPT_NAME = "view_in_paraview.py"

# ParaView's kernel of the same shape as the case's (all of support 2h)
PARAVIEW_KERNELS = {
    "wendland_c2": "WendlandQuinticKernel",
    "cubic_spline": "CubicKernel",
    "quadratic": "WendlandQuinticKernel (ParaView has no quadratic kernel; this one is close)",
}

_TEMPLATE = '''"""The sphflume run {case!r} in ParaView: fluid coloured by speed, walls and
paddle grey, seen along +y with z up. Written by sphflume {version}.

    paraview --script={script}      (from this folder, or give its path)
    pvpython {script}               (then SaveScreenshot(...) for a picture)

For a profile through the water column use the SPH Line Interpolator on "particles"
(Filters > Point Interpolation): Kernel {paraview_kernel}, Kernel Dimension 2,
Spatial Step {h:g} (the smoothing length h, also the point array smoothing_length),
Density Array density, Mass Array mass, and a vertical line, e.g. from (x, 0, {z_min:g})
to (x, 0, {z_max:g}). Plot Over Line samples nothing on these vertex cells.
"""

import os

from paraview.simple import (
    ColorBy,
    GetActiveViewOrCreate,
    GetColorTransferFunction,
    GetScalarBar,
    PVDReader,
    Render,
    Show,
    Threshold,
)

HERE = os.path.dirname(os.path.abspath(__file__))
KINDS = {kinds!r}  # code -> name of the point array "kind"

series = PVDReader(registrationName="particles", FileName=os.path.join(HERE, "particles.pvd"))


def kind_threshold(name, low, high):
    selected = Threshold(registrationName=name, Input=series)
    selected.Scalars = ["POINTS", "kind"]
    try:  # ParaView 5.10 and later
        selected.LowerThreshold, selected.UpperThreshold = low, high
    except AttributeError:
        selected.ThresholdRange = [low, high]
    return selected


fluid = kind_threshold("fluid", 0, 0)
solids = kind_threshold("walls and paddle", 1, 2)
view = GetActiveViewOrCreate("RenderView")

solid_display = Show(solids, view)
ColorBy(solid_display, None)
solid_display.AmbientColor = solid_display.DiffuseColor = [0.55, 0.55, 0.55]
solid_display.SetRepresentationType("Points")
solid_display.PointSize = 2

fluid_display = Show(fluid, view)
fluid_display.SetRepresentationType("Points")
fluid_display.PointSize = 3
ColorBy(fluid_display, ("POINTS", "velocity", "Magnitude"))
speed = GetColorTransferFunction("velocity")
fluid.UpdatePipeline()
low, high = fluid.PointData["velocity"].GetRange(-1)  # the fluid's own range
speed.RescaleTransferFunction(0.0, max(high, 1e-6))
speed_bar = GetScalarBar(speed, view)
speed_bar.Title = "speed |u| (m/s)"
speed_bar.ComponentTitle = ""
fluid_display.SetScalarBarVisibility(view, True)

kind = GetColorTransferFunction("kind")  # categorical, for whoever colours by kind
kind.InterpretValuesAsCategories = 1
kind.Annotations = [str(value) for pair in sorted(KINDS.items()) for value in pair]

view.AxesGrid.Visibility = 1
view.AxesGrid.XTitle = "x (m)"
view.AxesGrid.YTitle = "y"
view.AxesGrid.ZTitle = "z (m)"
view.OrientationAxesVisibility = 1
view.CameraPosition = [{x_mid:g}, -{distance:g}, {z_mid:g}]
view.CameraFocalPoint = [{x_mid:g}, 0.0, {z_mid:g}]
view.CameraViewUp = [0.0, 0.0, 1.0]
view.ResetCamera()
Render(view)
'''


def write_paraview_state(
    folder: Path,
    *,
    case: str,
    version: str,
    box: tuple[float, float, float, float],
    h: float,
    kernel: str,
    kinds: dict[str, int],
) -> Path:
    """Write ``folder/view_in_paraview.py`` for a run whose particles stay in ``box``
    (x_min, x_max, z_min, z_max)."""
    x_min, x_max, z_min, z_max = box
    text = _TEMPLATE.format(
        case=case,
        version=version,
        script=SCRIPT_NAME,
        h=h,
        paraview_kernel=PARAVIEW_KERNELS[kernel],
        z_min=z_min,
        z_max=z_max,
        kinds={code: name for name, code in kinds.items()},
        x_mid=0.5 * (x_min + x_max),
        z_mid=0.5 * (z_min + z_max),
        distance=2.0 * max(x_max - x_min, z_max - z_min),
    )
    path = folder / SCRIPT_NAME
    atomic_write_text(path, text)
    return path
