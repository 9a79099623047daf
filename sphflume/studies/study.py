"""`sphflume study`: error against run time for any case, from a batch over particle spacings.

From the batch's run folders: per case and spacing the quantity, wall time and particle-steps
per second; the Richardson-extrapolated value with its order (sphflume.studies.resolution);
each spacing's error against the case's ``[reference]`` where it cites one for this quantity,
else against the extrapolation (labelled); the spacing at which refining once more (by the
sweep's finest ratio) changes the quantity by less than the target, and its wall time on this
machine extrapolated from the runs. Written as DIR/STUDY.md, DIR/study.json and
DIR/study_error_vs_wall_time.png.
"""

from __future__ import annotations

import json
import math
import time
from collections.abc import Sequence
from dataclasses import asdict
from pathlib import Path
from typing import Any

from sphflume.batch import read_summary
from sphflume.case.quantities import Quantity, parse_quantity
from sphflume.output.atomic import atomic_write_text
from sphflume.runtime.machine import describe
from sphflume.studies.quantities import value_of
from sphflume.studies.resolution import (
    ORDER_RANGE,
    CostModel,
    Extrapolation,
    cost_model,
    richardson,
    spacing_for_change,
)

SPACING_KEY = "numerics.particle_spacing"
PAGE, RECORD, PLOT = "STUDY.md", "study.json", "study_error_vs_wall_time.png"


def run_rows(
    table: Sequence[dict[str, Any]], quantity: Quantity, out_dir: Path
) -> list[dict[str, Any]]:
    """The batch table's rows with the quantity of each completed run (None where missing)."""
    found = []
    for row in table:
        folder = Path(out_dir) / row["folder"]
        summary = read_summary(folder)
        value = None
        if row["status"] == "completed" and summary is not None:
            value = value_of(quantity, summary, folder)
        found.append(
            {
                "case": row["case"],
                "folder": row["folder"],
                "dx_m": row["dx_m"],
                "status": row["status"],
                "message": row["message"],
                "particles": row["particles"],
                "steps": row["steps"],
                "wall_time_s": row["wall_time_s"],
                "particle_steps_per_s": throughput(row),
                "value": value,
                "reference": _reference(summary, quantity),
            }
        )
    return found


def throughput(row: dict[str, Any]) -> float | None:
    """particles x steps / wall time of a batch row (None where a number is missing)."""
    if not (row.get("particles") and row.get("steps") and row.get("wall_time_s")):
        return None
    return row["particles"] * row["steps"] / row["wall_time_s"]


def _reference(summary: dict[str, Any] | None, quantity: Quantity) -> dict[str, Any] | None:
    """The case's [reference] as the run read it, if it is of this quantity."""
    reference = ((summary or {}).get("inputs") or {}).get("reference")
    if not reference:
        return None
    if parse_quantity(reference.get("quantity", "q_star")).text != quantity.text:
        return None
    return {k: reference.get(k) for k in ("value", "source", "measures")}


def analyse(
    rows: Sequence[dict[str, Any]],
    quantity: Quantity,
    target: float,
    assumed_order: float = 1.0,
) -> dict[str, dict[str, Any]]:
    """Per case: extrapolation, errors, the spacing for the target change and its cost."""
    by_case: dict[str, list[dict[str, Any]]] = {}
    for row in rows:
        by_case.setdefault(row["case"], []).append(row)
    result = {}
    for case, case_rows in sorted(by_case.items()):
        usable = sorted(
            (r for r in case_rows if r["value"] is not None and r["dx_m"]),
            key=lambda r: -r["dx_m"],
        )
        extrapolation = richardson(
            [r["dx_m"] for r in usable],
            [r["value"] for r in usable],
            assumed_order,
            positive=quantity.positive,
        )
        reference = next((r["reference"] for r in case_rows if r["reference"]), None)
        if reference is not None:
            truth, against = reference["value"], "reference"
        else:
            truth, against = extrapolation.value, "extrapolated"
        runs = []
        for r in usable:
            error = (r["value"] - truth) / truth if truth else None
            runs.append({**r, "error": error})
        cost = cost_model([r["dx_m"] for r in usable], [r["wall_time_s"] for r in usable])
        result[case] = {
            "extrapolation": extrapolation,
            "reference": reference,
            "against": against,
            "runs": runs,
            "failed": [r for r in case_rows if r["status"] != "completed" or r["value"] is None],
            "target": _target(usable, extrapolation, cost, target),
        }
    return result


