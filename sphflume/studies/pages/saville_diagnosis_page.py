"""The diagnosis of Saville configuration 1 against DualSPHysics: tables from the runs of
``scripts/saville_diagnosis.py``, written to ``cases/saville/DIAGNOSIS.md``.

Each finished run folder in ``runs/saville_diagnosis`` is analysed once into a compact record
(``cases/saville/diagnosis/<run>.json``, in git, with the commit, dx and wall time of the run),
so the page can be rebuilt on a fresh checkout from the records alone:

    python scripts/saville_diagnosis_page.py            # analyse new runs, write the page
    python scripts/saville_diagnosis_page.py --collect  # the page from the kept records only

The conclusion is the hand-written part of the page (``cases/saville/diagnosis/conclusion.md``);
``scripts/saville_convergence.py`` copies it into VALIDATION.md.
"""

from __future__ import annotations

import argparse
import json
import math
from pathlib import Path
from typing import Any

import numpy as np

from sphflume.analysis.flume_analysis import (
    breaking_events,
    overturning_x,
    period_heights,
    runup_level,
    wall_gap,
    wave_heights,
)
from sphflume.analysis.report import write_report
from sphflume.output.series import CsvSeries
from sphflume.probes.overtopping import wave_starts
from sphflume.studies.pages import REPOSITORY
from sphflume.studies.pages.bench import machine
from sphflume.studies.pages.saville_diagnosis import OUT, VARIANTS
from sphflume.studies.pages.saville_diagnosis_tables import (
    COMMON_TIME,
    G,
    H,
    T,
    _f,
    _label,
    _status,
    breaking_table,
    comparison_table,
    gap_table,
    gauge_table,
    rerun_table,
    runup_table,
    sweep_table,
    toe_rest_level,
)
from sphflume.studies.records import quantize_png

ROOT = REPOSITORY


RECORDS = ROOT / "cases" / "saville" / "diagnosis"


STUDY_RESULTS = ROOT / "cases" / "saville" / "results"


# runs of the resolution study set beside the diagnosis runs (gauges at 7 m and the toe only)
STUDY_RUNS = {"defaults_dx0.05": STUDY_RESULTS / "saville_config1_particle_spacing-0.05"}


PAGE = ROOT / "cases" / "saville" / "DIAGNOSIS.md"


CONCLUSION = RECORDS / "conclusion.md"


SNAPSHOT_TIMES = (23.3, 23.8, 24.3, 24.8)  # wave 3 breaking and its tongue over the crest


FIXED_WINDOW = (14.75, 33.83)  # the window (sphflume's waves 2-6 at dx 0.1, 2026-12-15)


PERIODS = range(1, 8)


# an unstable or interrupted run's record holds what it reached (an interrupted one is resumed
# by scripts/saville_diagnosis.py)
FINISHED = ("completed", "unstable", "interrupted")


# the runs set beside DualSPHysics's in section 1 (with snapshots at the same instants)
COMPARED = ("defaults", "defaults_rerun", "leapfrog", "dsph_a", "dsph_b", "seed")


def geometry(summary: dict[str, Any]) -> dict[str, Any]:
    """Toe, crest and basin of the run's flume (from its inputs)."""
    shape = summary["inputs"]["flume"]["shape"]
    depth = summary["inputs"]["flume"]["water_depth"]
    toe_z = depth - shape["toe_depth"]
    x_toe = shape["flat_length"] + toe_z / shape["beach_slope"]
    crest_z = depth + shape["crest_freeboard"]
    x_crest = x_toe + (crest_z - toe_z) / shape["structure_slope"]
    x_back = x_crest + shape["crest_width"]
    basin_z = crest_z - shape["basin_depth"]
    return {
        "still_water": depth,
        "beach": ((shape["flat_length"], 0.0), (x_toe, toe_z)),
        "face": ((x_toe, toe_z), (x_crest, crest_z)),
        "crest": ((x_crest, crest_z), (x_back, crest_z)),
        "basin": ((x_back, basin_z), (x_back + shape["basin_length"], basin_z)),
        "rc": shape["crest_freeboard"],
        "x_toe": x_toe,
    }


