"""What the scripts of a validation page share: run the named runs a few at a time (each in
its own `sphflume run`), then write the page from their folders; `--collect` only writes it."""

from __future__ import annotations

import argparse
from collections.abc import Callable, Iterable
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path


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
        with ThreadPoolExecutor(max_workers=args.jobs) as pool:
            for line in pool.map(lambda name: run(name, args.threads), list(names)):
                print(line, flush=True)
    page_path.parent.mkdir(parents=True, exist_ok=True)
    page_path.write_text(page(), encoding="utf-8")
    print(f"wrote {page_path.relative_to(root)}")


def array_gauge_name(x: float) -> str:
    """The name of an array gauge at x (the schema allows letters, digits, _ and -)."""
    return f"array_{x:g}".replace(".", "_")


def gauges_override(gauges: list[tuple[str, float]]) -> str:
    """``gauges=[...]`` for ``--set``: the named gauges at their x."""
    return "gauges=[" + ", ".join(f'{{name="{name}", x={x}}}' for name, x in gauges) + "]"


def page_header(title: str, script: str, page_path: Path, root: Path, doc: str) -> list[str]:
    """A page's title and its first paragraph: the command, the commit and CPU that wrote it,
    and the script's description (its docstring's second paragraph)."""
    from bench import machine

    info = machine((str(page_path.relative_to(root)),))
    return [
        f"# {title}",
        "",
        f"Written by `python scripts/{script} --collect` at commit {info['commit']} on "
        f"{info['cpu']}. " + " ".join(doc.split("\n\n")[1].split()),
        "",
    ]


def run_recorded(
    command: list[str], out: Path, log: Path, root: Path, keep_record: bool = False
) -> int:
    """Run ``python -m sphflume run ...`` into ``out``, its output into ``log``, after writing
    ``out/script_run.json`` (the commit and command the page shows beside the run). With
    ``keep_record`` (a resumed run) the record it started with stays, and gains the commit
    and command of each resumption."""
    import json
    import subprocess

    from bench import machine

    out.mkdir(parents=True, exist_ok=True)
    path = out / "script_run.json"
    now = {"commit": machine()["commit"], "command": " ".join(command[2:])}
    if keep_record and path.exists():
        record = json.loads(path.read_text(encoding="utf-8"))
        record.setdefault("resumed", []).append(now)
    else:
        record = now
    path.write_text(json.dumps(record, indent=1), encoding="utf-8")
    with log.open("w") as stream:
        return subprocess.call(command, cwd=root, stdout=stream, stderr=stream)
