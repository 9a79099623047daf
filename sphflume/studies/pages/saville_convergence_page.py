"""The text and plot of cases/saville/VALIDATION.md from a Saville convergence study
(:mod:`sphflume.studies.pages.saville_convergence` runs it).
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from pathlib import Path
from typing import Any

from sphflume import batch
from sphflume.case.quantities import parse_quantity
from sphflume.studies.pages import REPOSITORY
from sphflume.studies.pages.saville_long_runs import KEPT, kept_runs, window_table
from sphflume.studies.records import quantize_png
from sphflume.studies.resolution import (  # (the study's judgement, shared)
    ORDER_RANGE,
    Extrapolation,
    spacing_for_change,
)
from sphflume.studies.study import analyse as judge
from sphflume.studies.study import draw_error_against_wall_time, throughput

ROOT = REPOSITORY


# the conclusion of the comparison with DualSPHysics (scripts/saville_diagnosis_page.py)
DIAGNOSIS_CONCLUSION = ROOT / "cases" / "saville" / "diagnosis" / "conclusion.md"


def plot_path(page: Path) -> Path:
    """The page's plot of error against wall time, beside it."""
    return page.with_name(page.stem + "_error_vs_wall_time.png")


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
    quantize_png(path)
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
            f"The summary.json of every completed run is kept in "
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
