"""Saville overtopping, resolution study: the four configurations (cases/saville/config1-4.toml)
at dx = 0.1, 0.075 and 0.05 m (finer if asked), run with ``sphflume batch``, and the page
cases/saville/VALIDATION.md written from the batch folder.

The page holds the batch table, the Richardson-extrapolated Q* of each configuration, the error
of every resolution against the laboratory value where the case cites one (else against the
extrapolated value, labelled as such), a plot of error against wall time per configuration, and
the machine, date, commit and exact commands.

    python scripts/saville_convergence.py                          # the study, then the page
    python scripts/saville_convergence.py --dx 0.1,0.075,0.05,0.035 --jobs 2 --threads 1
    python scripts/saville_convergence.py --page-only              # rewrite the page only
    python scripts/saville_convergence.py --collect                # table from the folders
    python scripts/saville_convergence.py --dx 0.25,0.2 --set run.duration=0.2 \
        --out /tmp/smoke --page /tmp/smoke/VALIDATION.md           # a smoke test of the chain

Re-running continues an interrupted study: ``sphflume batch`` skips every case whose folder holds
a completed run of the same case. The spacings may be run by separate invocations (``--dx 0.05``
while another batch finishes 0.075); ``--collect`` then gathers the table of all of them. Each
invocation that runs cases is recorded in ``OUT/study.json`` (command, date, machine, commit),
so ``--page-only`` can state them. ``--configs 3,4`` runs a subset of the configurations.

The run folders are not in git; each completed run's summary.json and CSV series, and the
study's records, are kept in ``cases/saville/results/`` (``--results``), which is. On a fresh
checkout the study puts them back into the batch folder first, so it runs only what is missing,
and ``--collect`` rebuilds the page from them.
"""

from __future__ import annotations

import argparse
import json
import math
import shlex
import subprocess
import sys
import time
from collections.abc import Sequence
from pathlib import Path
from typing import Any

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))
sys.path.insert(0, str(ROOT / "scripts"))

from bench import machine  # noqa: E402  (the same machine description as the benchmark)

from sphflume import batch  # noqa: E402
from sphflume.analysis.reanalysis import reanalyse  # noqa: E402
from sphflume.case.quantities import parse_quantity  # noqa: E402
from sphflume.output.atomic import atomic_write_bytes, atomic_write_text  # noqa: E402
from sphflume.probes.overtopping import EVENTS_CONVENTION, WINDOW_CONVENTION  # noqa: E402
from sphflume.studies.resolution import (  # noqa: E402  (the study's judgement, shared)
    ORDER_RANGE,
    Extrapolation,
    spacing_for_change,
)
from sphflume.studies.study import analyse as judge  # noqa: E402
from sphflume.studies.study import draw_error_against_wall_time, throughput  # noqa: E402

CONFIGS = [ROOT / "cases" / "saville" / f"config{k}.toml" for k in (1, 2, 3, 4)]
DEFAULT_DX = "0.1,0.075,0.05"
DEFAULT_OUT = ROOT / "runs" / "saville_convergence"
DEFAULT_PAGE = ROOT / "cases" / "saville" / "VALIDATION.md"
DEFAULT_RESULTS = ROOT / "cases" / "saville" / "results"
# the study is of the seed paper's paddle, which does not absorb (its runs were made before
# absorption became the default; the 20-wave table has the absorbing paddle), and of the
# seed paper's Shepard filter: its runs had it with the walls in its sums (before b5345ed,
# SWELLING_NOTE). A run today gets the filter over the fluid alone; the study is to be made
# again with the cases' delta-SPH, when the second setting goes and the kept results with it.
# Its runs had the predictor-corrector too (the shipped cases have had the leapfrog since).
STUDY_SETTINGS = (
    'wavemaker.absorption="none"',
    'numerics.density_treatment={kind="shepard", interval=30}',
    'numerics.integrator="predictor_corrector"',
)
# the conclusion of the comparison with DualSPHysics (scripts/saville_diagnosis_page.py)
DIAGNOSIS_CONCLUSION = ROOT / "cases" / "saville" / "diagnosis" / "conclusion.md"


def plot_path(page: Path) -> Path:
    """The page's plot of error against wall time, beside it."""
    return page.with_name(page.stem + "_error_vs_wall_time.png")


