"""What of a run a page keeps in git: its summary and record, the numbers the page prints
(``figures.json``), and only the series it plots, decimated and rounded; figures saved small.

A page writer reduces a finished run folder to what it keeps with :func:`keep_reduced`, and
writes its page from the kept folder alone, so that every page regenerates from what is in the
tree (``tests/docs/test_records.py``); the full series stay in the run folder, and
history keeps those committed before.
"""

from __future__ import annotations

import json
from collections.abc import Iterable, Mapping
from pathlib import Path

import numpy as np

FIGURES = "figures.json"
# what a page says whose runs were never kept (its writer reads the run folders in runs/)
NOT_KEPT = (
    "The runs of this page are not kept in git (their folders were in `runs/`): it can be "
    "written again only by running them again with the solver, not from kept records."
)
# significant digits of a reduced series' values (the plotted curves; printed numbers are
# computed from the full series when the run is kept, into FIGURES)
DIGITS = 4


def keep_reduced(
    out: Path,
    target: Path,
    files: Iterable[str] = ("summary.json", "script_run.json"),
    figures: Mapping | None = None,
    series: Mapping[str, tuple[Iterable[str], int]] | None = None,
) -> None:
    """Keep a finished run folder ``out`` in ``target``: copy its ``files`` (those that
    exist), write ``figures`` (the numbers the page prints, computed from the full series)
    into ``target/figures.json`` and, for each ``name: (columns, every)`` of ``series``, the
    columns of ``out/name`` that the page plots, every ``every``-th row (and the last),
    rounded to :data:`DIGITS` significant digits. Each file is written atomically."""
    keep_files(out, target, files)
    if figures is not None:
        write_figures(target, figures)
    for name, (columns, every) in (series or {}).items():
        if (out / name).exists():
            reduce_series(out / name, target / name, columns, every)


def keep_files(out: Path, target: Path, names: Iterable[str]) -> None:
    """Copy the files ``names`` of a finished run folder ``out`` that exist into ``target``
    (in git: run folders do not outlive a session), each atomically."""
    import shutil

    target.mkdir(parents=True, exist_ok=True)
    for name in names:
        if (out / name).exists():
            shutil.copyfile(out / name, target / f".{name}.tmp")
            (target / f".{name}.tmp").replace(target / name)


def write_figures(target: Path, figures: Mapping, name: str = FIGURES) -> None:
    """``figures`` as ``target/figures.json`` (or ``name``: a page's figures of a run that
    another page keeps), atomically."""
    target.mkdir(parents=True, exist_ok=True)
    temporary = target / f".{name}.tmp"
    temporary.write_text(
        json.dumps(figures, separators=(",", ":"), sort_keys=True) + "\n", encoding="utf-8"
    )
    temporary.replace(target / name)


def read_figures(folder: Path, name: str = FIGURES) -> dict | None:
    """A kept run's ``figures.json`` (or ``name``); None where it has none (a run folder,
    not reduced)."""
    path = folder / name
    return json.loads(path.read_text(encoding="utf-8")) if path.exists() else None


def reduce_series(source: Path, target: Path, columns: Iterable[str], every: int) -> None:
    """The ``columns`` of the CSV ``source`` (with a header), every ``every``-th row and the
    last, rounded to :data:`DIGITS` significant digits, into ``target`` (atomically)."""
    columns = list(columns)
    with source.open(encoding="utf-8") as stream:
        header = stream.readline().strip().split(",")
    index = [header.index(name) for name in columns]
    data = np.loadtxt(source, delimiter=",", skiprows=1, ndmin=2)[:, index]
    rows = list(range(0, data.shape[0], every))
    if data.shape[0] and rows[-1] != data.shape[0] - 1:
        rows.append(data.shape[0] - 1)
    lines = [",".join(columns)]
    lines += [",".join(_rounded(value) for value in data[row]) for row in rows]
    target.parent.mkdir(parents=True, exist_ok=True)
    temporary = target.with_name(f".{target.name}.tmp")
    temporary.write_text("\n".join(lines) + "\n", encoding="utf-8")
    temporary.replace(target)


def _rounded(value: float) -> str:
    return f"{value:.{DIGITS}g}"


def save_figure(fig, path: Path, dpi: int = 120) -> None:
    """Save a matplotlib figure as a small PNG (128 colours, optimised; no visible loss on
    these line plots and snapshots), atomically."""
    temporary = path.with_name(f".{path.name}.tmp.png")
    fig.savefig(temporary, dpi=dpi)
    quantize_png(temporary)
    temporary.replace(path)


def quantize_png(path: Path, colors: int = 128) -> None:
    """Re-encode the PNG ``path`` in place with ``colors`` colours, optimised. The palette is
    chosen for coverage (each colour's pixels within about 20 of 255 of the original in every
    channel on these figures), not by median cut, which merges a plot's rarer line colours."""
    from PIL import Image

    with Image.open(path) as image:
        small = image.convert("RGB").quantize(colors=colors, method=Image.Quantize.MAXCOVERAGE)
    small.save(path, optimize=True)