def _target(
    usable: Sequence[dict[str, Any]],
    extrapolation: Extrapolation,
    cost: CostModel | None,
    target: float,
) -> dict[str, Any]:
    """The change between the two finest spacings, and the spacing where the change of one
    more refinement (by their ratio) would be below ``target``, with its wall time."""
    answer: dict[str, Any] = {"limit": target, "change": None, "met": None, "dx_m": None}
    if len(usable) < 2:
        answer["note"] = "needs two resolutions"
        return answer
    coarser, finest = usable[-2], usable[-1]
    change = (finest["value"] - coarser["value"]) / finest["value"]
    ratio = coarser["dx_m"] / finest["dx_m"]
    answer.update(change=change, ratio=ratio, met=abs(change) < target)
    if answer["met"]:
        answer.update(dx_m=finest["dx_m"], note="met at the finest spacing run")
    else:
        needed = spacing_for_change(
            extrapolation, finest["dx_m"], finest["value"], ratio, limit=target
        )
        how = "observed" if extrapolation.observed else "assumed"
        answer["dx_m"] = needed
        answer["note"] = (
            "no usable extrapolation to estimate it from"
            if needed is None
            else f"by the extrapolation ({how} order {extrapolation.order:.2g})"
        )
    if answer["dx_m"] is not None and cost is not None:
        answer["wall_time_s"] = cost.wall_time(answer["dx_m"])
        answer["cost"] = cost.note
    return answer


def record(
    analysis: dict[str, dict[str, Any]],
    quantity: Quantity,
    context: dict[str, Any],
) -> dict[str, Any]:
    """study.json: the analysis in plain JSON, with what produced it."""
    cases = {}
    for case, item in analysis.items():
        cases[case] = {
            **{k: v for k, v in item.items() if k != "extrapolation"},
            "extrapolation": asdict(item["extrapolation"]),
        }
    return {"quantity": quantity.text, "label": quantity.label, **context, "cases": cases}


def machine_context(command: str) -> dict[str, Any]:
    """Where and when: the command, the date, the machine and the commit."""
    info = describe()
    return {
        "command": command,
        "date": time.strftime("%Y-%m-%d %H:%M UTC", time.gmtime()),
        "machine": {k: info[k] for k in ("cpu", "logical_cpus", "cores", "python", "numba")},
        "commit": info["commit"],
    }


def _fmt(value: float | None, spec: str) -> str:
    return "-" if value is None else format(value, spec)


def page_text(data: dict[str, Any]) -> str:
    """STUDY.md from study.json's data."""
    machine = data["machine"]
    lines = [
        f"# Resolution study: {data['label']}",
        "",
        f"Written by `{data['command']}` on {data['date']}, commit {data['commit']}, "
        f"{machine['cpu']} ({machine['logical_cpus']} logical CPUs), Python "
        f"{machine['python']}, numba {machine['numba']}. Quantity `{data['quantity']}`; "
        f"target: a change below {data['target']:.0%} from one refinement to the next.",
        "",
        "| case | dx (m) | particles | steps | wall time (s) | particle-steps/s | value | "
        "error | against |",
        "|---|---|---|---|---|---|---|---|---|",
    ]
    for case, item in data["cases"].items():
        against = (
            "reference"
            if item["against"] == "reference"
            else "**extrapolated value** (no reference)"
        )
        for r in item["runs"]:
            lines.append(
                f"| {case} | {r['dx_m']:g} | {_fmt(r['particles'], ',')} | "
                f"{_fmt(r['steps'], ',')} | {_fmt(r['wall_time_s'], '.1f')} | "
                f"{_fmt(r['particle_steps_per_s'], ',.0f')} | {r['value']:.5g} | "
                f"{_fmt(r['error'], '+.2%')} | {against} |"
            )
        for r in item["failed"]:
            why = r["status"] if r["status"] != "completed" else "completed, quantity missing"
            lines.append(
                f"| {case} | {_fmt(r['dx_m'], 'g')} | - | - | - | - | - | - | {why} "
                f"{r['message']} |"
            )
    lines += [
        "",
        "particle-steps/s = particles x steps / wall time. Error = (value - truth) / truth, "
        "truth the case's `[reference]` for this quantity where it cites one, else the "
        "extrapolated value.",
        "",
        "## Per case",
        "",
    ]
    for case, item in data["cases"].items():
        lines += _case_lines(case, item)
    lines += ["", f"![error against wall time]({PLOT})", ""]
    return "\n".join(lines)