# What the study writes into the checkout: kept results waiting to be committed are not
# changes to the code that produced them.
STUDY_OUTPUTS = tuple(
    str(path.relative_to(ROOT)) for path in (DEFAULT_RESULTS, DEFAULT_PAGE, plot_path(DEFAULT_PAGE))
)
STUDY_FILE = "study.json"
# What the page needs of a completed run, kept in git (the run folders, with their snapshots and
# checkpoints, are not): the summary and the CSV series it was computed from (`sphflume
# reanalyse` recomputes it from them).
KEPT_FILES = ("summary.json", "gauges.csv", "overtopping.csv", "pressures.csv")
# the change of Q* between the two finest spacings the page calls converged
CONVERGED_CHANGE = 0.10


def analyse(table: Sequence[dict[str, Any]], assumed_order: float = 1.0) -> dict[str, Any]:
    """Per configuration: the study's judgement of the batch table's Q*
    (sphflume.studies.study.analyse): the extrapolation and each resolution's error against
    the laboratory value (where the case cites one) or else against the extrapolated value."""
    rows = [
        {
            **row,
            "value": row["q_star"] if row["status"] == "completed" else None,
            "reference": None if row["reference"] is None else {"value": row["reference"]},
        }
        for row in table
    ]
    judged = judge(rows, parse_quantity("q_star"), CONVERGED_CHANGE, assumed_order)
    result = {}
    for case, item in judged.items():
        against = "laboratory" if item["against"] == "reference" else "extrapolated"
        reference = item["reference"]["value"] if item["reference"] else None
        result[case] = {
            "extrapolation": item["extrapolation"],
            "reference": reference,
            "against": against,
            "rows": [{**r, "reference": reference, "against": against} for r in item["runs"]],
            "failed": [r for r in item["failed"] if r["status"] != "completed"],
        }
    return result


def plot_errors(analysis: dict[str, Any], path: Path) -> Path:
    """Two panels: Q* against dx per configuration (with the extrapolated dx -> 0 value and
    EurOtop's), and |error| against wall time, each point labelled by dx."""
    from matplotlib.figure import Figure

    figure = Figure(figsize=(12, 4.5), layout="constrained")
    convergence, cost = figure.subplots(1, 2)
    _plot_convergence(convergence, analysis)
    cases = {case: (item["rows"], item["against"]) for case, item in analysis.items()}
    draw_error_against_wall_time(cost, cases, "|error of Q*| (%)")
    figure.suptitle("Saville overtopping: resolution study")
    figure.savefig(path, dpi=120)
    return path


def _plot_convergence(ax: Any, analysis: dict[str, Any]) -> None:
    eurotop = {}
    for case, item in analysis.items():
        rows = sorted(item["rows"], key=lambda r: r["dx_m"])
        if not rows:
            continue
        (line,) = ax.plot([r["dx_m"] for r in rows], [r["q_star"] for r in rows], "o-", label=case)
        extrapolated = item["extrapolation"].value
        if extrapolated is not None:
            ax.plot(
                [0.0, rows[0]["dx_m"]],
                [extrapolated, rows[0]["q_star"]],
                ":",
                color=line.get_color(),
            )
            ax.plot([0.0], [extrapolated], "o", mfc="none", color=line.get_color())
        for r in rows:
            if r.get("eurotop_2018_q_star"):
                eurotop[round(r["eurotop_2018_q_star"], 4)] = _label(case).split(", ")[1]
    for value, freeboard in sorted(eurotop.items()):
        ax.axhline(value, color="grey", lw=0.8, ls="--")
        ax.annotate(
            f"EurOtop 2018, {freeboard} m",
            (0.0, value),
            xytext=(2, 2),
            textcoords="offset points",
            size=7,
            color="grey",
        )
    ax.set_xlim(left=0.0)
    ax.set_ylim(bottom=0.0)
    ax.set_xlabel("dx (m)")
    ax.set_ylabel("Q* = q / (H sqrt(g H))")
    ax.set_title("Q* against dx (hollow: Richardson dx -> 0)")
    ax.grid(alpha=0.3)
    if ax.lines:
        ax.legend(fontsize=8)


