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

The run folders are not in git; each completed run's summary.json and the study's records are
kept in ``cases/saville/results/`` (``--results``), which is (the CSV series stay in the run
folders; those of the runs before are in git history at 4d30596). On a fresh
checkout the study puts them back into the batch folder first, so it runs only what is missing,
and ``--collect`` rebuilds the page from them.
"""

from __future__ import annotations

import argparse
import json
import shlex
import subprocess
import sys
import time
from collections.abc import Sequence
from pathlib import Path
from typing import Any

from sphflume import batch
from sphflume.analysis.reanalysis import reanalyse
from sphflume.output.atomic import atomic_write_bytes, atomic_write_text
from sphflume.probes.overtopping import EVENTS_CONVENTION, WINDOW_CONVENTION
from sphflume.studies.pages import REPOSITORY
from sphflume.studies.pages.bench import machine  # (the same machine description as the benchmark)
from sphflume.studies.pages.saville_convergence_page import (
    _fmt,
    analyse,
    page_text,
    plot_errors,
    plot_path,
)

ROOT = REPOSITORY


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


# What the study writes into the checkout: kept results waiting to be committed are not
# changes to the code that produced them.
STUDY_OUTPUTS = tuple(
    str(path.relative_to(ROOT)) for path in (DEFAULT_RESULTS, DEFAULT_PAGE, plot_path(DEFAULT_PAGE))
)


STUDY_FILE = "study.json"


# What the page needs of a completed run, kept in git (the run folders, with their snapshots,
# checkpoints and CSV series, are not): the summary (reanalysed, where its wave count was of an
# older convention, before it is kept).
KEPT_FILES = ("summary.json",)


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
    """Copy each completed run's summary, and the study's records, from the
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
        help="where completed runs' summaries are kept (in git)",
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