def bed_depth(x: float, geo: dict[str, Any]) -> float:
    (x0, _), (x1, z1) = geo["beach"]
    if x <= x0:
        return geo["still_water"]
    if x <= x1:
        return geo["still_water"] - z1 * (x - x0) / (x1 - x0)
    (_, zt), (xc, zc) = geo["face"]
    return geo["still_water"] - (zt + (zc - zt) * (x - x1) / (xc - x1))


def _snapshots(folder: Path):
    import meshio

    for path in sorted((folder / "snapshots").glob("*.vtu")):
        mesh = meshio.read(path)
        time = float(np.asarray(mesh.field_data.get("TimeValue", [np.nan])).ravel()[0])
        points = mesh.points
        yield time, points[:, 0], points[:, 2], mesh.point_data["kind"].astype(np.int8)


def analyse_run(folder: Path, name: str | None = None) -> dict[str, Any]:
    """The record of one finished run: everything the page tabulates (without snapshots, the
    run-up, breaking and gaps are left empty)."""
    summary = json.loads((folder / "summary.json").read_text())
    dx = summary["particle_spacing_m"]
    geo = geometry(summary)
    gauges = CsvSeries.load(folder / "gauges.csv")
    t = np.asarray(gauges.column("t"))
    line = CsvSeries.load(folder / "overtopping.csv")
    tl, volume = np.asarray(line.column("t")), np.asarray(line.column("volume_m2"))
    overtopping = summary["overtopping"]
    start, end = FIXED_WINDOW
    fixed = (np.interp(end, tl, volume) - np.interp(start, tl, volume)) / (end - start)
    if tl[-1] < end:
        fixed = math.nan
    record: dict[str, Any] = {
        "folder": name or folder.name,
        "dx_m": dx,
        "particles": summary["particles"]["total"],
        "steps": summary["steps"],
        "wall_time_s": summary["wall_time_s"],
        "threads": summary["threads"],
        "particles_lost": summary["balance"]["particles_lost"],
        "status": summary["status"],
        "rc_m": geo["rc"],
        "q_star": overtopping.get("q_star"),
        "window": overtopping.get("window"),
        "q_star_fixed": fixed / (H * math.sqrt(G * H)),
        "volume_end": float(volume[-1]),
        "volume_common": float(np.interp(COMMON_TIME, tl, volume))
        if tl[-1] >= COMMON_TIME
        else None,
        "t_end": float(tl[-1]),
        "message": summary.get("message", ""),
        "events": overtopping.get("event_volumes_m2", []),
        "h_offshore": period_heights(t, np.asarray(gauges.column("offshore")), T, PERIODS),
        "h_toe": period_heights(t, np.asarray(gauges.column("toe")), T, PERIODS),
        "crest_depth": _crest_depths(t, gauges, geo["rc"]),
    }
    names = [c for c in gauges.columns if c != "t"]
    positions = {g["name"]: float(g["x"]) for g in summary["inputs"].get("gauges", [])}
    xs = [positions.get(n) for n in names]
    along = sorted(
        (x, n) for x, n in zip(xs, names, strict=True) if x is not None and x <= geo["x_toe"]
    )
    record["gauges"] = [
        {
            "x": x,
            "depth": bed_depth(x, geo),
            "period_heights": period_heights(t, np.asarray(gauges.column(n)), T, PERIODS),
            "wave_heights": wave_heights(t, np.asarray(gauges.column(n)), H, T),
        }
        for x, n in along
    ]
    if (folder / "snapshots").is_dir():
        record.update(_from_snapshots(folder, geo, dx, t, np.asarray(gauges.column("toe"))))
        record["breaking"] = _breaking(record, t, gauges, along, geo)
    else:
        record.update(runup=[], gap_rest={}, gap_flow={}, breaking=[])
        record["wave_starts"] = wave_starts(t, np.asarray(gauges.column("toe")), H, T)
    record["toe_rest_level"] = toe_rest_level(t, np.asarray(gauges.column("toe")))
    record["commit"] = _run_commit(folder)
    return record