# What is known of Saville's measured values (searched 2026-12-12; never estimated here).
LABORATORY_NOTE = (
    "No laboratory value is cited: Saville's measurements (Saville 1955, Beach Erosion Board "
    "Tech. Memo. 64) for these four configurations are reprinted by Shao et al. (2006, Coastal "
    "Eng. 53:723-735), Hu et al. (2000, Coastal Eng. 41:433-465) and Kobayashi & Wurjanto "
    "(1989, J. Waterway Port Coastal Ocean Eng. 115:235-251), none of which could be read here; "
    "the seed paper shows them only in its Figure 6 (not readable as numbers) and states that "
    "SPHysics came within 7 % of them for configurations 1, 3 and 4 and 20 % for configuration "
    "2. Errors below are therefore against the extrapolated value, and EurOtop 2018 (a design "
    "formula for irregular waves, an order-of-magnitude check only) is shown for context."
)
# Saville's configurations: (toe depth ds, crest freeboard Rc) in m, as the cases state them.
CONFIGURATIONS = {
    "saville_config1": (0.75, 0.5),
    "saville_config2": (0.75, 1.0),
    "saville_config3": (1.5, 0.5),
    "saville_config4": (1.5, 1.0),
}


EUROTOP_NOTE = (
    "  Why a factor of 2 can fail at Rc/H = 1: EurOtop's formula (2018, eqs. 5.10-5.11) is "
    "fitted to irregular waves, where at a high freeboard only the largest waves of the "
    "spectrum overtop. In Saville's regular waves every wave has the height H, and a regular "
    "wave's run-up on a smooth slope is about xi H (Hunt's formula, xi = 1.97 here), so each "
    "wave overtops a crest at Rc = H; regular-wave Q* therefore exceeds the irregular-wave "
    "formula most at the highest freeboard. The formula is an order-of-magnitude check here, "
    "not a reference."
)


def ratio_outside(q_star: float, eurotop: float | None) -> bool:
    return bool(eurotop) and not 0.5 <= q_star / eurotop <= 2.0


def _label(case: str) -> str:
    ds, rc = CONFIGURATIONS[case]
    return f"ds {ds:g}, Rc {rc:g}"


def physics_checks(analysis: dict[str, Any], eurotop: dict[str, float]) -> list[str]:
    """The issue's checks at the finest resolution all configurations share: Q* falls with Rc
    and rises with ds; Q* within a factor 2 of EurOtop; the change from the next coarser dx."""
    finest = {
        case: {r["dx_m"]: r["q_star"] for r in item["rows"]} for case, item in analysis.items()
    }
    shared = set.intersection(*(set(v) for v in finest.values())) if finest else set()
    if set(finest) != set(CONFIGURATIONS) or not shared:
        return ["- not yet: every configuration needs a completed run at a common dx"]
    dx = min(shared)
    q = {case: finest[case][dx] for case in CONFIGURATIONS}
    lines = [f"At dx = {dx:g} m (the finest resolution all four configurations have):"]
    # (larger Q*, smaller Q*, the trend, what is fixed): Saville's ordering
    orderings = (
        ("saville_config1", "saville_config2", "falls with Rc", "ds = 0.75 m"),
        ("saville_config3", "saville_config4", "falls with Rc", "ds = 1.5 m"),
        ("saville_config3", "saville_config1", "rises with ds", "Rc = 0.5 m"),
        ("saville_config4", "saville_config2", "rises with ds", "Rc = 1 m"),
    )
    for larger, smaller, trend, fixed in orderings:
        ok = q[larger] > q[smaller]
        lines.append(
            f"- Q* {trend} at {fixed}: {q[larger]:.3g} ({_label(larger)}) "
            f"{'>' if ok else '<='} {q[smaller]:.3g} ({_label(smaller)}): "
            f"{'yes' if ok else '**no**'}"
        )
    for case in CONFIGURATIONS:
        ratio = q[case] / eurotop[case] if eurotop.get(case) else math.nan
        ok = 0.5 <= ratio <= 2.0
        lines.append(
            f"- {case}: Q* / EurOtop 2018 = {ratio:.2f} "
            f"({'within' if ok else '**outside**'} a factor of 2)"
        )
    if any(ratio_outside(q[c], eurotop.get(c)) for c in CONFIGURATIONS):
        lines.append(EUROTOP_NOTE)
    for case in CONFIGURATIONS:
        lines += convergence_lines(case, finest[case], analysis[case])
    return lines


