"""What the scripts of a validation page share: run the named runs a few at a time (each in
its own `sphflume run`), then write the page from their folders; `--collect` only writes it."""

from __future__ import annotations

import argparse
import subprocess
import threading
from collections.abc import Callable, Iterable
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path

from sphflume.batch import pass_stop_on, stopping_signals
from sphflume.simulation.checkpoint import CHECKPOINT
from sphflume.studies.pages.bench import machine
from sphflume.studies.records import keep_files as keep_files  # re-exported: writers use it
from sphflume.studies.records import keep_reduced

# the runs going now, and whether a signal stopped the script (then no run starts)
_RUNNING: set[subprocess.Popen] = set()
_STOPPED = threading.Event()
_LOCK = threading.Lock()


def run_then_write(
    description: str,
    names: Iterable | Callable[[argparse.Namespace], Iterable],
    run: Callable[[object, int], str],
    page_path: Path,
    page: Callable[[], str],
    root: Path,
    add_arguments: Callable[[argparse.ArgumentParser], None] | None = None,
) -> None:
    """``names`` may be read from the parsed arguments (a script's own, from
    ``add_arguments``)."""
    parser = argparse.ArgumentParser(description=description)
    parser.add_argument("--threads", type=int, default=1)
    parser.add_argument("--jobs", type=int, default=2)
    parser.add_argument("--collect", action="store_true")
    if add_arguments is not None:
        add_arguments(parser)
    args = parser.parse_args()
    if callable(names):
        names = names(args)
    if not args.collect:
        run_all(lambda name: run(name, args.threads), list(names), args.jobs)
    page_path.parent.mkdir(parents=True, exist_ok=True)
    page_path.write_text(page(), encoding="utf-8")
    print(f"wrote {page_path.relative_to(root)}")
    if _STOPPED.is_set():
        raise SystemExit(130)


def run_all(run: Callable[[object], str], names: list, jobs: int) -> None:
    """``run`` each name, ``jobs`` at a time. SIGINT or SIGTERM to the script (also one started
    in the background, where SIGINT is ignored) stops it as it stops a batch: the running
    runs get SIGINT (each checkpoints and stops, to be resumed), no other run starts, and the
    page is written from what there is."""

    with stopping_signals() as stopped_by, ThreadPoolExecutor(max_workers=jobs) as pool:
        try:
            for line in pool.map(run, names):
                print(line, flush=True)
        except KeyboardInterrupt:
            with _LOCK:
                _STOPPED.set()
                running = [process.pid for process in _RUNNING]
            print("stopping: the running runs checkpoint and stop", flush=True)
            pass_stop_on(running, stopped_by)


def run_named_then_write(
    description: str,
    runs: Iterable[str],
    run: Callable[[object, int], str],
    page_path: Path,
    page: Callable[[], str],
    root: Path,
) -> None:
    """:func:`run_then_write` with ``--runs NAME,...`` choosing among ``runs`` (default: all)."""

    def add_runs(parser: argparse.ArgumentParser) -> None:
        parser.add_argument(
            "--runs", type=lambda text: text.split(","), default=list(runs), help="NAME,..."
        )

    run_then_write(description, lambda args: args.runs, run, page_path, page, root, add_runs)


def array_gauge_name(x: float) -> str:
    """The name of an array gauge at x (the schema allows letters, digits, _ and -)."""
    return f"array_{x:g}".replace(".", "_")


def gauges_override(gauges: list[tuple[str, float]]) -> str:
    """``gauges=[...]`` for ``--set``: the named gauges at their x."""
    return "gauges=[" + ", ".join(f'{{name="{name}", x={x}}}' for name, x in gauges) + "]"


def page_header(title: str, script: str, doc: str) -> list[str]:
    """A page's title and its first paragraph: the command, the commit and CPU that wrote it,
    and the script's description (its docstring's second paragraph)."""

    info = machine(RESULTS)  # another page being rewritten is no change to the code
    return [
        f"# {title}",
        "",
        f"Written by `python scripts/{script} --collect` at commit {info['commit']} on "
        f"{info['cpu']}. " + " ".join(doc.split("\n\n")[1].split()),
        "",
    ]


