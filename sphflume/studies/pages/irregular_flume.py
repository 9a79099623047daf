"""An irregular sea in a flat flume, measured: issue 16's generation and reflection tests.

The flume is tests/data/irregular_flume_long.toml (the case of
tests/validation/test_irregular_flume.py, which asserts what this page shows): d = 0.4 m, a
JONSWAP sea of Hm0 = 0.06 m, Tp = 1.2 s (L = 1.94 m at Tp), gamma 3.3, seed 0, from an
absorbing piston, dx = 0.02 m, for 130 s (about 120 waves of Tm = 1 s after the ramp). Two
ends: a vertical wall at x = 4 m ("wall"), and a 1:10 beach from x = 2.8 m that runs up out of
the water ("beach"); "_mdbc" runs have modified dynamic walls (walls.kind =
"modified_dynamic", the paddle's too). A three-gauge array 1 L from the paddle (x = 1.94,
2.134 and 2.464 m: 0.1 L and 0.27 L apart) splits the sea into its incident and reflected
parts (least squares per frequency, Mansard & Funke). Asked: the incident Hm0 and Tp at 1 L
within 10 % and 5 % of the target, and a reflection coefficient above 0.9 at the wall and much
lower above the beach.

    python scripts/irregular_flume.py [--threads 1] [--jobs 2] [--runs wall,beach]   # into runs/
    python scripts/irregular_flume.py --collect                  # the page from the runs

writes docs/validation/irregular_flume.md; each completed run's summary, record and what the
page prints of its gauge series (figures.json: the reflection per band) are kept in
docs/validation/irregular_flume_runs (in git), from which the page is written.
"""

from __future__ import annotations

import json
from pathlib import Path

from sphflume.analysis.spectral_split import split_spectra
from sphflume.case.io import validate_saved_case
from sphflume.output.series import CsvSeries
from sphflume.studies.campaign import (
    page_header,
    run_and_keep,
    run_facts,
    run_named_then_write,
)
from sphflume.studies.pages import REPOSITORY
from sphflume.studies.records import read_figures

ROOT = REPOSITORY

CASE = ROOT / "tests" / "data" / "irregular_flume_long.toml"
OUT = ROOT / "runs" / "irregular_flume"
PAGE = ROOT / "docs" / "validation" / "irregular_flume.md"
KEPT = ROOT / "docs" / "validation" / "irregular_flume_runs"
# the page prints the rest from figures.json (the band table, from the full gauge series when
# the run is kept); the series stay in runs/ (those kept before: git history at 4d30596)
KEPT_FILES = ("summary.json", "script_run.json")
HM0, TP = 0.06, 1.2
# the case ends in the wall; the beach replaces it; each end also at dx 0.015 m (Hm0 / dx = 4),
# where the 48 s runs of docs/validation/irregular_resolution.md lost less of the sea's height
BEACH = "flume.shape.points=[[0.0, 0.0], [2.8, 0.0], [7.8, 0.5]]"
FINER = "numerics.particle_spacing=0.015"
MODIFIED_WALLS = "walls.kind=modified_dynamic"  # English et al. (2022)'s mDBC
RUNS = {
    "wall": (),
    "beach": (BEACH,),
    "wall_dx0.015": (FINER,),
    "beach_dx0.015": (BEACH, FINER),
    "wall_mdbc": (MODIFIED_WALLS,),
    "beach_mdbc": (BEACH, MODIFIED_WALLS),
    "wall_mdbc_dx0.015": (FINER, MODIFIED_WALLS),
}


def overrides(name: str) -> list[str]:
    return list(RUNS[name])


def run(name: str, threads: int) -> str:
    return run_and_keep(
        CASE, name, overrides(name), threads, (OUT, KEPT), KEPT_FILES, ROOT, figures=figures
    )


def figures(folder: Path) -> dict:
    """What the page prints of a completed run that its summary does not hold: the band
    table's reflection per band (from the gauge series)."""
    summary = json.loads((folder / "summary.json").read_text(encoding="utf-8"))
    (entry,) = summary["wave_analysis"]
    return {"band_reflection": band_reflection(folder, entry)}


def measured(folder: Path) -> dict:
    """The array's analysis and the run's cost, from its summary."""
    summary, facts = run_facts(folder)
    (entry,) = summary["wave_analysis"]
    return {"entry": entry, **facts}