def convergence_lines(case: str, q: dict[float, float], item: dict[str, Any]) -> list[str]:
    """The change of Q* between a configuration's two finest finished spacings, what is needed
    where it is not below 10 %, and the finer spacings not finished yet."""
    spacings = sorted(q)
    lines = []
    if len(spacings) < 2:
        lines.append(f"- {case}: the change of Q* with dx needs a second resolution (pending)")
    else:
        fine, coarser = spacings[0], spacings[1]
        change = (q[fine] - q[coarser]) / q[fine]
        ok = abs(change) < 0.10
        lines.append(
            f"- {case}: Q* changes by {change:+.1%} from dx = {coarser:g} m to {fine:g} m "
            f"(of the finer value; {'below' if ok else '**not below**'} 10 %)"
        )
        if not ok:
            lines.append(needed_resolution(case, item["extrapolation"], fine, q[fine], coarser))
    for row in sorted(item["failed"], key=lambda r: r["dx_m"] or 0.0):
        if row["dx_m"] is not None and (not spacings or row["dx_m"] < spacings[0]):
            lines.append(f"  dx = {row['dx_m']:g} m not finished: {row['status']} {row['message']}")
    return lines


def needed_resolution(
    case: str, extrapolation: Extrapolation, dx: float, q: float, coarser: float
) -> str:
    """The page's answer to "what resolution is needed" when dx is not yet converged."""
    needed = spacing_for_change(extrapolation, dx, q, coarser / dx)
    if needed is None:
        return "  needed resolution: no usable extrapolation to estimate it from"
    order = "observed" if extrapolation.observed else "assumed"
    line = (
        f"  needed resolution: by the extrapolation ({order} order {extrapolation.order:.2g}), "
        f"refining by {coarser / dx:.3g}x changes Q* by less than 10 % from dx = {needed:.2g} m, "
        f"about {(dx / needed) ** 3:.0f}x the wall time of dx = {dx:g} m (cost ~ dx^-3)"
    )
    if not extrapolation.observed:
        number = case.removeprefix("saville_config")
        line += (
            "; with an assumed order this is an estimate, to be confirmed by runs there "
            f"(`python scripts/saville_convergence.py --configs {number} --dx {needed:.2g}`)"
        )
    return line


def _fmt(value: float | None, spec: str) -> str:
    return "-" if value is None else format(value, spec)


SWELLING_NOTE = [
    "**Every run of the 6-wave table had the Shepard filter with the wall particles in its "
    "sums** (the cases' density treatment before b5345ed) and the predictor-corrector, with "
    "which the water swelled "
    "under the waves, by 3-6 % of its depth by t = 40 s and 5-14 % by t = 106 s, and the "
    "surface rose (docs/validation/water_swelling.md): their Q* are high by it (configuration "
    "1 at dx 0.1 m over waves 2-6: 0.059 against 0.039 with the same filter over the fluid "
    "alone). The shipped cases now have delta-SPH and the leapfrog; that table is to be run "
    "again with them. The 20-wave table names each row's integrator and density treatment.",
    "",
]