# what the scripts write themselves: changes there do not make a run's code uncommitted
RESULTS = (
    "docs",
    "cases/saville/VALIDATION.md",
    "cases/saville/VALIDATION_error_vs_wall_time.png",
    "cases/saville/long_results",
    "cases/saville/results",
    "README.md",
    "CHANGELOG.md",
)


def run_recorded(
    command: list[str], out: Path, log: Path, root: Path, keep_record: bool = False
) -> int:
    """Run ``python -m sphflume run ...`` into ``out``, its output into ``log``, after writing
    ``out/script_run.json`` (the commit, CPU and command the page shows beside the run). With
    ``keep_record`` (a resumed run) the record it started with stays, and gains the commit,
    CPU and command of each resumption; a resumption that ``sphflume run`` refused (exit
    :data:`REFUSED`: nothing ran) leaves the record as it was."""
    import json

    if _STOPPED.is_set():  # the script was stopped: no run starts
        return 130
    out.mkdir(parents=True, exist_ok=True)
    path = out / "script_run.json"
    info = machine(RESULTS)
    now = {"commit": info["commit"], "cpu": info["cpu"], "command": " ".join(command[2:])}
    before = path.read_text(encoding="utf-8") if keep_record and path.exists() else None
    if before is not None:
        record = json.loads(before)
        record.setdefault("resumed", []).append(now)
    else:
        record = now
    path.write_text(json.dumps(record, indent=1), encoding="utf-8")
    code = _run_logged(command, log, root)
    if code == REFUSED and before is not None:
        path.write_text(before, encoding="utf-8")
    return code


# `sphflume run`'s exit status for input it refuses (a case, or a checkpoint of another case)
REFUSED = 2


def _run_logged(command: list[str], log: Path, root: Path) -> int:
    with log.open("w") as stream:
        with _LOCK:
            if _STOPPED.is_set():
                return 130
            process = subprocess.Popen(command, cwd=root, stdout=stream, stderr=stream)
            _RUNNING.add(process)
        try:
            return process.wait()
        finally:
            with _LOCK:
                _RUNNING.discard(process)


def resumes(out: Path) -> bool:
    """Whether the run in ``out`` was interrupted (a stopped session, a signal) and goes on
    from its last checkpoint; its record keeps the commit it started at and gains the one it
    was resumed at (``sphflume run --resume`` refuses a checkpoint of another case)."""

    return (out / CHECKPOINT).exists() and not completed(out)


def run_facts(folder: Path) -> tuple[dict, dict]:
    """A kept run's summary, and what a page shows of its cost beside its results: particles,
    dx, wall and simulated time, threads, status, and the commit and CPU of its record."""
    import json

    summary = json.loads((folder / "summary.json").read_text(encoding="utf-8"))
    record = json.loads((folder / "script_run.json").read_text(encoding="utf-8"))
    return summary, {
        "particles": summary["particles"]["total"],
        "dx": summary["particle_spacing_m"],
        "wall_time_s": summary["wall_time_s"],
        "simulated_time_s": summary["simulated_time_s"],
        "threads": summary.get("threads"),
        "status": summary["status"],
        "commit": record["commit"],
        "cpu": record.get("cpu", "CPU not recorded"),
    }


def _summary(folder: Path) -> dict:
    """The summary of the run in ``folder``; empty where it holds none."""
    import json

    path = folder / "summary.json"
    return json.loads(path.read_text(encoding="utf-8")) if path.exists() else {}


def completed(folder: Path) -> bool:
    """Whether ``folder`` holds a run that reached its duration."""
    return _summary(folder).get("status") == "completed"


