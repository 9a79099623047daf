"""The batch table: one row per job from its summary, written as batch.csv and batch.md and read
back.
"""

from __future__ import annotations

import csv
from collections.abc import Sequence
from pathlib import Path
from typing import Any

from sphflume.batch.planning import Job, Outcome

#: Columns of ``batch.csv``, in order (the Markdown table shows them formatted).
COLUMNS = (
    "case",
    "folder",
    "swept",
    "dx_m",
    "particles",
    "steps",
    "wall_time_s",
    "q_star",
    "reference",
    "relative_error",
    "eurotop_2018_q_star",
    "status",
    "message",
)


_NUMERIC = {"dx_m", "wall_time_s", "q_star", "reference", "relative_error", "eurotop_2018_q_star"}


_INTEGER = {"particles", "steps"}


def rows(jobs: Sequence[Job], outcomes: Sequence[Outcome]) -> list[dict[str, Any]]:
    """One table row per job: the COLUMNS, numbers as numbers, None where there is none."""
    table = []
    for job, outcome in zip(jobs, outcomes, strict=True):
        summary = outcome.summary or {}
        overtopping = summary.get("overtopping") or {}
        particles = summary.get("particles")
        reference = overtopping.get("reference") or {}
        table.append(
            {
                "case": job.name,
                "folder": job.label,
                "swept": " ".join(f"{key}={value}" for key, value in job.swept),
                "dx_m": summary.get("particle_spacing_m"),
                "particles": particles.get("total") if isinstance(particles, dict) else particles,
                "steps": summary.get("steps"),
                "wall_time_s": summary.get("wall_time_s"),
                "q_star": overtopping.get("q_star"),
                "reference": reference.get("value"),
                "relative_error": overtopping.get("relative_error"),
                "eurotop_2018_q_star": overtopping.get("eurotop_2018_q_star"),
                "status": outcome.status,
                "message": outcome.message,
            }
        )
    return table


def write_tables(table: Sequence[dict[str, Any]], out_root: str | Path) -> tuple[Path, Path]:
    """Write ``batch.csv`` (every column, plain numbers) and ``batch.md`` into out_root."""
    out_root = Path(out_root)
    out_root.mkdir(parents=True, exist_ok=True)
    csv_path, md_path = out_root / "batch.csv", out_root / "batch.md"
    with csv_path.open("w", newline="", encoding="utf-8") as stream:
        writer = csv.DictWriter(stream, fieldnames=COLUMNS)
        writer.writeheader()
        for row in table:
            writer.writerow({key: "" if row[key] is None else row[key] for key in COLUMNS})
    md_path.write_text(markdown_table(table) + "\n", encoding="utf-8")
    return csv_path, md_path


def read_table(path: str | Path) -> list[dict[str, Any]]:
    """Read ``batch.csv`` back: numbers as float/int, empty cells as None."""
    with Path(path).open(newline="", encoding="utf-8") as stream:
        return [
            {key: _parse_cell(key, value) for key, value in row.items()}
            for row in csv.DictReader(stream)
        ]


def _parse_cell(key: str, value: str) -> Any:
    if value == "" and (key in _NUMERIC or key in _INTEGER):
        return None
    if key in _NUMERIC:
        return float(value)
    if key in _INTEGER:
        return int(value)
    return value


MARKDOWN_HEADERS = (
    ("case", "case"),
    ("dx_m", "dx (m)"),
    ("particles", "particles"),
    ("steps", "steps"),
    ("wall_time_s", "wall time (s)"),
    ("q_star", "Q*"),
    ("reference", "reference Q*"),
    ("relative_error", "error"),
    ("eurotop_2018_q_star", "EurOtop 2018 Q*"),
    ("status", "status"),
)


def format_cell(key: str, value: Any) -> str:
    """A value as the tables show it."""
    if value is None or value == "":
        return "-"
    if key == "relative_error":
        return f"{value:+.1%}"
    if key in ("q_star", "reference", "eurotop_2018_q_star"):
        return f"{value:.3g}"
    if key == "wall_time_s":
        return f"{value:.1f}"
    if key == "dx_m":
        return f"{value:g}"
    if key in _INTEGER:
        return f"{value:,}"
    return str(value).replace("|", "\\|").replace("\n", " ")


def markdown_table(table: Sequence[dict[str, Any]]) -> str:
    """The rows as a GitHub Markdown table; a failed case's message follows its status."""
    lines = [
        "| " + " | ".join(title for _, title in MARKDOWN_HEADERS) + " |",
        "|" + "---|" * len(MARKDOWN_HEADERS),
    ]
    for row in table:
        cells = [format_cell(key, row[key]) for key, _ in MARKDOWN_HEADERS]
        if row.get("swept"):
            cells[0] += f" ({format_cell('swept', _short_swept(row['swept']))})"
        if row["status"] not in ("completed",) and row.get("message"):
            cells[-1] += ": " + format_cell("message", row["message"])
        lines.append("| " + " | ".join(cells) + " |")
    return "\n".join(lines)


def _short_swept(swept: str) -> str:
    """``numerics.particle_spacing=0.05 numerics.cfl=0.2`` as ``particle_spacing=0.05, cfl=0.2``."""
    return ", ".join(
        item.split("=", 1)[0].rsplit(".", 1)[-1] + "=" + item.split("=", 1)[1]
        for item in swept.split(" ")
        if "=" in item
    )
