"""A sphflume case file as an OpenFOAM interFoam case: the same flume, water, wave, gauges and
overtopping line in a Volume-of-Fluid flume, to arbitrate sphflume's results with a method of
another kind.

Written for, and tested with, ESI OpenFOAM v1912 (Debian's ``openfoam`` package): interFoam,
its ``waveModels`` library and the ``probes`` and ``surfaceFieldValue`` function objects.

What is the same and what is not (the choices behind them are in the docs' validation page):

- the bed and structure: sphflume's profile, exactly, as the floor of a body-fitted mesh
  (:mod:`sphflume.export.openfoam_mesh`);
- the still-water level and the water's extent at rest;
- the wave: an inlet wave (``waveModels``, Stokes II by default) of a given height and the
  case's period and ramp, with the inlet's active absorption. sphflume's shipped Saville
  paddle absorbs too; v1912's moving paddle (``waveMaker``) cannot, so an inlet wave of the
  height sphflume's paddle makes (measured at its offshore gauge before any reflection comes
  back) is the nearer arbiter;
- the gauges: the water column at each gauge's x, integrated from ``alpha.water`` sampled on
  a vertical line (v1912 has no ``interfaceHeight`` function object);
- the overtopping line: the water's volume flux through the faces of a vertical line at the
  crest's seaward edge, every time step; the reader integrates it in time;
- the basin: closed, as sphflume's, but ``basin_depth`` deep (5 m below the crest by
  default), so that it holds a 40 s run's overtopped water far below the crest and none
  returns. (An open outlet in its floor, at the atmosphere's p_rgh, drove air through the
  basin at 200 m/s in v1912 once water fell into it.)
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np

from sphflume.case.io import case_to_dict
from sphflume.case.schema import BeachStructureShape, Case
from sphflume.case.wavemakers import IRREGULAR_WAVEMAKERS, NoWavemaker, PistonWavemaker
from sphflume.export.openfoam_mesh import (
    MeshSpacing,
    build_flume_mesh,
    foam_header,
    write_polymesh,
)
from sphflume.geometry.profile import FlumeProfile, beach_structure_points, make_profile
from sphflume.output.summary import write_json
from sphflume.version import __version__

OPENFOAM_VERSION = "ESI OpenFOAM v1912"
WAVE_THEORIES = ("StokesI", "StokesII", "StokesV", "cnoidal")
OVERTOPPING_ZONE = "overtoppingLine"
THICKNESS = 0.1  # m along y: the mesh is one cell thick
GAUGE_SAMPLE = 0.01  # m between the points of a gauge's vertical line
AIR = {"rho": 1.0, "nu": 1.48e-5}
DAMPED_SPEED = 20.0  # m/s: cells faster than this (air only) have their momentum damped


@dataclass(frozen=True)
class ExportSettings:
    """What the OpenFOAM case takes beyond the sphflume case file.

    ``wave_height``: the inlet wave's height (m), by default the case's target height;
    ``dx``: cells along x (m), by default the case's particle spacing; ``dz_fine``: cells in z
    through the free-surface band and over the structure (m), by default dx / 2; ``duration``:
    simulated time (s), by default the case's ``run.duration``; ``basin_depth``: the basin
    floor's depth below the crest (m), deeper than sphflume's so that the closed basin holds
    what overtops.
    """

    wave_height: float | None = None
    wave_theory: str = "StokesII"
    dx: float | None = None
    dz_fine: float | None = None
    duration: float | None = None
    max_courant: float = 0.5
    basin_depth: float = 5.0


@dataclass(frozen=True)
class ExportedCase:
    folder: Path
    cells: int
    wave_height: float
    dx: float
    dz_fine: float
    duration: float


class ExportError(ValueError):
    """A case that the OpenFOAM flume cannot represent."""


def export_openfoam(
    case: Case, folder: str | Path, settings: ExportSettings | None = None
) -> ExportedCase:
    """Write the interFoam case of ``case`` into ``folder`` (created; files in it replaced)."""
    settings = settings or ExportSettings()
    folder = Path(folder)
    wave = _wave(case, settings)
    case = _with_basin_depth(case, settings.basin_depth)
    profile = make_profile(case.flume)
    crest_x = _crest_x(case)
    dx = settings.dx or case.numerics.particle_spacing
    dz = settings.dz_fine or 0.5 * dx
    spacing = _spacing(case, profile, dx, dz)
    mesh = build_flume_mesh(profile, spacing, {OVERTOPPING_ZONE: crest_x})
    duration = settings.duration or case.run.duration
    folder.mkdir(parents=True, exist_ok=True)
    write_polymesh(mesh, folder, THICKNESS)
    alpha = mesh.water_fractions(profile.still_water_level, profile.water_x_range)
    _write_fields(folder, alpha)
    _write_constant(folder, case, wave, settings.wave_theory)
    _write_system(folder, case, profile, crest_x, duration, settings.max_courant, dz)
    _write_run_script(folder)
    _write_record(folder, case, wave, settings.wave_theory, crest_x, duration, mesh.n_cells, dx, dz)
    return ExportedCase(folder, mesh.n_cells, wave["height"], dx, dz, duration)


def _write_record(folder, case, wave, theory, crest_x, duration, cells, dx, dz) -> None:
    """``sphflume_case.json``: the case and what the export chose, for the reader."""
    record = {
        "sphflume_version": __version__,
        "openfoam": OPENFOAM_VERSION,
        "case": case_to_dict(case),
        "crest_x": crest_x,
        "duration": duration,
        "wave": {
            "theory": theory,
            "height_m": wave["height"],
            "period_s": wave["period"],
            "ramp_s": wave["ramp"],
            "active_absorption": True,
        },
        "mesh": {"cells": cells, "dx_m": dx, "dz_fine_m": dz, "thickness_m": THICKNESS},
    }
    write_json(folder / "sphflume_case.json", record)


def _wave(case: Case, settings: ExportSettings) -> dict[str, float]:
    maker = case.wavemaker
    if isinstance(maker, (NoWavemaker, *IRREGULAR_WAVEMAKERS)):
        raise ExportError(
            f"wavemaker.kind = {maker.kind!r}: the OpenFOAM flume makes regular waves only "
            '("piston" or "flexible_piston")'
        )
    if settings.wave_theory not in WAVE_THEORIES:
        raise ExportError(
            f"wave theory {settings.wave_theory!r}: one of {', '.join(WAVE_THEORIES)}"
        )
    height = settings.wave_height or getattr(maker, "wave_height", None)
    if height is None and isinstance(maker, PistonWavemaker):
        raise ExportError("wavemaker.stroke: give the inlet wave's height (--wave-height)")
    return {
        "height": float(height),
        "period": maker.period,
        "ramp": maker.ramp_periods * maker.period,
    }


def _with_basin_depth(case: Case, depth: float) -> Case:
    shape = case.flume.shape
    if not isinstance(shape, BeachStructureShape):
        raise ExportError(
            "flume.shape: the OpenFOAM flume needs a beach_structure (a crest and basin)"
        )
    flume = case.flume.model_copy(update={"shape": shape.model_copy(update={"basin_depth": depth})})
    return case.model_copy(update={"flume": flume})


def _crest_x(case: Case) -> float:
    return beach_structure_points(case.flume.shape, case.flume.water_depth)[1]


def _spacing(case: Case, profile: FlumeProfile, dx: float, dz: float) -> MeshSpacing:
    """Fine rows from 1.5 wave heights below still water to the top of the walls."""
    height = getattr(case.wavemaker, "wave_height", None) or 1.0
    return MeshSpacing(
        dx=dx,
        dz_fine=dz,
        dz_coarse=2.0 * dz,
        fine_bottom=profile.still_water_level - 1.5 * height,
        fine_top=profile.wall_top,
    )


def _dictionary(folder: Path, location: str, name: str, body: str, cls: str = "dictionary") -> None:
    path = folder / location / name
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text(foam_header(cls, name, location) + body.strip() + "\n", encoding="ascii")


def _write_fields(folder: Path, alpha: np.ndarray) -> None:
    """Initial fields: the water at rest in the flume, the basin dry."""
    values = "\n".join(f"{a:.6g}" for a in alpha)
    _dictionary(
        folder,
        "0",
        "alpha.water",
        f"""
