"""The case file schema: every field a user can write, in SI units, with its meaning and limits.

Unknown keys are rejected everywhere. Options of a role (flume shape, viscosity, density treatment,
wall model, wavemaker) are discriminated unions on a ``kind`` key, so each option carries only its
own parameters and later options fit in without touching the others. The sections' base and
number types are :mod:`sphflume.case.fields`; the wavemaker section is
:mod:`sphflume.case.wavemakers`.
"""

from __future__ import annotations

from typing import Annotated, Literal

from pydantic import Field, field_validator, model_validator

from sphflume.case.fields import FiniteFloat, NonNegativeFloat, PositiveFloat, Real, Section, Whole
from sphflume.case.quantities import QuantityError, parse_quantity
from sphflume.case.wavemakers import NoWavemaker, Wavemaker


class CaseInfo(Section):
    name: str = Field(min_length=1, description="Short identifier of the case, used in outputs.")
    description: str = Field("", description="Free text: what the case models and its source.")


class Fluid(Section):
    density: PositiveFloat = Field(1000.0, description="Reference density rho0 (kg/m^3).")
    gamma: Real = Field(7.0, ge=1.0, le=10.0, description="Tait exponent gamma (-).")
    sound_speed_coefficient: Real = Field(
        10.0,
        ge=1.0,
        le=100.0,
        description="c0 = coefficient * sqrt(g * H_ref), H_ref the deepest still-water depth (-). "
        "10-20 keeps density variations below about 1 %.",
    )
    gravity: PositiveFloat = Field(9.81, description="Gravitational acceleration g (m/s^2).")
    kinematic_viscosity: PositiveFloat = Field(
        1.0e-6, description="Kinematic viscosity nu0 for laminar viscosity (m^2/s)."
    )


class BeachStructureShape(Section):
    """Flat bed, a bottom slope, an impermeable structure slope, a horizontal crest and a basin.

    x is measured from the paddle's rest position, z from the flat bed.
    """

    kind: Literal["beach_structure"]
    flat_length: PositiveFloat = Field(description="Length of the flat bed from the paddle (m).")
    beach_slope: Real = Field(gt=0.0, le=1.0, description="Bottom slope rise/run, 0.1 for 1:10.")
    toe_depth: NonNegativeFloat = Field(description="Still-water depth at the toe ds (m).")
    structure_slope: Real = Field(
        gt=0.0, le=10.0, description="Structure slope rise/run, 1/3 for 1:3, 1.5 for 2:3."
    )
    crest_freeboard: PositiveFloat = Field(description="Crest level above still water Rc (m).")
    crest_width: PositiveFloat = Field(1.0, description="Width of the horizontal crest (m).")
    basin_length: PositiveFloat = Field(
        3.0, description="Length of the basin behind the crest that stores overtopped water (m)."
    )
    basin_depth: PositiveFloat = Field(
        2.0, description="Depth of the basin floor below the crest (m)."
    )
    basin_drains: bool = Field(
        False,
        description="Remove (and count) the water that has fallen into the basin, beyond the "
        "crest's landward edge and more than 2h below the crest: the basin never fills or flows "
        "back, for long runs; the overtopped volume still counts it.",
    )
    basin_returns: bool = Field(
        False,
        description="With basin_drains: return the drained water to the flume, as a "
        "laboratory's return pump does: each drained particle is placed again on the free "
        "surface in front of the paddle (columns from 2h to a wavelength out, in turn), so the "
        "still-water level does not fall over a long run.",
    )

    @model_validator(mode="after")
    def _returns_what_drains(self) -> BeachStructureShape:
        if self.basin_returns and not self.basin_drains:
            raise ValueError("basin_returns needs basin_drains = true (it returns what drains)")
        return self


class PolylineShape(Section):
    """A bed/structure profile given point by point from the paddle to the end wall."""

    kind: Literal["polyline"]
    points: list[tuple[FiniteFloat, FiniteFloat]] = Field(
        min_length=2,
        description="(x, z) points of the bed and structure, x not decreasing (m).",
    )

    @field_validator("points")
    @classmethod
    def _a_profile_that_goes_one_way(
        cls, points: list[tuple[float, float]]
    ) -> list[tuple[float, float]]:
        xs = [p[0] for p in points]
        if any(b < a for a, b in zip(xs, xs[1:], strict=False)):
            raise ValueError("x of the points must not decrease from the paddle to the end wall")
        for k, (a, b) in enumerate(zip(points, points[1:], strict=False)):
            if a == b:
                raise ValueError(f"points {k} and {k + 1} repeat the point {list(a)}")
        # at one x (a vertical wall) the points must go only up or only down: a turn there
        # would fold the profile back onto itself
        for k in range(1, len(points) - 1):
            (x0, z0), (x1, z1), (x2, z2) = points[k - 1], points[k], points[k + 1]
            if x0 == x1 == x2 and (z1 - z0) * (z2 - z1) < 0.0:
                raise ValueError(
                    f"the profile folds back onto itself at point {k} {list(points[k])}: at "
                    "one x the points must go only up or only down"
                )
        return points


