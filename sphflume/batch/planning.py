"""A batch's plan: the jobs of many cases, or of one case over a sweep of values, each with its
output folder and what to do with an earlier run there.
"""

from __future__ import annotations

import itertools
import json
import re
from collections.abc import Iterable, Sequence
from dataclasses import dataclass, field, replace
from pathlib import Path
from typing import Any

from sphflume.case.io import CaseError, Problem, case_to_dict, parse_override, read_case
from sphflume.output.summary import to_jsonable
from sphflume.simulation.checkpoint import CHECKPOINT, changed_keys, incompatible_keys
from sphflume.simulation.loop import holds_run


class PlanError(Exception):
    """A batch that cannot start as asked (e.g. a folder holds a run of another case)."""


@dataclass(frozen=True)
class Job:
    """One case of a batch: what to run, where, and what to do with the folder.

    ``action`` is ``"run"`` (a new folder), ``"rerun"`` (start over: replace a failed or, with
    overwrite, any earlier run), ``"unfinished"`` (the folder holds a run that did not finish)
    or ``"skip"`` (the folder holds a completed run of the same case).
    """

    index: int
    case_path: str
    overrides: tuple[str, ...]
    swept: tuple[tuple[str, str], ...]
    name: str
    folder: str
    action: str = "run"
    threads: int | None = None

    @property
    def label(self) -> str:
        return Path(self.folder).name


@dataclass
class Outcome:
    """What became of a job: its status, a message, and the run's summary (None if none)."""

    status: str
    message: str = ""
    summary: dict[str, Any] | None = None
    skipped: bool = False
    detail: str = field(default="", repr=False)


def parse_sweep(text: str, source: str = "--sweep") -> tuple[str, list[str]]:
    """Split ``KEY=V1,V2,...`` into the key and the raw values (commas inside brackets, braces
    or quotes do not split, so ``flume.water_extent=[0,1],[0,2]`` is two values)."""
    key, _ = parse_override(source, text)  # the same KEY=VALUE message as --set
    raw = text.partition("=")[2]
    values = [value.strip() for value in _split_top_level(raw)]
    if not values or any(not value for value in values):
        allowed = (
            "a sweep lists values separated by commas, e.g. numerics.particle_spacing=0.1,0.05"
        )
        raise CaseError(source, [Problem(key, raw.strip(), allowed)])
    return key, values


def _split_top_level(text: str) -> list[str]:
    parts, depth, quote, start = [], 0, "", 0
    for position, char in enumerate(text):
        if quote:
            quote = "" if char == quote else quote
        elif char in "\"'":
            quote = char
        elif char in "[{":
            depth += 1
        elif char in "]}":
            depth -= 1
        elif char == "," and depth == 0:
            parts.append(text[start:position])
            start = position + 1
    parts.append(text[start:])
    return parts


def plan(
    case_paths: Sequence[str | Path],
    out_root: str | Path,
    *,
    overrides: Sequence[str] = (),
    sweeps: Sequence[str] = (),
    overwrite: bool = False,
) -> list[Job]:
    """Validate every case of the batch and decide what each output folder needs.

    Every case path is combined with every combination of the sweeps' values (their Cartesian
    product); ``overrides`` apply to all. Raises :class:`CaseError` for a bad ``--sweep`` and
    ``ExceptionGroup`` of :class:`CaseError` for invalid cases (all of them, not just the
    first), :class:`PlanError` for a folder that holds a run of a different case.
    """
    parsed = [parse_sweep(text) for text in sweeps]
    combinations = list(itertools.product(*[[(key, v) for v in values] for key, values in parsed]))
    out_root = Path(out_root).resolve()
    jobs, errors, used = [], [], set()
    for case_path in case_paths:
        for swept in combinations:
            job_overrides = (*overrides, *(f"{key}={value}" for key, value in swept))
            try:
                case = read_case(case_path, job_overrides)
            except CaseError as error:
                errors.append(error)
                continue
            label = _unique(_folder_label(case.case.name, swept), used)
            folder = out_root / label
            action = _folder_action(folder, case, overwrite)
            job = Job(
                len(jobs),
                str(Path(case_path).resolve()),
                job_overrides,
                tuple(swept),
                case.case.name,
                str(folder),
                action,
            )
            jobs.append(job)
    if errors:
        raise ExceptionGroup("invalid cases in the batch", errors)
    return jobs


def _folder_label(name: str, swept: Iterable[tuple[str, str]]) -> str:
    """A readable folder name: the case name and the swept values, e.g.
    ``saville_config1_particle_spacing-0.075``."""
    text = name + "".join(f"_{key.rsplit('.', 1)[-1]}-{value}" for key, value in swept)
    return re.sub(r"[^A-Za-z0-9._-]+", "_", text).strip("._") or "case"


def _unique(label: str, used: set[str]) -> str:
    candidate, number = label, 2
    while candidate in used:
        candidate, number = f"{label}_{number}", number + 1
    used.add(candidate)
    return candidate


def read_summary(folder: str | Path) -> dict[str, Any] | None:
    """The folder's summary.json, None when it has none (yet) or it cannot be read."""
    try:
        return json.loads((Path(folder) / "summary.json").read_text(encoding="utf-8"))
    except (OSError, ValueError):
        return None


def _folder_action(folder: Path, case: Any, overwrite: bool) -> str:
    """What to do with a folder that may hold an earlier run of ``case``.

    Keys a resume may change (checkpoint.RESUMABLE_CHANGES) do not make it a different case: a
    completed run given a longer duration is extended, and a run the stability monitor stopped
    continues from its last good checkpoint once its stability or CFL settings change.
    """

    if not holds_run(folder):
        return "run"
    if overwrite:
        return "rerun"
    summary = read_summary(folder)
    if summary is None:
        return "unfinished"
    inputs = json.loads(json.dumps(to_jsonable(case_to_dict(case))))
    saved = summary.get("inputs") or {}
    differing = incompatible_keys(saved, inputs)
    if differing:
        raise PlanError(
            f"{folder} holds a run of a different case (its summary.json inputs differ in "
            f"{', '.join(differing)}); choose another --out or add --overwrite"
        )
    status = summary.get("status")
    if status == "completed":
        longer = inputs["run"]["duration"] > saved.get("run", {}).get("duration", float("inf"))
        return "unfinished" if longer else "skip"
    if status == "interrupted":
        return "unfinished"
    cured = any(k.startswith(("stability.", "numerics.cfl")) for k in changed_keys(saved, inputs))
    if status == "unstable" and cured and (folder / CHECKPOINT).exists():
        return "unfinished"
    return "rerun"  # failed, or unstable with the same settings: start over


def with_threads(jobs: Sequence[Job], threads: int | None) -> list[Job]:
    """The jobs with their threads per run set."""
    return [replace(job, threads=threads) for job in jobs]