def _breaking(record, t, gauges, along, geo) -> list[dict[str, float]]:
    """Each wave's breaking: where its crest first overturns (snapshots), the height then at the
    gauge nearest that x (max - min of eta over the period around it) and the still-water depth
    there."""
    found = []
    for n, (time, x) in enumerate(breaking_events(*record.pop("overturning"), T), start=1):
        gauge_x, name = min(along, key=lambda item: abs(item[0] - x))
        eta = np.asarray(gauges.column(name))
        inside = (t >= time - 0.5 * T) & (t < time + 0.5 * T) & np.isfinite(eta)
        height = float(np.ptp(eta[inside])) if inside.any() else math.nan
        found.append(
            {
                "event": n,
                "t": time,
                "x": x,
                "gauge_x": gauge_x,
                "height": height,
                "depth": bed_depth(x, geo),
            }
        )
    return found


def _crest_depths(t: np.ndarray, gauges: CsvSeries, rc: float) -> list[float | None]:
    """Deepest water over the crest (the crest gauge's eta less Rc) in each period window."""
    if "crest" not in gauges.columns:
        return []
    eta = np.asarray(gauges.column("crest"))
    depths = []
    for k in PERIODS:
        inside = (t >= k * T) & (t < (k + 1) * T) & np.isfinite(eta)
        depths.append(float(eta[inside].max() - rc) if inside.any() else None)
    return depths


def snapshots_png(folder: Path) -> Path | None:
    """The run's particles at SNAPSHOT_TIMES near the structure (``sphflume report --times``),
    kept beside its record."""
    import shutil
    import tempfile

    with tempfile.TemporaryDirectory() as plots:
        written, _ = write_report(
            folder, plots, color="speed", x_range=(19.0, 31.0), times=SNAPSHOT_TIMES
        )
        for path in written:
            if path.name.startswith("snapshots"):
                target = RECORDS / f"{folder.name}_snapshots.png"
                shutil.copyfile(path, target)
                quantize_png(target)
                return target
    return None


def _from_snapshots(folder: Path, geo, dx: float, t: np.ndarray, toe: np.ndarray) -> dict:
    """Run-up per wave (highest wetted level on the face above still water) and wall gaps."""
    starts = wave_starts(t, toe, H, T)
    runup = [-math.inf] * len(starts)
    gaps: dict[str, list[float]] = {"face": [], "crest": [], "basin": []}
    rest: dict[str, float] = {}
    last = None
    overturning: tuple[list[float], list[float]] = ([], [])
    for time, x, z, kind in _snapshots(folder):
        last = (x, z, kind)
        overturning[0].append(time)
        overturning[1].append(
            overturning_x(x, z, kind, (5.0, geo["crest"][0][0] + 1.0), dx, geo["still_water"])
        )
        if abs(time - 2.0) < 1e-6:  # the waves have not reached the beach yet
            beach = ((12.0, bed_level(12.0, geo)), (20.0, bed_level(20.0, geo)))
            rest["beach"] = wall_gap(x, z, kind, beach, dx)
            rest["face"] = wall_gap(x, z, kind, geo["face"], dx)
        level = runup_level(x, z, kind, geo["face"], dx)
        for n, s in enumerate(starts):
            e = starts[n + 1] if n + 1 < len(starts) else s + T
            if s <= time < e and math.isfinite(level):
                runup[n] = max(runup[n], level - geo["still_water"])
        if starts and time >= starts[0]:
            for name in gaps:
                gap = wall_gap(x, z, kind, geo[name], dx)
                if math.isfinite(gap):
                    gaps[name].append(gap)
    flow = {name: (float(np.median(v)) if v else None) for name, v in gaps.items()}
    if last is not None:
        rest["basin_end"] = wall_gap(*last, geo["basin"], dx)
    return {
        "wave_starts": starts,
        "runup": [r if math.isfinite(r) else None for r in runup],
        "gap_rest": rest,
        "gap_flow": flow,
        "overturning": overturning,
    }


def bed_level(x: float, geo: dict[str, Any]) -> float:
    """z of the bed at x (still-water level less the depth there)."""
    return geo["still_water"] - bed_depth(x, geo)


def _run_commit(folder: Path) -> str:
    record = folder / "diagnosis_run.json"
    if record.exists():
        return json.loads(record.read_text()).get("commit", "?")
    if folder.parent == STUDY_RESULTS:
        return "a2c55ef (the resolution study, cases/saville/VALIDATION.md)"
    return "?"