FlumeShape = Annotated[BeachStructureShape | PolylineShape, Field(discriminator="kind")]


class Flume(Section):
    water_depth: PositiveFloat = Field(
        description="Still-water depth over the bed at the paddle d; the still-water level is "
        "z = bed at the paddle + water_depth (m)."
    )
    shape: FlumeShape
    wall_height: PositiveFloat | None = Field(
        None,
        description="Height of the paddle and end walls above the bed at the paddle (m); "
        "default: the highest profile point or still-water level plus half the water depth.",
    )
    water_extent: tuple[FiniteFloat, FiniteFloat] | None = Field(
        None,
        description="Only fill water between these x (m), e.g. a dam-break column; default: "
        "from the paddle to where the profile rises above still water.",
    )


class ArtificialViscosity(Section):
    kind: Literal["artificial"]
    alpha: Real = Field(0.01, ge=0.0, le=1.0, description="Monaghan's alpha (-).")


class LaminarViscosity(Section):
    kind: Literal["laminar"]


class LaminarSPSViscosity(Section):
    kind: Literal["laminar_sps"]
    smagorinsky_constant: Real = Field(0.12, gt=0.0, le=1.0, description="C_s (-).")
    isotropic_constant: Real = Field(0.0066, ge=0.0, le=1.0, description="C_I (-).")


class NoViscosity(Section):
    kind: Literal["none"]


Viscosity = Annotated[
    ArtificialViscosity | LaminarViscosity | LaminarSPSViscosity | NoViscosity,
    Field(discriminator="kind"),
]


class ShepardFilter(Section):
    kind: Literal["shepard"]
    interval: Whole = Field(30, ge=1, le=10000, description="Re-initialise density every N steps.")


class MLSFilter(Section):
    kind: Literal["mls"]
    interval: Whole = Field(30, ge=1, le=10000, description="Re-initialise density every N steps.")


class DeltaSPH(Section):
    kind: Literal["delta_sph"]
    delta: Real = Field(0.1, gt=0.0, le=1.0, description="Density diffusion coefficient (-).")


class NoDensityTreatment(Section):
    kind: Literal["none"]


DensityTreatment = Annotated[
    ShepardFilter | MLSFilter | DeltaSPH | NoDensityTreatment, Field(discriminator="kind")
]


class Numerics(Section):
    particle_spacing: PositiveFloat = Field(description="Initial particle spacing dx (m).")
    smoothing_ratio: Real = Field(
        2.0,
        ge=1.0,
        le=2.5,
        description="h/dx (-). Default 2.0: at SPHysics's 0.92*sqrt(2) = 1.30 the Wendland "
        "kernel has too few neighbours and damps waves (a standing wave loses 12-18 % of its "
        "amplitude per period at 1.3, 3-4 % at 1.5, 2 % at 2.0; a flat-flume wave keeps 98 % of "
        "its height at 1.5 L at 2.0, 89 % at 1.5), and the smoother particle field also allows "
        "a longer time step (docs/limitations.md).",
    )
    kernel: Literal["quadratic", "cubic_spline", "wendland_c2"] = Field(
        "wendland_c2",
        description="Smoothing kernel; all have support 2h. Default Wendland C2: in a flat flume "
        "it keeps waves markedly better than the quadratic kernel of SPHysics.",
    )
    integrator: Literal["predictor_corrector", "symplectic", "leapfrog"] = Field(
        "predictor_corrector",
        description="Time integration scheme: predictor_corrector (Monaghan 1989) and "
        "symplectic (position Verlet) evaluate the forces twice per step, leapfrog "
        "(kick-drift-kick) once.",
    )
    cfl: Real = Field(
        0.2,
        gt=0.0,
        le=1.0,
        description="Courant number of the Monaghan-Kos step (-): at most 1, the bound of any "
        "explicit scheme; 0.2 (DualSPHysics's default) to 0.4 keep SPH runs stable.",
    )
    density_treatment: DensityTreatment = Field(
        default_factory=lambda: DeltaSPH(kind="delta_sph"),
        description="delta-SPH diffusion (default, delta 0.1), a Shepard or first-order MLS "
        "filter every N steps, or none. Default delta-SPH: with either filter the water level "
        "drifts (the Shepard filter lifts still water, the MLS filter lowers it, "
        "docs/validation/still_water_level.md), and before their sums left the walls out "
        "the water swelled under waves.",
    )