def page_text(
    table: Sequence[dict[str, Any]], study: dict[str, Any], plot_name: str, assumed_order=1.0
) -> str:
    """The Markdown of VALIDATION.md."""
    analysis = analyse(table, assumed_order)
    runs = study.get("runs", [])
    lines = [
        "# Saville overtopping: resolution study",
        "",
        "Written by `scripts/saville_convergence.py` from the batch folder "
        f"`{study.get('batch_folder', '?')}`; do not edit by hand.",
        "",
        *SWELLING_NOTE,
    ]
    if study.get("results_folder"):
        lines += [
            f"The summary.json and CSV series of every completed run are kept in "
            f"`{study['results_folder']}` (the run folders, with snapshots and checkpoints, are "
            "not in git): `python scripts/saville_convergence.py --collect` rebuilds this page "
            "from them on a fresh checkout, and the study run there skips those cases.",
            "",
        ]
    for number, run in enumerate(runs, start=1):
        info = run["machine"]
        cores = f"{info['cores']} cores, " if info.get("cores") else ""
        lines += [
            f"- runs ({number} of {len(runs)}): {run['date']}, commit {info['commit']}, "
            f"{info['cpu']} ({cores}{info['logical_cpus']} logical CPUs), Python "
            f"{info['python']}, numba {info['numba']}",
            f"  - command: `{run['command']}` ({run.get('cases_to_run', '?')} case(s) to run)",
            f"  - batch: `{run['batch_command']}`",
        ]
    for number, done in enumerate(study.get("reanalyses", []), start=1):
        changes = ", ".join(
            f"{item['folder']} {_fmt(item['previous_q_star'], '.4g')} -> "
            f"{_fmt(item['q_star'], '.4g')}"
            for item in done["folders"]
        )
        lines.append(
            f"- reanalysed ({number}): {done['date']}, commit {done['commit']}: the summaries of "
            "completed runs written under an older wave count were recomputed from their CSV "
            f"series (`sphflume reanalyse`), Q*: {changes}"
        )
    page = study.get("page", {})
    lines += [
        f"- page written {page.get('date', '?')} at commit {page.get('commit', '?')} by "
        f"`{page.get('command', '?')}`",
        "",
        "## All runs: the shipped cases (first-order paddle without absorption, waves 2-6)",
        "",
        batch.markdown_table(table),
        "",
        "Q* = q / (H sqrt(g H)), the mean discharge over the window of summary.json "
        "(`overtopping.window`); error = (Q* - reference) / reference where the case cites one.",
        "",
        *twenty_wave_section(),
        "## Laboratory values",
        "",
        LABORATORY_NOTE,
        "",
        "## Extrapolated Q* per configuration",
        "",
        "| configuration | Richardson Q* | order | how | laboratory Q* | EurOtop 2018 Q* |",
        "|---|---|---|---|---|---|",
    ]
    eurotop: dict[str, float] = {}
    for row in table:  # rows of runs not finished yet have none
        if row["eurotop_2018_q_star"] is not None:
            eurotop.setdefault(row["case"], row["eurotop_2018_q_star"])
    for case, item in analysis.items():
        extrapolation = item["extrapolation"]
        lines.append(
            f"| {case} | {_fmt(extrapolation.value, '.3g')} | "
            f"{_fmt(extrapolation.order, '.2f')} | {extrapolation.note} | "
            f"{_fmt(item['reference'], '.3g')} | {_fmt(eurotop.get(case), '.3g')} |"
        )
    lines += [
        "",
        "Richardson: Q*(dx) = Q*_0 + C dx^p fitted to the finest three resolutions (any ratio of "
        "spacings); where that gives no order in [{:g}, {:g}], p is assumed and the finest two "
        "are used.".format(*ORDER_RANGE),
        "",
        "## Error of each resolution",
        "",
        "| configuration | dx (m) | Q* | error | against | wall time (s) | particle-steps/s |",
        "|---|---|---|---|---|---|---|",
    ]
    for case, item in analysis.items():
        for row in item["rows"]:
            if row["against"] == "laboratory":
                against = "laboratory value"
            elif row["error"] is None:
                against = "no laboratory value cited, no usable extrapolation"
            else:
                against = "**extrapolated value** (no laboratory value cited)"
            lines.append(
                f"| {case} | {row['dx_m']:g} | {row['q_star']:.3g} | "
                f"{_fmt(row['error'], '+.1%')} | {against} | {_fmt(row['wall_time_s'], '.0f')} | "
                f"{_fmt(throughput(row), ',.0f')} |"
            )
        for row in item["failed"]:
            lines.append(
                f"| {case} | {_fmt(row['dx_m'], 'g')} | - | - | {row['status']}: "
                f"{row['message']} | - | - |"
            )
    lines += [
        "",
        "Wall time is the run's own, summed over its resumes. particle-steps/s = particles x "
        "steps / wall time: the neighbours per particle do not change with dx, so the same code "
        "on a machine as busy gives nearly the same figure at every dx; a run with a lower one "
        "shared its cores with more work, and its wall time overstates what it costs.",
        "",
        "## Checks",
        "",
        *physics_checks(analysis, eurotop),
        "",
        *diagnosis_section(),
    ]
    lines += ["", f"![error against wall time]({plot_name})", ""]
    return "\n".join(lines)