def page_text(records: list[dict[str, Any]]) -> str:
    info = machine((str(PAGE.relative_to(ROOT)), str(RECORDS.relative_to(ROOT))))
    groups: dict[str, list[dict[str, Any]]] = {}
    for r in records:
        group = VARIANTS.get(r["folder"].rsplit("_dx", 1)[0], ("other",))[0]
        groups.setdefault(group, []).append(r)
    compare = [r for r in records if r["folder"].rsplit("_dx", 1)[0] in COMPARED]
    compare = sorted(compare, key=lambda r: (r["folder"].split("_dx")[0], -r["dx_m"]))
    conclusion = CONCLUSION.read_text() if CONCLUSION.exists() else "(not written yet)\n"
    lines = [
        "# Saville configuration 1: sphflume against DualSPHysics",
        "",
        "Written by `scripts/saville_diagnosis_page.py` from the records in "
        "`cases/saville/diagnosis/` (one per run of `scripts/saville_diagnosis.py`, with its "
        f"commit, dx and wall time); page written at commit {info['commit']} on {info['cpu']}. "
        "Every sphflume run: configuration 1 (ds 0.75 m, Rc 0.5 m unless said), 40 s, one "
        "thread unless the run table says (two or three runs at a time on the 2 cores: wall "
        "times carry that load), gauges "
        "every 2 m and every 0.5 m from x = 14 m (DualSPHysics B's settings at Rc 0.5, 0.6 and "
        "0.7 m: every 2 m only), snapshots every 0.1 s. "
        "DualSPHysics rows: issue 13 (DualSPHysics 5.4 CPU, dp = 0.1 m, run by the issue's "
        "author). Wave heights: max - min of eta in the windows [kT, (k+1)T). The commits of "
        "the runs all have the solver arithmetic of 877cf1d (later ones changed the thread "
        "handling and swap, rather than copy, the SPS arrays) except where the table says; a "
        "run resumed under a later commit is listed with that one. From 87d65a1 on (the "
        "`rerun` rows, and any run of that commit or later) the rates pass adds each "
        "particle's pair terms in another order (in SIMD lanes) and the neighbour list is "
        "rebuilt on another (equally exact) test: the physics is the same, so a rerun row's "
        "difference from the row it repeats is round-off, grown by the flow.",
        "",
        "## Conclusion",
        "",
        conclusion.strip(),
        "",
        "## 1. Where the flows part",
        "",
        *comparison_table(compare),
        "",
    ]
    defaults = [r for r in records if r["folder"].startswith("defaults_")]
    for r in defaults[:1]:
        lines += [*gauge_table(r), ""]
    times = ", ".join(f"{t:g}" for t in SNAPSHOT_TIMES)
    lines += [
        f"The same instants (t = {times} s: wave 3 breaking, its run-up and tongue over the "
        "crest), coloured by speed (`sphflume report DIR --times ...`):",
        "",
    ]
    for r in compare:
        if (RECORDS / f"{r['folder']}_snapshots.png").exists():
            lines += [f"- {_label(r)}: ![{r['folder']}](diagnosis/{r['folder']}_snapshots.png)"]
    lines.append("")
    lines += [
        "## 2. What moves Q*, one setting at a time (dx 0.1 m)",
        "",
        *sweep_table(groups.get("sweep", []) + groups.get("dsph", []) + groups.get("seed", [])),
        "",
        "Run-up on the face is capped near Rc = 0.5 m here: the water goes over the crest.",
        "",
        "Freeboard, with DualSPHysics B's settings:",
        "",
        *sweep_table(groups.get("freeboard", [])),
        "",
        "Round-off: runs repeated at a later commit whose rates pass adds the same pair "
        "terms in another order (the physics and the settings are the same; the dx 0.05 rerun "
        "is the shipped case's outputs, gauges offshore and at the toe with snapshots every "
        "0.5 s, on 2 threads, so its time steps also land on other output times). The change "
        "is what round-off alone, grown by the breaking flow, does to Q*: the scale against "
        "which a difference of a few per cent between settings must be read.",
        "",
        *rerun_table(records),
        "",
        "## 3. The boundary: fluid-wall gap (m)",
        "",
        "Distance of the nearest fluid particle to the nominal wall line less dx/2 (0: as the "
        "initial lattice, whose first row is dx/2 from the line), median over bins of 2 dx along "
        "the wall and, under flow, over the snapshots from the first wave at the toe on.",
        "",
        *gap_table(
            groups.get("sweep", [])
            + groups.get("rerun", [])
            + groups.get("dsph", [])
            + groups.get("seed", [])
        ),
        "",
        "## 4. Physics against empirical laws",
        "",
        "Breaking on the 1:10 beach (the gauge of each wave's largest height before the toe) "
        "against Weggel (1972), Hb/db = b - a Hb/(g T^2), a = 43.8 (1 - exp(-19 m)), "
        "b = 1.56/(1 + exp(-19.5 m)) (Shore Protection Manual 1984, eqs 2-93, 2-94; Coastal "
        "Engineering Manual II-4, Figure II-4-2); waves 2-6:",
        "",
        *breaking_table(
            defaults
            + groups.get("seed", [])
            + [r for r in records if r["folder"].startswith("leapfrog_")]
        ),
        "",
        "Run-up on the 1:3 face with the crest out of reach (Rc = 3 m) against Hunt (1959), "
        "R/H = xi with H the wave height at the toe and xi = tan(alpha)/sqrt(H/L0) (Battjes "
        "1974 form; Coastal Engineering Manual II-4, eq. II-4-26; for breaking waves, xi up to "
        "about 2-3):",
        "",
        *runup_table(groups.get("runup", [])),
        "",
        "## Runs",
        "",
        "| run | dx (m) | particles | steps | wall time (s) | threads | particles lost | commit "
        "| status |",
        "|---|---|---|---|---|---|---|---|---|",
    ]
    for r in records:
        lines.append(
            f"| {r['folder']} | {r['dx_m']:g} | {r['particles']:,} | {r['steps']:,} | "
            f"{r['wall_time_s']:.0f} | {r['threads']} | {_f(r.get('particles_lost'), 'd')} | "
            f"{r['commit']} | {_status(r)} |"
        )
    return "\n".join(lines) + "\n"


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--collect", action="store_true", help="only the kept records")
    args = parser.parse_args()
    text, count = page(args.collect)
    PAGE.write_text(text, encoding="utf-8")
    print(f"wrote {PAGE.relative_to(ROOT)} ({count} runs)")