def _case_lines(case: str, item: dict[str, Any]) -> list[str]:
    e = item["extrapolation"]
    reference = item["reference"]
    lines = [f"### {case}", ""]
    if e["value"] is None:
        lines.append(f"- Richardson extrapolation: none ({e['note']})")
    else:
        order = "observed" if e["observed"] else "**assumed**"
        lines.append(
            f"- Richardson extrapolation (dx -> 0): {e['value']:.5g}, {order} order "
            f"{e['order']:.2f} ({e['note']}; observed orders are trusted in "
            "[{:g}, {:g}])".format(*ORDER_RANGE)
        )
    if reference is not None:
        measures = f", {reference['measures']}" if reference.get("measures") else ""
        lines.append(f"- reference: {reference['value']:.5g}{measures} ({reference['source']})")
        if e["value"] is not None:
            error = (e["value"] - reference["value"]) / reference["value"]
            lines.append(
                f"- the extrapolated value against the reference: {error:+.2%} (what no finer "
                "spacing removes: the model's own error, or the reference's)"
            )
    else:
        lines.append(
            "- reference: none cited for this quantity; errors are against the extrapolation"
        )
    t = item["target"]
    if t["change"] is None:
        lines.append(f"- change below {t['limit']:.0%}: {t.get('note', '')}")
    else:
        verdict = "met" if t["met"] else "**not met**"
        lines.append(
            f"- change between the two finest spacings (ratio {t['ratio']:.3g}): "
            f"{t['change']:+.2%}: below {t['limit']:.0%} {verdict}"
        )
        if not t["met"]:
            if t["dx_m"] is None:
                lines.append(f"  needed spacing: {t['note']}")
            else:
                cost = ""
                if t.get("wall_time_s") is not None:
                    cost = f"; about {t['wall_time_s']:,.0f} s of wall time here ({t['cost']})"
                lines.append(f"  needed spacing: dx = {t['dx_m']:.3g} m {t['note']}{cost}")
    lines.append("")
    return lines


def plot(data: dict[str, Any], path: Path) -> Path:
    """|error| against wall time per case, points labelled by dx."""
    from matplotlib.figure import Figure

    figure = Figure(figsize=(6.5, 4.5), layout="constrained")
    ax = figure.subplots()
    cases = {case: (item["runs"], item["against"]) for case, item in data["cases"].items()}
    draw_error_against_wall_time(ax, cases, f"|error| of {data['quantity']} (%)")
    ax.title.set_fontsize(10)
    figure.savefig(path, dpi=110)
    return path


def draw_error_against_wall_time(
    ax: Any, cases: dict[str, tuple[Sequence[dict[str, Any]], str]], ylabel: str
) -> None:
    """|error| against wall time on log axes, a line per case (its rows, what the error is
    against), each point labelled by its dx."""
    for case, (rows, against) in cases.items():
        points = [
            (r["wall_time_s"], abs(r["error"]), r["dx_m"])
            for r in rows
            if r["error"] is not None and r["wall_time_s"] and r["error"] != 0.0
        ]
        if not points:
            continue
        wall, error, _ = zip(*points, strict=True)
        ax.plot(wall, [100 * e for e in error], "o-", label=f"{case} (vs {against})")
        for w, e, d in points:
            ax.annotate(f"{d:g}", (w, 100 * e), textcoords="offset points", xytext=(4, 4), size=7)
    ax.set_xscale("log")
    ax.set_yscale("log")
    ax.set_xlabel("wall time (s)")
    ax.set_ylabel(ylabel)
    ax.set_title("error against wall time (points labelled by dx in m)")
    ax.grid(alpha=0.3, which="both")
    if ax.lines:
        ax.legend(fontsize=8)


def write_study(
    table: Sequence[dict[str, Any]],
    out_dir: Path,
    quantity: Quantity,
    target: float,
    command: str,
    assumed_order: float = 1.0,
) -> dict[str, Any]:
    """Analyse the batch table and write STUDY.md, study.json and the plot into out_dir."""
    out_dir = Path(out_dir)
    analysis = analyse(run_rows(table, quantity, out_dir), quantity, target, assumed_order)
    context = {**machine_context(command), "target": target, "assumed_order": assumed_order}
    data = json.loads(json.dumps(record(analysis, quantity, context), default=_plain))
    atomic_write_text(out_dir / RECORD, json.dumps(data, indent=2) + "\n")
    plot(data, out_dir / PLOT)
    atomic_write_text(out_dir / PAGE, page_text(data))
    return data


def _plain(value: Any) -> Any:
    if isinstance(value, float) and not math.isfinite(value):
        return None
    raise TypeError(f"cannot write {type(value).__name__}")


def parse_target(text: str) -> float:
    """--target: '5%' or '0.05'."""
    text = text.strip()
    value = float(text[:-1]) / 100.0 if text.endswith("%") else float(text)
    if not 0.0 < value < 1.0:
        raise ValueError(f"{text!r}: a target between 0 and 100 %, e.g. 5%")
    return value
