"""Starting cases written by `sphflume init`: complete, valid, and small enough to read. They
name the leapfrog, as the shipped cases do (one force evaluation per step; a case that names
no integrator gets the predictor-corrector)."""

from __future__ import annotations

from typing import Any

SAVILLE_1_SHAPE: dict[str, Any] = {  # Saville's configuration 1 layout
    "kind": "beach_structure",
    "flat_length": 2.1,
    "beach_slope": 0.1,
    "toe_depth": 0.75,
    "structure_slope": 1.0 / 3.0,
    "crest_freeboard": 0.5,
    "crest_width": 1.0,
    "basin_length": 3.0,
    "basin_depth": 2.0,
}

TEMPLATES: dict[str, dict[str, Any]] = {
    "wave_flume": {
        "case": {
            "name": "wave_flume",
            "description": "Regular waves from a piston paddle over a 1:10 beach onto a 1:3 "
            "impermeable structure (Saville's configuration 1 layout).",
        },
        "fluid": {"density": 1000.0, "sound_speed_coefficient": 10.0},
        "flume": {
            "water_depth": 3.0,
            "shape": SAVILLE_1_SHAPE,
        },
        "numerics": {"particle_spacing": 0.05, "cfl": 0.2, "integrator": "leapfrog"},
        "viscosity": {"kind": "laminar_sps"},
        "walls": {"kind": "dynamic"},
        "wavemaker": {"kind": "piston", "wave_height": 1.0, "period": 4.73, "ramp_periods": 1.0},
        "gauges": [{"name": "offshore", "x": 7.0}, {"name": "toe", "x": 24.6}],
        "overtopping": {"first_wave": 2, "last_wave": 6},
        "output": {"snapshot_interval": 0.5, "probe_interval": 0.02},
        "run": {"duration": 40.0},
    },
    "irregular_flume": {
        "case": {
            "name": "irregular_flume",
            "description": "A JONSWAP sea from an absorbing piston over a 1:10 beach onto a 1:3 "
            "structure (Saville's configuration 1 layout), EurOtop from the toe array.",
        },
        "fluid": {"density": 1000.0, "sound_speed_coefficient": 10.0},
        "flume": {
            "water_depth": 3.0,
            "shape": {**SAVILLE_1_SHAPE, "basin_drains": True, "basin_returns": True},
        },
        # delta-SPH (the default, written out; docs/validation/water_swelling.md)
        "numerics": {
            "particle_spacing": 0.1,
            "cfl": 0.2,
            "density_treatment": {"kind": "delta_sph", "delta": 0.1},
            "integrator": "leapfrog",
        },
        "viscosity": {"kind": "laminar_sps"},
        "walls": {"kind": "dynamic"},
        "wavemaker": {
            "kind": "piston_spectrum",
            "significant_wave_height": 1.0,
            "peak_period": 4.73,
            "gamma": 3.3,
            "seed": 2,  # the paddle's largest excursion is the sea's: some seeds need more room
        },
        "gauges": [
            {"name": "toe", "x": 24.6},
            {"name": "toe_b", "x": 23.35},
            {"name": "toe_c", "x": 21.2},
        ],
        "wave_analysis": [{"name": "toe", "gauges": ["toe", "toe_b", "toe_c"]}],
        "overtopping": {},
        "stability": {"density_error_limit": 0.3},
        "output": {"snapshot_interval": 2.0, "probe_interval": 0.05},
        "run": {"duration": 460.0},
    },
    "dam_break": {
        "case": {
            "name": "dam_break",
            "description": "Martin & Moyce (1952) water column, width a = 0.05715 m, height 2a.",
        },
        "flume": {
            "water_depth": 0.1143,
            "water_extent": [0.0, 0.05715],
            "wall_height": 0.3,
            "shape": {"kind": "polyline", "points": [[0.0, 0.0], [0.9, 0.0]]},
        },
        "fluid": {"sound_speed_coefficient": 20.0},
        "numerics": {
            "particle_spacing": 0.0028575,
            "cfl": 0.2,
            "density_treatment": {"kind": "delta_sph", "delta": 0.1},
            "integrator": "leapfrog",
        },
        "viscosity": {"kind": "artificial", "alpha": 0.05},
        "walls": {"kind": "dynamic"},
        "output": {"snapshot_interval": 0.01},
        "run": {"duration": 0.12},
    },
    "hydrostatic_tank": {
        "case": {"name": "hydrostatic_tank", "description": "Water at rest in a closed tank."},
        "flume": {
            "water_depth": 1.0,
            "wall_height": 1.5,
            "shape": {"kind": "polyline", "points": [[0.0, 0.0], [1.0, 0.0]]},
        },
        "fluid": {"sound_speed_coefficient": 20.0},
        "numerics": {
            "particle_spacing": 0.05,
            "cfl": 0.2,
            "density_treatment": {"kind": "delta_sph", "delta": 0.1},
            "integrator": "leapfrog",
        },
        "viscosity": {"kind": "artificial", "alpha": 0.1},
        "walls": {"kind": "dynamic"},
        "output": {"snapshot_interval": 0.5},
        "run": {"duration": 5.0},
    },
}