dimensions [0 0 0 0 0 0 0];
internalField nonuniform List<scalar> {len(alpha)}
(
{values}
);
boundaryField
{{
    inlet {{ type waveAlpha; value uniform 0; }}
    atmosphere {{ type inletOutlet; inletValue uniform 0; value uniform 0; }}
    walls {{ type zeroGradient; }}
    frontAndBack {{ type empty; }}
}}
""",
        "volScalarField",
    )
    _dictionary(
        folder,
        "0",
        "U",
        """
dimensions [0 1 -1 0 0 0 0];
internalField uniform (0 0 0);
boundaryField
{
    inlet { type waveVelocity; value uniform (0 0 0); }
    atmosphere { type pressureInletOutletVelocity; value uniform (0 0 0); }
    walls { type noSlip; }
    frontAndBack { type empty; }
}
""",
        "volVectorField",
    )
    _dictionary(
        folder,
        "0",
        "p_rgh",
        """
dimensions [1 -1 -2 0 0 0 0];
internalField uniform 0;
boundaryField
{
    inlet { type fixedFluxPressure; value uniform 0; }
    atmosphere { type totalPressure; p0 uniform 0; value uniform 0; }
    walls { type fixedFluxPressure; value uniform 0; }
    frontAndBack { type empty; }
}
""",
        "volScalarField",
    )


def _write_constant(folder: Path, case: Case, wave: dict[str, float], theory: str) -> None:
    g = case.fluid.gravity
    _dictionary(
        folder,
        "constant",
        "g",
        f"dimensions [0 1 -2 0 0 0 0];\nvalue (0 0 {-g});",
        "uniformDimensionedVectorField",
    )
    _dictionary(
        folder,
        "constant",
        "transportProperties",
        f"""