def twenty_wave_section() -> list[str]:
    """The runs over 20 waves with the laboratory's wavemaker (scripts/saville_long_runs.py),
    from their kept results; nothing while there are none."""
    from saville_long_runs import KEPT, kept_runs, window_table

    if not kept_runs():
        return []
    return [
        "## Over 20 waves: absorbing second-order paddle, draining basin with its return",
        "",
        'The shipped cases with `wavemaker.absorption = "active"`, `wavemaker.order = 2`, '
        "`flume.shape.basin_drains = true`, `flume.shape.basin_returns = true`, "
        "`run.duration = 106` and the window of waves 2-20 (`overtopping.last_wave = 20`); Q* "
        "over waves 2-6 of the same runs beside it. Written by `scripts/saville_long_runs.py` "
        f"from the results kept in `{KEPT.relative_to(ROOT)}`; each wave's volume and height "
        "in `docs/validation/saville_long_runs.md`. The height at x = 7 m is max - min of each "
        "wave, incident and reflected together; the incident height is split from the "
        "reflected wave over gauges at x = 3, 5, 7 and 8.5 m (`overtopping.incident_gauges`, "
        "where the run recorded them), crest to trough, and its first harmonic's height "
        "(twice its amplitude: what linear wavemaker theory's H is; the crest-to-trough "
        "height also counts the higher harmonics, which the first-order absorber is not "
        "tuned to). Each row's commit is the one it ran at: rows from "
        "before the absorber's slow-part tracker (4ad4dc5) had the paddle at its stroke limit "
        "for much of the run.",
        "",
        *window_table(),
        "",
    ]


def diagnosis_section() -> list[str]:
    """The conclusion of the comparison with DualSPHysics, when it has been written."""
    if not DIAGNOSIS_CONCLUSION.exists():
        return []
    return [
        "## Against DualSPHysics: which Q* to believe",
        "",
        "From [DIAGNOSIS.md](DIAGNOSIS.md) (`scripts/saville_diagnosis_page.py`), where every "
        "table it rests on is, with dx, wall time and commit:",
        "",
        DIAGNOSIS_CONCLUSION.read_text(encoding="utf-8").strip(),
        "",
    ]


def write_page(
    batch_folder: Path,
    page: Path,
    command: str,
    assumed_order: float = 1.0,
    results: Path | None = None,
) -> tuple[Path, Path]:
    """Write the page and its plot from the batch folder's batch.csv and study.json."""
    table = batch.read_table(batch_folder / "batch.csv")
    study = _read_study(batch_folder)
    study["batch_folder"] = _shown(batch_folder)
    if results is not None and results.is_dir():
        study["results_folder"] = _shown(results)
    info = machine(STUDY_OUTPUTS)
    study["page"] = {"date": _now(), "commit": info["commit"], "command": command}
    page.parent.mkdir(parents=True, exist_ok=True)
    plot = plot_path(page)
    plot_errors(analyse(table, assumed_order), plot)
    page.write_text(page_text(table, study, plot.name, assumed_order), encoding="utf-8")
    return page, plot


def _read_study(folder: Path) -> dict[str, Any]:
    try:
        return json.loads((folder / STUDY_FILE).read_text(encoding="utf-8"))
    except (OSError, ValueError):
        return {"runs": []}


def _write_study(folder: Path, study: dict[str, Any]) -> None:
    folder.mkdir(parents=True, exist_ok=True)
    atomic_write_text(folder / STUDY_FILE, json.dumps(study, indent=2) + "\n")


def _merge_study(source: Path, target: Path) -> None:
    """Add to target's study.json the records of source's it lacks (runs, reanalyses)."""
    incoming, study = _read_study(source), _read_study(target)
    changed = False
    for key in ("runs", "reanalyses"):
        known = {json.dumps(item, sort_keys=True) for item in study.get(key, [])}
        for item in incoming.get(key, []):
            if json.dumps(item, sort_keys=True) not in known:
                study.setdefault(key, []).append(item)
                changed = True
    if changed:
        study.setdefault("runs", []).sort(key=lambda item: item.get("date", ""))
        _write_study(target, study)


def _copy_kept(source: Path, target: Path) -> None:
    target.mkdir(parents=True, exist_ok=True)
    for name in KEPT_FILES:
        if (source / name).exists():
            atomic_write_bytes(target / name, (source / name).read_bytes())


def keep_results(out: Path, results: Path) -> list[str]:
    """Copy each completed run's summary and CSV series, and the study's records, from the
    batch folder into ``results`` (in git): the page can be rebuilt from them on another
    checkout, and the study goes on there without running those cases again."""
    kept = []
    for folder in sorted(path for path in out.glob("*") if path.is_dir()):
        summary = batch.read_summary(folder)
        if summary is None or summary.get("status") != "completed":
            continue
        if batch.read_summary(results / folder.name) != summary:
            _copy_kept(folder, results / folder.name)
            kept.append(folder.name)
    if (out / STUDY_FILE).exists():
        _merge_study(out, results)
    return kept