def page(collect: bool = True) -> tuple[str, int]:
    """The page's text and its count of runs: from the kept records (``collect``), or after
    analysing the finished runs of OUT that have no record yet."""
    RECORDS.mkdir(parents=True, exist_ok=True)
    if not collect and OUT.is_dir():
        for folder in sorted(OUT.iterdir()):
            summary = folder / "summary.json"
            record = RECORDS / f"{folder.name}.json"
            if not summary.exists() or json.loads(summary.read_text())["status"] not in FINISHED:
                continue
            if record.exists() and record.stat().st_mtime >= summary.stat().st_mtime:
                continue
            print(f"analysing {folder.name}", flush=True)
            record.write_text(json.dumps(analyse_run(folder), indent=1), encoding="utf-8")
            if folder.name.rsplit("_dx", 1)[0] in COMPARED:
                snapshots_png(folder)
    for record_path in sorted(RECORDS.glob("*.json")):
        # records analysed before the toe's level at rest was kept: from the run's gauges alone
        record = json.loads(record_path.read_text())
        folder = STUDY_RUNS.get(record_path.stem, OUT / record_path.stem)
        gauges_path = folder / "gauges.csv"
        if "toe_rest_level" not in record and gauges_path.exists():
            gauges = CsvSeries.load(gauges_path)
            level = toe_rest_level(np.asarray(gauges.column("t")), np.asarray(gauges.column("toe")))
            record["toe_rest_level"] = level
            record_path.write_text(json.dumps(record, indent=1), encoding="utf-8")
    for name, folder in STUDY_RUNS.items():
        record = RECORDS / f"{name}.json"
        if folder.is_dir() and not record.exists():
            print(f"analysing {folder.name} as {name}", flush=True)
            record.write_text(json.dumps(analyse_run(folder, name), indent=1), encoding="utf-8")
    order = {name: k for k, name in enumerate(VARIANTS)}
    records = [json.loads(p.read_text()) for p in RECORDS.glob("*.json")]
    records.sort(key=lambda r: (order.get(r["folder"].rsplit("_dx", 1)[0], 99), -r["dx_m"]))
    return page_text(records), len(records)