phases (water air);
water {{ transportModel Newtonian; nu {case.fluid.kinematic_viscosity}; rho {case.fluid.density}; }}
air {{ transportModel Newtonian; nu {AIR["nu"]}; rho {AIR["rho"]}; }}
sigma 0.07;
""",
    )
    _dictionary(folder, "constant", "turbulenceProperties", "simulationType laminar;")
    _dictionary(
        folder,
        "constant",
        "waveProperties",
        f"""
inlet
{{
    alpha alpha.water;
    waveModel {theory};
    nPaddle 1;
    waveHeight {wave["height"]:.6g};
    wavePeriod {wave["period"]:.6g};
    waveAngle 0;
    rampTime {wave["ramp"]:.6g};
    activeAbsorption yes;
}}
""",
    )


def _write_system(
    folder: Path,
    case: Case,
    profile: FlumeProfile,
    crest_x: float,
    duration: float,
    max_courant: float,
    dz: float,
) -> None:
    probe_interval = case.output.probe_interval
    gauges = "\n".join(
        _gauge_probes(f"gauge_{g.name}", g.x, profile, probe_interval, ("alpha.water",))
        for g in case.gauges
    )
    crest = _gauge_probes(
        "crest_line", crest_x + 0.5 * dz, profile, probe_interval, ("alpha.water", "U")
    )
    _dictionary(
        folder,
        "system",
        "controlDict",
        f"""
application interFoam;
startFrom latestTime;
startTime 0;
stopAt endTime;
endTime {duration:.6g};
deltaT 1e-4;
writeControl adjustable;
writeInterval {max(1.0, case.output.snapshot_interval):.6g};
purgeWrite 3;
writeFormat binary;
writePrecision 8;
writeCompression off;
timeFormat general;
timePrecision 8;
runTimeModifiable yes;
adjustTimeStep yes;
maxCo {max_courant};
maxAlphaCo {max_courant};
maxDeltaT 0.01;
libs (waveModels);
functions
{{
    overtopping
    {{
        type surfaceFieldValue;
        libs (fieldFunctionObjects);
        regionType faceZone;
        name {OVERTOPPING_ZONE};
        operation sum;
        fields (alphaPhi0.water);
        writeFields false;
        log false;
        writeControl timeStep;
        writeInterval 1;
    }}
{gauges}
{crest}
}}
""",
    )
    # Air trapped under a plunging breaker in a cell at the toe accelerated without bound
    # (6,000 m/s, dt -> 1e-78 at t = 17.5 s, dx 0.1 m); damping the momentum of cells faster
    # than DAMPED_SPEED, which the water never reaches (7-8 m/s), let the same state run on.
    _dictionary(
        folder,
        "system",
        "fvOptions",
        f"""