class RepulsiveWalls(Section):
    kind: Literal["repulsive"]


class DynamicWalls(Section):
    kind: Literal["dynamic"]
    layers: Whole | None = Field(
        None, ge=1, le=6, description="Wall particle layers; default: enough to cover 2h."
    )


class ModifiedDynamicWalls(Section):
    """Dynamic wall particles whose density is mirrored from the fluid at a ghost node in
    the water (English et al. 2022's mDBC) rather than integrated."""

    kind: Literal["modified_dynamic"]
    layers: Whole | None = Field(
        None, ge=1, le=6, description="Wall particle layers; default: enough to cover 2h."
    )


Walls = Annotated[RepulsiveWalls | DynamicWalls | ModifiedDynamicWalls, Field(discriminator="kind")]


class Gauge(Section):
    name: str = Field(min_length=1, pattern=r"^[A-Za-z0-9_\-]+$", description="Column name.")
    x: FiniteFloat = Field(description="Position along the flume (m).")


class PressureProbe(Section):
    name: str = Field(min_length=1, pattern=r"^[A-Za-z0-9_\-]+$", description="Column name.")
    x: FiniteFloat = Field(description="Probe position x (m).")
    z: FiniteFloat = Field(description="Probe position z (m).")


class WaveAnalysis(Section):
    """Sea-state statistics of gauges over a window, and with two or more gauges the incident
    and reflected seas at the first (summary.json's ``wave_analysis``)."""

    name: str = Field(min_length=1, pattern=r"^[A-Za-z0-9_\-]+$", description="Its label.")
    gauges: list[str] = Field(
        min_length=1,
        description="Names of gauges of the case: each gets zero-crossing and spectral "
        "statistics; with two or more, the incident and reflected spectra at the first "
        "(least squares per frequency: Goda & Suzuki, Mansard & Funke).",
    )
    start: NonNegativeFloat | None = Field(
        None,
        description="Start of the window (s); default: the ramp and then the time the peak "
        "period's wave group takes from the paddle to the farthest of the gauges.",
    )
    end: PositiveFloat | None = Field(
        None, description="End of the window (s); default: the run's."
    )
    waves: tuple[Whole, Whole] | None = Field(
        None,
        description="The window as waves [first, last] instead of an end: from the up-crossing "
        "that starts wave first to the one that ends wave last, counting the zero up-crossing "
        "waves at the first gauge from start (or its default).",
    )
    segment_seconds: PositiveFloat | None = Field(
        None,
        description="Length of the Welch spectrum's segments (s); default: 20 peak periods "
        "(the whole window if shorter; 8 half-overlapping segments if that is longer).",
    )

    @model_validator(mode="after")
    def _end_or_waves(self) -> WaveAnalysis:
        if self.waves is not None:
            if self.end is not None:
                raise ValueError("give end or waves, not both")
            if not 1 <= self.waves[0] <= self.waves[1]:
                raise ValueError(
                    f"waves must be [first, last], 1 <= first <= last, got {self.waves}"
                )
        return self


class Overtopping(Section):
    x: FiniteFloat | None = Field(
        None, description="x of the overtopping line (m); default: the seaward edge of the crest."
    )
    first_wave: Whole = Field(2, ge=1, le=1000, description="First wave of the averaging window.")
    last_wave: Whole = Field(6, ge=2, le=1000, description="Last wave of the averaging window.")
    incident_gauges: list[str] = Field(
        default_factory=list,
        description="Gauges that, with the `offshore` gauge, form an array over which each "
        "wave at the offshore gauge is split into incident and reflected waves (regular "
        "waves; least squares at the wave's frequency): summary.json's per-wave "
        "offshore_incident_height_m, offshore_incident_first_harmonic_height_m and "
        "offshore_reflection. Default: none, no split.",
    )

    @model_validator(mode="after")
    def _window_order(self) -> Overtopping:
        if self.last_wave <= self.first_wave:
            raise ValueError("last_wave must be greater than first_wave")
        return self