def restore_results(results: Path, out: Path) -> list[str]:
    """Put the kept results of completed runs into a batch folder that lacks them (a fresh
    checkout): `sphflume batch` then skips those cases, and the page shows them."""
    restored = []
    if not results.is_dir():
        return restored
    for folder in sorted(path for path in results.glob("*") if path.is_dir()):
        if (folder / "summary.json").exists() and not (out / folder.name).exists():
            _copy_kept(folder, out / folder.name)
            restored.append(folder.name)
    if (results / STUDY_FILE).exists():
        _merge_study(results, out)
    return restored


def _now() -> str:
    return time.strftime("%Y-%m-%d %H:%M UTC", time.gmtime())


def _shown(path: Path) -> str:
    try:
        return str(path.resolve().relative_to(ROOT))
    except ValueError:
        return str(path)


def config_numbers(text: str) -> list[int]:
    """--configs: comma-separated configuration numbers, 1 to 4."""
    if not set(text.split(",")) <= {"1", "2", "3", "4"}:
        raise argparse.ArgumentTypeError(f"{text!r}: allowed are 1, 2, 3, 4, comma-separated")
    return [int(k) for k in text.split(",")]


def selected_configs(args: argparse.Namespace) -> list[Path]:
    """The case files of --configs (all four unless a subset is named)."""
    return [CONFIGS[k - 1] for k in args.configs]


def study_overrides(args: argparse.Namespace) -> list[str]:
    """The study's own settings, then the invocation's ``--set``."""
    return [*STUDY_SETTINGS, *(args.set or [])]


def batch_command(args: argparse.Namespace) -> list[str]:
    command = ["sphflume", "batch", *(_shown(path) for path in selected_configs(args))]
    command += ["--sweep", f"numerics.particle_spacing={args.dx}", "--out", _shown(args.out)]
    for override in study_overrides(args):
        command += ["--set", override]
    for name in ("jobs", "threads", "scheduler"):
        if getattr(args, name) is not None:
            command += [f"--{name}", str(getattr(args, name))]
    return command


def reanalyse_stale(out: Path) -> list[dict[str, Any]]:
    """Reanalyse the completed runs whose summaries were written under another wave-count
    convention than this version's (``sphflume reanalyse``); what changed is recorded in
    study.json, so the page can say so."""
    changed = []
    for folder in sorted(path for path in out.glob("*") if path.is_dir()):
        summary = batch.read_summary(folder)
        if summary is None or summary.get("status") != "completed":
            continue
        window = (summary.get("overtopping") or {}).get("window") or {}
        if window.get("convention") in (WINDOW_CONVENTION, EVENTS_CONVENTION, None):
            continue
        result = reanalyse(folder)
        previous, now = result.previous_q_star, result.q_star
        changed.append({"folder": folder.name, "previous_q_star": previous, "q_star": now})
    if changed:
        study = _read_study(out)
        study.setdefault("reanalyses", []).append(
            {"date": _now(), "commit": machine(STUDY_OUTPUTS)["commit"], "folders": changed}
        )
        _write_study(out, study)
    return changed


def run_study(args: argparse.Namespace, command: str) -> int:
    """Run (or continue) the batch; record the invocation in study.json."""
    for name in restore_results(args.results, args.out):
        print(f"{name}: completed earlier (kept in {_shown(args.results)}), not run again")
    if args.out.is_dir():
        for item in reanalyse_stale(args.out):
            print(
                f"reanalysed {item['folder']} (older wave count): Q* "
                f"{_fmt(item['previous_q_star'], '.4g')} -> {_fmt(item['q_star'], '.4g')}"
            )
    planned = batch_command(args)
    try:
        jobs = batch.plan(
            selected_configs(args),
            args.out,
            overrides=study_overrides(args),
            sweeps=[f"numerics.particle_spacing={args.dx}"],
        )
    except Exception:  # invalid: `sphflume batch` below says why, and exits 2
        jobs = []
    to_run = sum(job.action != "skip" for job in jobs)
    if to_run:  # an invocation that only finds everything done is not a run of the study
        args.out.mkdir(parents=True, exist_ok=True)
        study = _read_study(args.out)
        study.setdefault("runs", []).append(
            {
                "date": _now(),
                "machine": machine(STUDY_OUTPUTS),
                "command": command,
                "batch_command": shlex.join(planned),
                "cases_to_run": to_run,
            }
        )
        _write_study(args.out, study)
    executable = [sys.executable, "-m", "sphflume", *planned[1:]]
    process = subprocess.Popen(executable, cwd=ROOT)
    try:
        code = process.wait()
    except KeyboardInterrupt:
        # Ctrl-C reached the batch too: let it checkpoint its cases and exit (killing it, as
        # subprocess.run would, leaves its workers orphaned and its cases without a summary)
        code = process.wait()
    keep_results(args.out, args.results)
    return code


