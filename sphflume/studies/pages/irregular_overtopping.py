"""The shipped irregular-sea overtopping cases, end to end: q, Q*, Pov and EurOtop 2018.

Each case is run as shipped: cases/saville/config1_irregular.toml (Saville configuration 1,
JONSWAP Hm0 = 1.0 m, Tp = 4.73 s, gamma 3.3, dx 0.1 m, 460 s) and
cases/lnec_seawall_irregular.toml (the LNEC seawall flume, Hm0 = 0.40 m, Tp = 3.79 s, gamma
3.3, dx 0.04 m, 400 s), both with an absorbing piston, a basin that drains and returns its
water in front of the paddle (the still-water level holds) and a three-gauge array at the toe.
From each run's summary: the incident sea at the toe (Mansard & Funke split at the array's
first gauge: Hm0, Tm-1,0, the reflection coefficient), the mean overtopping discharge q over
the toe analysis's window, Q* = q / sqrt(g Hm0^3), the proportion of overtopping waves Pov and
EurOtop 2018's Q* from the same Hm0 and Tm-1,0 (eqs. 5.10 and 5.11, mean-value approach), side
by side.

    python scripts/irregular_overtopping.py [--runs saville1,lnec] [--jobs 2]   # into runs/
    python scripts/irregular_overtopping.py --collect                           # the page

writes docs/validation/irregular_overtopping.md; each completed run's summary and record are
kept in docs/validation/irregular_overtopping_runs (in git; the page reads no series: those
kept before are in git history at 4d30596). A run stopped with the session goes on from its
checkpoint when the script is run again (while runs/ lasts); its summary is kept too, and its
row shows what it measured over its window and where it stopped.
"""

from __future__ import annotations

import json
from pathlib import Path

from sphflume.studies.campaign import (
    completed,
    page_header,
    reached,
    run_and_keep,
    run_named_then_write,
)
from sphflume.studies.pages import REPOSITORY

ROOT = REPOSITORY

OUT = ROOT / "runs" / "irregular_overtopping"
PAGE = ROOT / "docs" / "validation" / "irregular_overtopping.md"
KEPT = ROOT / "docs" / "validation" / "irregular_overtopping_runs"
# the page reads the summary and the record only (the series stay in runs/; those kept before
# are in git history at 4d30596)
KEPT_FILES = ("summary.json", "script_run.json")
RUNS = {
    "saville1": ROOT / "cases" / "saville" / "config1_irregular.toml",
    "lnec": ROOT / "cases" / "lnec_seawall_irregular.toml",
}
TOE = "toe"


def run(name: str, threads: int) -> str:
    # a sea may take longer than a session: keep what a stopped one measured (the page says
    # where it stopped)
    return run_and_keep(
        RUNS[name], name, [], threads, (OUT, KEPT), KEPT_FILES, ROOT, keep_stopped=True
    )


def folder(name: str) -> Path:
    """Where a run's results are: kept once complete; else the run in runs/ (going on, or
    stopped) where it reached further than what a stopped run left kept (a session may end
    before a long sea does), else the kept one."""
    if completed(KEPT / name) or reached(OUT / name) <= reached(KEPT / name):
        return KEPT / name
    return OUT / name


def measured(summary: dict) -> dict:
    """What the page shows of a sea run's summary: the toe's incident sea and the
    overtopping block's discharge, Q*, Pov and EurOtop."""
    (toe,) = [entry for entry in summary["wave_analysis"] if entry["name"] == TOE]
    block = summary["overtopping"]
    complete = [wave for wave in block.get("waves", []) if wave["complete"]]
    return {
        "window": block["window"],
        "waves": len(complete),
        "target_hm0": toe["target"]["hm0_m"],
        "hm0": block["sea"]["hm0_m"],
        "tm_minus_1_0": block["sea"]["tm_minus_1_0_s"],
        "reflection": toe.get("split", {}).get("reflection_coefficient"),
        "q": block.get("mean_discharge_m2_s"),
        "q_star": block.get("q_star"),
        "pov": block.get("pov"),
        "eurotop": block.get("eurotop_2018_q_star"),
    }


def _g(value: float | None, digits: int = 4) -> str:
    return "" if value is None else f"{value:.{digits}g}"


def run_row(name: str, path: Path) -> str:
    summary = json.loads((path / "summary.json").read_text(encoding="utf-8"))
    record = json.loads((path / "script_run.json").read_text(encoding="utf-8"))
    cost = (
        f"| {name} | {summary['particle_spacing_m']:g} | {summary['particles']['total']:,} | "
        f"{summary['simulated_time_s']:.0f} | {summary['wall_time_s']:,.0f} | "
        f"{record.get('cpu', 'CPU not recorded')}, {record['commit']} |"
    )
    stopped = ""
    if summary["status"] != "completed":
        stopped = f"{summary['status']} at t = {summary['simulated_time_s']:.1f} s"
        if summary.get("overtopping", {}).get("q_star") is None:
            return f"{cost} {stopped} |" + " |" * 9
        stopped = f" ({stopped})"
    m = measured(summary)
    ratio = m["q_star"] / m["eurotop"] if m["q_star"] is not None and m["eurotop"] else None
    window = m["window"]
    return (
        f"{cost} {window['t_start_s']:.0f}-{window['t_end_s']:.0f}{stopped} | {m['waves']} | "
        f"{m['hm0']:.3f} ({m['hm0'] / m['target_hm0'] - 1:+.0%}) | {m['tm_minus_1_0']:.2f} | "
        f"{_g(m['reflection'], 2)} | {_g(m['q'], 3)} | {_g(m['q_star'], 3)} | "
        f"{_g(m['pov'], 2)} | {_g(m['eurotop'], 3)} | {_g(ratio, 2)} |"
    )


def page() -> str:
    lines = page_header(
        "Irregular seas over a structure, end to end (issue 16)",
        "irregular_overtopping.py",
        __doc__,
    )
    lines += [
        "| run | dx (m) | particles | simulated (s) | wall time (s) | CPU, commit | window (s) | "
        "complete waves at the toe | incident Hm0 at the toe (m), against the target | "
        "incident Tm-1,0 (s) | Kr at the toe | q (m^2/s) | Q* | Pov | EurOtop 2018 Q* | "
        "Q* / EurOtop |",
        "|---|---:|---:|---:|---:|---|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|",
    ]
    for name in RUNS:
        path = folder(name)
        if (path / "summary.json").exists():
            lines.append(run_row(name, path))
        else:
            lines.append(f"| {name} | not run |" + " |" * 14)
    lines += [
        "",
        "The incident sea at the toe is the split's at the toe array's first gauge (Welch "
        "spectra over the toe analysis's window, 0.5-3 fp); Q* and EurOtop take its Hm0 "
        "and Tm-1,0. Pov counts a wave (zero up-crossing at the toe gauge) as overtopping "
        "when more than half a particle's area crosses the line during it.",
        "",
    ]
    return "\n".join(lines)


def main() -> None:
    """What `python scripts/irregular_overtopping.py` does."""
    run_named_then_write(__doc__.split("\n")[0], RUNS, run, PAGE, page, ROOT)