class Output(Section):
    snapshot_interval: PositiveFloat = Field(0.5, description="Simulated time between VTU (s).")
    probe_interval: PositiveFloat = Field(
        0.02, description="Simulated time between gauge/pressure samples (s)."
    )
    checkpoint_interval: PositiveFloat | None = Field(
        None,
        description="Simulated time between checkpoints (checkpoint.h5, for --resume) (s); "
        "default: the snapshot interval.",
    )
    checkpoint_wall_interval: PositiveFloat = Field(
        600.0,
        description="Wall-clock time between checkpoints (s), whichever of the two comes first: "
        "a killed run loses at most this much work, however slowly it runs.",
    )


class Stability(Section):
    """The stability monitor: checks run every ``check_interval`` steps; a failed check stops
    the run with a diagnosis (summary.json status "unstable", exit code 3)."""

    check_interval: Whole = Field(10, ge=1, le=10_000, description="Steps between checks (-).")
    density_error_limit: Real = Field(
        0.2,
        gt=0.0,
        le=1.0,
        description="Largest |rho/rho0 - 1| of any particle (-). Weak compressibility keeps it "
        "near 1 % in waves; an impact at speed u reaches about u/c0 (0.1 in a dam break at "
        "the wall with c0 = 20 sqrt(gH)); beyond 0.2 the pressures mean nothing.",
    )
    lost_fraction_limit: Real = Field(
        0.001,
        ge=0.0,
        le=1.0,
        description="Largest fraction of the fluid particles that may leave the domain, or enter "
        "a solid, before the run stops (-).",
    )
    energy_growth_limit: Real = Field(
        0.05,
        gt=0.0,
        le=10.0,
        description="Closed tanks only (no wavemaker): largest growth of the fluid's kinetic + "
        "potential energy, as a fraction of M g D (fluid mass, gravity, deepest water) (-).",
    )
    timestep_floor: Real = Field(
        1e-3,
        gt=0.0,
        lt=1.0,
        description="Smallest time step, as a fraction of the initial estimate (-).",
    )


class Run(Section):
    duration: PositiveFloat = Field(description="Simulated time (s).")


class Reference(Section):
    quantity: str = Field(
        "q_star",
        description="What the value is: q_star (Q/(H sqrt(g H)); also spelt "
        "dimensionless_overtopping), gauge:NAME:height, probe:NAME:max, or a dotted path to a "
        "number in summary.json (e.g. fluid_extent.x_max_m); see `sphflume study`.",
    )
    value: PositiveFloat = Field(description="Reference value.")
    source: str = Field(min_length=1, description="Citation of the reference value.")
    measures: str | None = Field(
        None, description="What the value measures, in words (shown beside it by a study)."
    )

    @field_validator("quantity")
    @classmethod
    def _known_quantity(cls, value: str) -> str:
        try:
            parse_quantity(value)
        except QuantityError as error:
            raise ValueError(str(error)) from None
        return value

    @property
    def is_q_star(self) -> bool:
        return parse_quantity(self.quantity).kind == "q_star"


class Case(Section):
    """A whole case file."""

    case: CaseInfo
    fluid: Fluid = Field(default_factory=Fluid)
    flume: Flume
    numerics: Numerics
    viscosity: Viscosity = Field(
        default_factory=lambda: LaminarSPSViscosity(kind="laminar_sps"),
        description="Viscosity model: artificial, laminar, laminar_sps or none.",
    )
    walls: Walls = Field(
        default_factory=lambda: DynamicWalls(kind="dynamic"),
        description="Wall model: dynamic (default: a fluid at rest starts in equilibrium, waves "
        "keep their height better), modified_dynamic (dynamic wall particles whose density is "
        "the fluid's beside them, mirrored through the wall: English et al. 2022's mDBC) or "
        "repulsive (SPHysics, one row of wall particles).",
    )
    wavemaker: Wavemaker = Field(default_factory=lambda: NoWavemaker(kind="none"))
    gauges: list[Gauge] = Field(default_factory=list)
    pressure_probes: list[PressureProbe] = Field(default_factory=list)
    overtopping: Overtopping | None = None
    wave_analysis: list[WaveAnalysis] = Field(default_factory=list)
    output: Output = Field(default_factory=Output)
    stability: Stability = Field(default_factory=Stability)
    run: Run
    reference: Reference | None = None

    @model_validator(mode="after")
    def _unique_probe_names(self) -> Case:
        for label, items in (("gauges", self.gauges), ("pressure_probes", self.pressure_probes)):
            names = [item.name for item in items]
            duplicates = sorted({n for n in names if names.count(n) > 1})
            if duplicates:
                raise ValueError(f"{label}: names must be unique, repeated: {duplicates}")
        return self