def page() -> str:
    lines = page_header(
        "An irregular sea in a flat flume (issue 16)", "irregular_flume.py", __doc__
    )
    lines += [
        "| run | dx (m) | particles | wall time (s) | CPU, commit | window (s) | "
        "Welch segments | waves at a1 | Hm0 at a1 (m) | incident Hm0 (m) | against 0.06 m | "
        "incident Tp (s) | against 1.2 s | incident Tm-1,0 (s) | reflection coefficient |",
        "|---|---:|---:|---:|---|---|---|---:|---:|---:|---:|---:|---:|---:|---:|",
    ]
    empty = " |" * 13
    for name in RUNS:
        folder = KEPT / name if (KEPT / name / "summary.json").exists() else OUT / name
        if not (folder / "summary.json").exists():
            lines.append(f"| {name} | not run |{empty}")
            continue
        m = measured(folder)
        if m["status"] != "completed":
            stopped = f"{m['status']} at t = {m['simulated_time_s']:.1f} s"
            lines.append(f"| {name} | {stopped} |{empty}")
            continue
        entry = m["entry"]
        incident = entry["split"]["incident"]
        window = entry["window"]
        welch = entry["spectrum"]
        lines.append(
            f"| {name} | {m['dx']:g} | {m['particles']:,} | {m['wall_time_s']:,.0f} | "
            f"{m['cpu']}, {m['commit']} | "
            f"{window['t_start_s']:.1f}-{window['t_end_s']:.1f} | "
            f"{welch['segments']} x {welch['segment_s']:.1f} s | "
            f"{entry['statistics']['a1']['zero_crossing']['waves']} | "
            f"{entry['statistics']['a1']['spectral']['hm0']:.4f} | {incident['hm0']:.4f} | "
            f"{incident['hm0'] / HM0 - 1:+.1%} | {incident['tp']:.3f} | "
            f"{incident['tp'] / TP - 1:+.1%} | {incident['tm_minus_1_0']:.3f} | "
            f"{entry['split']['reflection_coefficient']:.2f} |"
        )
    lines += [
        "",
        "Welch spectra (the summary's: 8 half-overlapping segments of the window, or 20 Tp "
        "if longer), Hann window; statistics over 0.5-3 fp. Tp is the S^5-weighted peak "
        "(Tp5). The incident Hm0 against the nominal 0.06 m includes the window's own sample "
        "of the random sea (about 2 % here: docs/validation/irregular_resolution.md, its "
        "segment table).",
        "",
        *band_table(),
    ]
    return "\n".join(lines)


# bands of the peak frequency fp over which the reflection is told apart
BANDS = ((0.5, 0.8), (0.8, 1.2), (1.2, 1.6), (1.6, 2.2), (2.2, 3.0))


def band_table() -> list[str]:
    """Each completed run's reflection coefficient per band of the sea (the summary's split
    redone from the gauge series with its window and segments, kept in figures.json), and
    each band's share of the incident energy: whether a run's Kr is the peak's or the ends of
    the band's."""
    heading = " | ".join(f"{lo:g}-{hi:g} fp" for lo, hi in BANDS)
    lines = [
        "Reflection coefficient per band, sqrt(E_r / E_i) over the band's usable frequencies "
        "(in brackets: the band's share of the incident energy over 0.5-3 fp):",
        "",
        f"| run | {heading} | 0.5-3 fp, so redone | the summary's |",
        "|---|" + "---:|" * (len(BANDS) + 2),
    ]
    for name in RUNS:
        folder = KEPT / name
        if not (folder / "summary.json").exists():
            continue
        m = measured(folder)
        if m["status"] != "completed":
            continue
        kept = read_figures(folder) or figures(folder)
        *bands, (whole, _) = kept["band_reflection"]
        cells = [f"{kr:.2f} ({share:.2f})" for kr, share in bands]
        summary_kr = m["entry"]["split"]["reflection_coefficient"]
        lines.append(f"| {name} | {' | '.join(cells)} | {whole:.2f} | {summary_kr:.2f} |")
    return [*lines, ""]


def band_reflection(folder: Path, entry: dict) -> list[tuple[float, float]]:
    """(Kr, share of the incident energy) per band of BANDS, then over all of them, for the
    run kept in ``folder`` whose summary's array analysis is ``entry``."""
    import numpy as np

    summary = json.loads((folder / "summary.json").read_text(encoding="utf-8"))
    x = {gauge.name: gauge.x for gauge in validate_saved_case(summary["inputs"]).gauges}
    gauges = CsvSeries.load(folder / "gauges.csv")
    t = gauges.column("t")
    inside = (t >= entry["window"]["t_start_s"]) & (t <= entry["window"]["t_end_s"])
    eta = np.array([gauges.column(name)[inside] for name in entry["gauges"]])
    split = split_spectra(
        t[inside],
        eta,
        [x[name] for name in entry["gauges"]],
        entry["split"]["depth_m"],
        segment_seconds=entry["spectrum"]["segment_s"],
    )
    f, usable = split.incident.frequency, split.usable
    incident, reflected = split.incident.density, split.reflected.density
    fp = 1.0 / TP
    whole = usable & (f > BANDS[0][0] * fp) & (f <= BANDS[-1][1] * fp)
    found = []
    for lo, hi in (*BANDS, (BANDS[0][0], BANDS[-1][1])):
        band = usable & (f > lo * fp) & (f <= hi * fp)
        found.append(
            (
                float(np.sqrt(reflected[band].sum() / incident[band].sum())),
                float(incident[band].sum() / incident[whole].sum()),
            )
        )
    return found


def main() -> None:
    """What `python scripts/irregular_flume.py` does."""
    run_named_then_write(__doc__.split("\n")[0], RUNS, run, PAGE, page, ROOT)