def table_from_folders(args: argparse.Namespace) -> list[dict[str, Any]]:
    """The batch table of every case and spacing of the study, read from the run folders (runs
    made by separate batch invocations, some still going or interrupted); written as the
    folder's batch.csv and batch.md."""
    jobs = batch.plan(
        CONFIGS,
        args.out,
        overrides=study_overrides(args),
        sweeps=[f"numerics.particle_spacing={args.dx}"],
    )
    outcomes = [_outcome(batch.read_summary(job.folder)) for job in jobs]
    table = batch.rows(jobs, outcomes)
    for row, job in zip(table, jobs, strict=True):
        if row["dx_m"] is None:  # no summary yet: the spacing is the swept value
            row["dx_m"] = float(dict(job.swept)["numerics.particle_spacing"])
    batch.write_tables(table, args.out)
    return table


def _outcome(summary: dict[str, Any] | None) -> batch.Outcome:
    if summary is None:
        return batch.Outcome("not run", "no summary yet (not started, or running)")
    status = summary.get("status", "?")
    message = ""
    if status == "interrupted":
        message = f"at t = {summary.get('simulated_time_s', 0.0):.1f} s (resumable)"
    elif status == "unstable":
        message = ((summary.get("stability") or {}).get("diagnosis") or {}).get("detail", "")
    return batch.Outcome(status, message, summary)


def main(argv: Sequence[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--dx", default=DEFAULT_DX, help=f"spacings in m (default {DEFAULT_DX})")
    parser.add_argument(
        "--configs",
        type=config_numbers,
        default=[1, 2, 3, 4],
        help="configurations to run, e.g. 1,2 (default all four; the page shows every one "
        "the batch folder holds)",
    )
    parser.add_argument("--out", type=Path, default=DEFAULT_OUT, help="batch folder")
    parser.add_argument("--page", type=Path, default=DEFAULT_PAGE, help="page to write")
    parser.add_argument(
        "--results",
        type=Path,
        default=DEFAULT_RESULTS,
        help="where completed runs' summaries and CSV series are kept (in git)",
    )
    parser.add_argument("--jobs", type=int, help="cases at once (sphflume batch --jobs)")
    parser.add_argument("--threads", type=int, help="threads per case")
    parser.add_argument("--scheduler", help="Dask scheduler address")
    parser.add_argument(
        "--set",
        action="append",
        metavar="KEY=VALUE",
        help="case override for every run (a smoke test: --set run.duration=0.5)",
    )
    parser.add_argument(
        "--assumed-order", type=float, default=1.0, help="Richardson order when none is observed"
    )
    parser.add_argument(
        "--page-only",
        action="store_true",
        help="only (re)write the page from the batch folder's batch.csv",
    )
    parser.add_argument(
        "--collect",
        action="store_true",
        help="no runs: rebuild batch.csv from the run folders of --dx (runs of separate "
        "invocations, some interrupted or still going), then write the page",
    )
    args = parser.parse_args(argv)
    shown_argv = sys.argv[1:] if argv is None else list(argv)
    command = shlex.join(["python", "scripts/saville_convergence.py", *shown_argv])
    code = 0
    if not (args.page_only or args.collect):
        code = run_study(args, command)
        if code not in (0, 1):  # 1: some case failed, which the page shows
            return code
    if args.collect:
        restore_results(args.results, args.out)
        if not args.out.is_dir():
            print(f"error: {args.out} not found: run the study first", file=sys.stderr)
            return 2
        for item in reanalyse_stale(args.out):
            print(f"reanalysed {item['folder']} (older wave count)")
        keep_results(args.out, args.results)
        table_from_folders(args)
    if not (args.out / "batch.csv").exists():
        print(f"error: {args.out / 'batch.csv'} not found: run the study first", file=sys.stderr)
        return 2
    page, plot = write_page(args.out, args.page, command, args.assumed_order, args.results)
    print(f"wrote {page} and {plot}")
    return code


if __name__ == "__main__":
    sys.exit(main())