def run_and_keep(
    case: Path,
    name: str,
    overrides: Iterable[str],
    threads: int,
    folders: tuple[Path, Path],
    kept_files: Iterable[str],
    root: Path,
    keep_stopped: bool = False,
    figures: Callable[[Path], dict] | None = None,
) -> str:
    """Run ``case`` with ``overrides`` as ``name`` into ``folders[0] / name`` (recorded, see
    :func:`run_recorded`) and keep ``kept_files`` of it in ``folders[1] / name`` once it is
    complete (with ``keep_stopped`` also when it stopped early, unless a kept run reached
    further: what it measured then outlives runs/, its checkpoint does not); a run kept
    complete is not run again, an interrupted one goes on from its checkpoint
    (:func:`resumes`). ``figures``, where given, computes from the run folder the numbers
    the page prints that the kept files do not hold (from its full series), kept beside them
    in ``figures.json`` (:mod:`sphflume.studies.records`). Returns a line for the console."""
    import sys

    out_root, kept_root = folders
    out = out_root / name
    if completed(kept_root / name):
        return f"{name}: done earlier (kept in {kept_root.relative_to(root)})"
    resumed = resumes(out)
    command = [sys.executable, "-m", "sphflume", "run", str(case), "--out", str(out)]
    command += ["--threads", str(threads), "--resume" if resumed else "--overwrite"]
    for value in overrides:
        command += ["--set", value]
    log = out_root / f"{name}{'.resumed' if resumed else ''}.log"
    code = run_recorded(command, out, log, root, keep_record=resumed)
    if code == REFUSED:  # nothing ran: what out holds was kept (or not) when it ran
        return f"{name}: refused, {_last_error(log)} (see {log.relative_to(root)})"
    if completed(out):
        _keep(out, kept_root / name, kept_files, figures)
    elif keep_stopped and (out / "summary.json").exists():
        kept, stopped = reached(kept_root / name), reached(out)
        if stopped < kept:  # a shorter stop must not replace a longer one (the page shows it)
            return f"{name}: exit {code}, stopped at t = {stopped:g} s, not kept (kept: {kept:g} s)"
        _keep(out, kept_root / name, kept_files, figures)
    return f"{name}: exit {code}"


def _keep(
    out: Path, target: Path, files: Iterable[str], figures: Callable[[Path], dict] | None
) -> None:
    keep_reduced(out, target, files, None if figures is None else figures(out))


def reached(folder: Path) -> float:
    """How far the run in ``folder`` simulated (s); 0 where it holds none."""
    return float(_summary(folder).get("simulated_time_s", 0.0))


def _last_error(log: Path) -> str:
    errors = [line for line in log.read_text(encoding="utf-8").splitlines() if "error" in line]
    return errors[-1].strip() if errors else "no error in its log"


# the commit from which the density filters' sums leave the wall particles out: runs of a
# filter from before it have the water's swelling (docs/validation/water_swelling.md)
FLUID_ONLY_SINCE = "b5345ed"


def density_treatment(summary: dict, records: Iterable[Path], root: Path) -> str:
    """A run's density treatment as a page says it: the kind (the default was the Shepard
    filter until b5345ed, delta-SPH since) and, for a filter, which particles its sums took:
    a run's record may say (runs made from an edited tree), else its commit does."""
    import json

    numerics = summary["inputs"]["numerics"]
    found = [json.loads(r.read_text(encoding="utf-8")) for r in records if r.exists()]
    commit = found[0]["commit"] if found else ""
    given = numerics.get("density_treatment")
    if given is None:
        given = {"kind": "shepard" if commit and not _since(commit, root) else "delta_sph"}
    kind = given["kind"]
    if kind not in ("shepard", "mls"):
        return kind
    sums = next((r["filter_sums"] for r in found if "filter_sums" in r), None)
    if summary["inputs"].get("walls", {}).get("kind") == "repulsive":
        sums = "fluid"  # repulsive wall particles never entered the sums
    if sums is None:
        sums = "fluid" if commit and _since(commit, root) else "fluid and walls"
    return f"{kind}, sums over {sums}"


def _since(commit: str, root: Path) -> bool:
    import subprocess

    revision = commit.split()[0]
    after = subprocess.run(
        ["git", "merge-base", "--is-ancestor", FLUID_ONLY_SINCE, revision],
        cwd=root,
        capture_output=True,
    )
    return after.returncode == 0
