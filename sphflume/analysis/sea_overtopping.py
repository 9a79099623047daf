"""The ``overtopping`` block of an irregular sea: the mean discharge over a time window, Q*
and EurOtop 2018 from the incident sea at the toe, per-wave volumes and the proportion of
overtopping waves.

EurOtop's formulas are fitted to the incident spectral height Hm0 and period Tm-1,0 at the
toe of the structure, so they are taken, in this order of preference, from the incident sea of
the case's ``[[wave_analysis]]`` named ``toe`` (an array: the split), from its first gauge
(one gauge: incident and reflected together), or from the target sea at the paddle; the block
says which. Q* = q / sqrt(g Hm0^3) with the same Hm0.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from sphflume.analysis.wave_analysis import default_start, wave_analysis_block
from sphflume.analysis.waves import up_crossings
from sphflume.build.setup import Setup
from sphflume.case.schema import BeachStructureShape
from sphflume.output.series import CsvSeries
from sphflume.probes.overtopping import eurotop_2018, per_wave_volumes

TOE_ANALYSIS = "toe"
EUROTOP_FORMULA = (
    "EurOtop (2018) mean overtopping of a smooth slope, the smaller of eq. 5.10 (breaking "
    "waves) and eq. 5.11 (the non-breaking maximum), mean-value approach, with Hm0 and Tm-1,0 "
    "of the incident sea at the toe"
)
OVERTOPPING_WAVE_VOLUME = 0.5  # in dx^2: a wave overtops when more than this crosses the line


def sea_overtopping_block(
    setup: Setup, line: np.ndarray, gauges: CsvSeries | None
) -> dict[str, Any]:
    """The block for a sea: ``line`` the overtopping series' rows (t, volume, ...)."""
    t, volume = line[:, 0], line[:, 1]
    toe = _toe_entry(setup, gauges)
    sea = _toe_sea(setup, toe)
    t0 = toe["window"]["t_start_s"] if toe else default_start(setup, [setup.overtopping_x])
    t1 = float(t[-1])
    block: dict[str, Any] = {
        "line_x_m": setup.overtopping_x,
        "volume_m2": float(volume[-1]),
        "sea": sea,
        "window": {"t_start_s": t0, "t_end_s": t1, "convention": "a time window"},
    }
    if not t1 > t0:
        block["message"] = f"the run is too short for the window (it starts at {t0:.4g} s)"
        return block
    v0, v1 = np.interp([t0, t1], t, volume)
    q = float((v1 - v0) / (t1 - t0))
    hm0 = sea["hm0_m"]
    block.update(
        mean_discharge_m2_s=q,
        q_star=q / math.sqrt(setup.g * hm0**3),
        q_star_definition="q / sqrt(g Hm0^3), Hm0 of the sea above",
        message="",
    )
    block.update(_per_wave(setup, t, volume, t0, t1, gauges, toe))
    shape = setup.case.flume.shape
    if isinstance(shape, BeachStructureShape):
        block["eurotop_2018_q_star"] = eurotop_2018(
            hm0, sea["tm_minus_1_0_s"], shape.structure_slope, shape.crest_freeboard, setup.g
        )
        block["eurotop_2018_formula"] = EUROTOP_FORMULA
    return block


def _toe_entry(setup: Setup, gauges: CsvSeries | None) -> dict[str, Any] | None:
    entries = wave_analysis_block(setup, gauges) or []
    found = [e for e in entries if e["name"] == TOE_ANALYSIS and "error" not in e]
    return found[0] if found else None


def _toe_sea(setup: Setup, toe: dict[str, Any] | None) -> dict[str, Any]:
    """Hm0 and Tm-1,0 for EurOtop and Q*, and where they come from."""
    if toe is not None and "split" in toe:
        incident = toe["split"]["incident"]
        source = f"incident sea at the toe array {toe['gauges']} (split at {toe['gauges'][0]})"
        return {
            "hm0_m": incident["hm0"],
            "tm_minus_1_0_s": incident["tm_minus_1_0"],
            "source": source,
        }
    if toe is not None:
        first = toe["gauges"][0]
        spectral = toe["statistics"][first]["spectral"]
        source = f"sea at the toe gauge {first} (incident and reflected together: no array)"
        return {
            "hm0_m": spectral["hm0"],
            "tm_minus_1_0_s": spectral["tm_minus_1_0"],
            "source": source,
        }
    sea = setup.case.wavemaker
    return {
        "hm0_m": sea.significant_wave_height,
        "tm_minus_1_0_s": sea.peak_period / 1.1,
        "source": "the target sea at the paddle, Tm-1,0 = Tp / 1.1 (EurOtop's rule for a "
        "JONSWAP sea): the case has no [[wave_analysis]] named toe",
    }


def _per_wave(setup, t, volume, t0, t1, gauges, toe) -> dict[str, Any]:
    """Waves by zero up-crossing at the toe analysis's first gauge, each's overtopped volume
    (from its up-crossing to the next), and Pov, the fraction of them that overtop."""
    if toe is None or gauges is None:
        return {"waves": [], "overtopping_waves": None, "pov": None}
    t_gauge = gauges.column("t")
    eta = gauges.column(toe["gauges"][0])
    inside = (t_gauge >= t0) & (t_gauge <= t1) & np.isfinite(eta)
    starts = [float(s) for s in up_crossings(t_gauge[inside], eta[inside])]
    threshold = OVERTOPPING_WAVE_VOLUME * setup.dx**2
    rows = [
        {"wave": n, "t_start_s": a, "t_end_s": b, "complete": c, "overtopped_volume_m2": v}
        for n, (a, b, v, c) in enumerate(per_wave_volumes(t, volume, starts), start=1)
    ]
    complete = [row for row in rows if row["complete"]]
    overtopping = sum(row["overtopped_volume_m2"] > threshold for row in complete)
    return {
        "waves": rows,
        "overtopping_waves": int(overtopping),
        "pov": overtopping / len(complete) if complete else None,
        "pov_definition": f"complete waves at {toe['gauges'][0]} (zero up-crossings) that "
        f"carry more than {OVERTOPPING_WAVE_VOLUME:g} dx^2 across the line",
    }
