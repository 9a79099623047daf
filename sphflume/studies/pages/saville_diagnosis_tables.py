"""The tables of cases/saville/DIAGNOSIS.md from the analysed records of its runs, and the flume's
numbers they use (:mod:`sphflume.studies.pages.saville_diagnosis_page` writes the page).
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from sphflume.analysis.flume_analysis import (
    hunt_runup,
    surf_similarity,
    weggel_breaker_depth,
)
from sphflume.studies.pages.saville_diagnosis import VARIANTS

T, H, G = 4.73, 1.0, 9.81


# an overturning where H/d is below this is a few particles thrown off a steep crest (incident
# meeting reflected wave) in water too deep for depth-limited breaking
DEEP_JET = 0.8


COMMON_TIME = 25.0  # every run so far reached it: the overtopped volume then is comparable


BEACH_SLOPE, FACE_SLOPE = 0.1, 1.0 / 3.0


# DualSPHysics 5.4 at dp = 0.1 m (issue 13; its author's runs; Q* over FIXED_WINDOW)
DUALSPHYSICS = {
    "DualSPHysics A (h = 1.7 dp, c0 = 20 sqrt(gd))": {
        "q_star_fixed": 0.0164,
        "volume_end": 1.47,
        "events": [0.28, 0.11, 0.35, 0.41, 0.11],
        "h_offshore": [1.05, 1.03, 1.02, 1.08, 1.09, 1.05, 1.10],
        "h_toe": [0.20, 0.98, 0.80, 0.81, 0.71, 0.76, 0.88],
    },
    "DualSPHysics B (h = 2 dp, c0 = 10 sqrt(gd))": {
        "q_star_fixed": 0.0201,
        "volume_end": 2.27,
        "events": [0.49, 0.18, 0.32, 0.27, 0.43],
        "h_offshore": [1.08, 1.03, 1.05, 1.08, 1.14, 1.13, 1.15],
        "h_toe": [0.23, 1.23, 0.94, 0.94, 1.06, 1.09, 1.03],
    },
}


REST_WINDOW = (1.0, 3.0)  # s: the water at the toe is still at rest (the first wave: t > 8 s)


def toe_rest_level(t: np.ndarray, toe: np.ndarray) -> float:
    """Mean elevation the toe gauge reads above still water before the first wave arrives."""
    quiet = (t >= REST_WINDOW[0]) & (t <= REST_WINDOW[1]) & np.isfinite(toe)
    return float(toe[quiet].mean()) if quiet.any() else math.nan


def _f(value: Any, spec: str = ".3g") -> str:
    if value is None or (isinstance(value, float) and not math.isfinite(value)):
        return "-"
    return format(value, spec)


def _row(values: list[Any], spec: str = ".2f") -> str:
    return " ".join(_f(v, spec) for v in values)


def _variant(record: dict[str, Any]) -> str:
    return record["folder"].rsplit("_dx", 1)[0]


def _mean_toe_height(record: dict[str, Any]) -> float | None:
    """Mean wave height at the toe over periods 2-6 (m)."""
    toe = [h for h in record["h_toe"][1:6] if h is not None and math.isfinite(h)]
    return float(np.mean(toe)) if toe else None


def rerun_table(records: list[dict[str, Any]]) -> list[str]:
    """Each rerun beside the run it repeats: what round-off alone does to the results."""
    lines = [
        "| run | commit | Q* (waves 2-6) | Q* rerun | change | Q* over 14.75-33.83 s, "
        "first / rerun | mean H at the toe, periods 2-6 (m), first / rerun | wall time (s), "
        "first / rerun |",
        "|---|---|---|---|---|---|---|---|",
    ]
    first = {(_variant(r), r["dx_m"]): r for r in records}
    for rerun in records:
        original = first.get((_variant(rerun).removesuffix("_rerun"), rerun["dx_m"]))
        if not _variant(rerun).endswith("_rerun") or original is None:
            continue
        toe = [_f(_mean_toe_height(r), ".2f") for r in (original, rerun)]
        lines.append(
            f"| {_label(original)} | {original['commit']} / {rerun['commit']} "
            f"| {_f(original['q_star'], '.4f')} | {_f(rerun['q_star'], '.4f')} "
            f"| {rerun['q_star'] / original['q_star'] - 1.0:+.1%} "
            f"| {_f(original['q_star_fixed'], '.4f')} / {_f(rerun['q_star_fixed'], '.4f')} "
            f"| {toe[0]} / {toe[1]} "
            f"| {original['wall_time_s']:.0f} / {rerun['wall_time_s']:.0f} |"
        )
    return lines


def _label(record: dict[str, Any]) -> str:
    name = _variant(record)
    text = VARIANTS[name][1] if name in VARIANTS else name
    return f"sphflume: {text}, dx {record['dx_m']:g}"


def comparison_table(records: list[dict[str, Any]]) -> list[str]:
    lines = [
        "| run | Q* (own window: waves) | Q* over t = 14.75-33.83 s | volume landward at the end "
        "(m^2/m) | overtopped volume per event 1-5 (m^2/m) | H at x = 7.0, periods 1-7 | "
        "H at the toe, periods 1-7 | deepest water on the crest, periods 1-7 | run-up: highest "
        "wetted point on the face above still water, waves 1-7 (m; capped near the crest at "
        "Rc = 0.5 m plus the wall gap) |",
        "|---|---|---|---|---|---|---|---|---|",
    ]
    for name, d in DUALSPHYSICS.items():
        lines.append(
            f"| {name} | - | {d['q_star_fixed']:.4f} | {d['volume_end']:.2f} | "
            f"{_row(d['events'])} | {_row(d['h_offshore'])} | {_row(d['h_toe'])} | - | - |"
        )
    for r in records:
        window = r.get("window") or {}
        waves = f" (waves {window.get('first_wave')}-{window.get('last_wave')})" if window else ""
        lines.append(
            f"| {_label(r)} | {_f(r['q_star'], '.4f')}{waves} | {_f(r['q_star_fixed'], '.4f')} | "
            f"{r['volume_end']:.2f} | {_row(r['events'][:5])} | {_row(r['h_offshore'])} | "
            f"{_row(r['h_toe'])} | {_row(r.get('crest_depth', []))} | {_row(r['runup'])} |"
        )
    return lines


def gauge_table(record: dict[str, Any]) -> list[str]:
    lines = [
        f"Wave height (max - min per period window) along the flume, {_label(record)}:",
        "",
        "| x (m) | depth (m) | H, periods 1-7 (m) |",
        "|---|---|---|",
    ]
    for g in record["gauges"]:
        if g["x"] % 2.0 == 0.0 or g["x"] == record["gauges"][-1]["x"]:
            lines.append(f"| {g['x']:g} | {g['depth']:.2f} | {_row(g['period_heights'])} |")
    return lines


def sweep_table(records: list[dict[str, Any]]) -> list[str]:
    lines = [
        "| setting changed from the defaults | Q* (waves 2-6) | change | Q* over 14.75-33.83 s "
        "| mean H at the toe, periods 2-6 (m) | mean run-up on the face, waves 2-6 (m) "
        f"| overtopped volume at t = {COMMON_TIME:g} s (m^2/m) | wall time (s) | status |",
        "|---|---|---|---|---|---|---|---|---|",
    ]
    bases = {r["dx_m"]: r for r in records if _variant(r) == "defaults"}
    for r in records:
        change = "-"
        base = bases.get(r["dx_m"])
        if base is not None and r["q_star"] is not None and base["q_star"]:
            change = f"{r['q_star'] / base['q_star'] - 1.0:+.0%}"
        runup = [v for v in r["runup"][1:6] if v is not None]
        lines.append(
            f"| {_label(r)} | {_f(r['q_star'], '.4f')} | {change} | "
            f"{_f(r['q_star_fixed'], '.4f')} | "
            f"{_f(_mean_toe_height(r), '.2f')} | "
            f"{_f(float(np.mean(runup)) if runup else None, '.2f')} | "
            f"{_f(r.get('volume_common'), '.2f')} | {r['wall_time_s']:.0f} | {_status(r)} |"
        )
    return lines


def gap_table(records: list[dict[str, Any]]) -> list[str]:
    lines = [
        "| run | beach at rest (t = 2 s) | face at rest (t = 2 s) | face under flow | crest "
        "under flow | basin floor under flow | basin floor at the end | effective freeboard "
        "Rc + crest gap (m) | toe gauge at rest, t = 1-3 s (m above still water) |",
        "|---|---|---|---|---|---|---|---|---|",
    ]
    for r in records:
        rest, flow = r["gap_rest"], r["gap_flow"]
        crest = flow.get("crest")
        effective = r["rc_m"] + crest if crest is not None else None
        lines.append(
            f"| {_label(r)} | {_f(rest.get('beach'), '.3f')} | {_f(rest.get('face'), '.3f')} | "
            f"{_f(flow.get('face'), '.3f')} | {_f(crest, '.3f')} | {_f(flow.get('basin'), '.3f')} "
            f"| {_f(rest.get('basin_end'), '.3f')} | {_f(effective, '.2f')} "
            f"| {_f(r.get('toe_rest_level'), '+.4f')} |"
        )
    return lines


def breaking_table(records: list[dict[str, Any]]) -> list[str]:
    lines = [
        "| run | breaking | t (s) | x (m) | Hb (m), at gauge x | db (m) | Hb/db "
        "| Weggel's Hb/db for this Hb | Weggel's db for this Hb (m) |",
        "|---|---|---|---|---|---|---|---|---|",
    ]
    for r in records:
        for b in r["breaking"][:7]:
            if not math.isfinite(b["height"]) or b["depth"] <= 0:
                continue
            weggel = weggel_breaker_depth(b["height"], T, BEACH_SLOPE, G)
            on = "structure face" if b["x"] > r["gauges"][-1]["x"] else "beach"
            if b["height"] / b["depth"] < DEEP_JET:
                on = "spray off a steep crest in deep water, not depth-limited"
            lines.append(
                f"| {_label(r)} | {b['event']} ({on}) | {b['t']:.1f} | {b['x']:.2f} | "
                f"{b['height']:.2f} ({b['gauge_x']:g}) | {b['depth']:.2f} | "
                f"{b['height'] / b['depth']:.2f} | {b['height'] / weggel:.2f} | {weggel:.2f} |"
            )
    return lines


def runup_table(records: list[dict[str, Any]]) -> list[str]:
    lines = [
        "| run | wave | H at the toe (m) | xi | run-up R (m) | Hunt R = H xi (m) | R / Hunt |",
        "|---|---|---|---|---|---|---|",
    ]
    for r in records:
        toe_heights = wave_heights_at(r, r["gauges"][-1]["x"]) if r["gauges"] else []
        for n, level in enumerate(r["runup"][:6], start=1):
            h_toe = toe_heights[n - 1] if n - 1 < len(toe_heights) else None
            if level is None or h_toe is None or not math.isfinite(h_toe):
                continue
            hunt = hunt_runup(h_toe, T, FACE_SLOPE, G)
            lines.append(
                f"| {_label(r)} | {n} | {h_toe:.2f} | "
                f"{surf_similarity(h_toe, T, FACE_SLOPE, G):.2f} | {level:.2f} | {hunt:.2f} | "
                f"{level / hunt:.2f} |"
            )
    return lines


def wave_heights_at(record: dict[str, Any], x: float) -> list[float]:
    for g in record["gauges"]:
        if g["x"] == x:
            return g["wave_heights"]
    return []


def _status(record: dict[str, Any]) -> str:
    if record["status"] == "completed":
        return "completed"
    return f"{record['status']} at t = {record['t_end']:.1f} s: {record['message'].split(':')[0]}"