velocityDamping
{{
    type velocityDampingConstraint;
    active true;
    selectionMode all;
    UMax {DAMPED_SPEED:g};
}}
""",
    )
    # uncorrected: a face's pressure gradient from its two cells alone. With the explicit
    # non-orthogonal correction the gradients of p_rgh and rho, which jump at the interface,
    # leak into the cut cells next to it on the bed and the face and drive air at 10-30 m/s
    # (and the water at the contact line at 1-2 m/s) in still water.
    # limitedLinearV for momentum and MULES without its semi-implicit correction: with
    # linearUpwind and MULESCorr the first run-up on the 1:3 face blew up at t = 9 s at
    # dx 0.1 m in one start of two (a marginal instability).
    _dictionary(
        folder,
        "system",
        "fvSchemes",
        """
ddtSchemes { default Euler; }
gradSchemes { default Gauss linear; }
divSchemes
{
    div(rhoPhi,U) Gauss limitedLinearV 1;
    div(phi,alpha) Gauss vanLeer;
    div(phirb,alpha) Gauss linear;
    div(((rho*nuEff)*dev2(T(grad(U))))) Gauss linear;
}
laplacianSchemes { default Gauss linear uncorrected; }
interpolationSchemes { default linear; }
snGradSchemes { default uncorrected; }
""",
    )
    _dictionary(
        folder,
        "system",
        "fvSolution",
        """
solvers
{
    "alpha.water.*"
    {
        nAlphaCorr 1;
        nAlphaSubCycles 2;
        cAlpha 1;
        MULESCorr no;
    }
    "pcorr.*" { solver PCG; preconditioner DIC; tolerance 1e-5; relTol 0; }
    p_rgh { solver GAMG; smoother DIC; tolerance 1e-7; relTol 0.05; }
    p_rghFinal { $p_rgh; relTol 0; }
    "U.*" { solver smoothSolver; smoother symGaussSeidel; tolerance 1e-6; relTol 0; }
}
PIMPLE
{
    momentumPredictor no;
    nOuterCorrectors 1;
    nCorrectors 3;
    nNonOrthogonalCorrectors 0;
}
relaxationFactors { equations { ".*" 1; } }
""",
    )


def _gauge_probes(
    name: str, x: float, profile: FlumeProfile, interval: float, fields: tuple[str, ...]
) -> str:
    """A vertical line of probes at x from the bed to the top, GAUGE_SAMPLE apart (cell values:
    their sum times the spacing is the water column's height)."""
    bottom = profile.bed_level_at(x)
    zs = np.arange(bottom + 0.5 * GAUGE_SAMPLE, profile.wall_top, GAUGE_SAMPLE)
    points = "\n".join(f"            ({x:.9g} {0.5 * THICKNESS} {z:.9g})" for z in zs)
    return f"""    {name}
    {{
        type probes;
        libs (sampling);
        writeControl adjustableRunTime;
        writeInterval {interval:.6g};
        fields ({" ".join(fields)});
        probeLocations
        (
{points}
        );
    }}"""


def _write_run_script(folder: Path) -> None:
    """``run.sh``: check the mesh, then run interFoam, resuming from the latest written time."""
    script = folder / "run.sh"
    script.write_text(
        """#!/usr/bin/env bash
# Written by sphflume export openfoam. Runs (or resumes, from the latest written time) the case.
set -euo pipefail
cd "$(dirname "$0")"
# Debian's openfoam package puts the solvers on PATH; they need only its etc folder.
if [ -z "${WM_PROJECT_DIR:-}" ] && [ -d /usr/share/openfoam/etc ]; then
    export WM_PROJECT_DIR=/usr/share/openfoam
fi
grep -m1 "model name" /proc/cpuinfo | cut -d: -f2 | sed 's/^ *//' > machine.txt || true
[ -f log.checkMesh ] || checkMesh > log.checkMesh 2>&1 || { cat log.checkMesh; exit 1; }
interFoam >> log.interFoam 2>&1
""",
        encoding="ascii",
    )
    script.chmod(0o755)
