"""The Python API: everything the CLI does, as calls that return results.

>>> import sphflume
>>> result = sphflume.run("cases/dam_break.toml", "runs/dam_break", overrides=["run.duration=0.05"])
>>> result.summary["status"], result.particles.x.shape
"""

from __future__ import annotations

from collections.abc import Callable, Iterable
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from sphflume.build.setup import Setup, build_setup
from sphflume.case.io import read_case
from sphflume.case.schema import Case
from sphflume.simulation.loop import run_setup
from sphflume.sph.state import Particles


@dataclass(frozen=True)
class RunResult:
    """A finished run: its summary (as in summary.json), final particles and output folder."""

    summary: dict[str, Any]
    particles: Particles
    ids: Any
    out_dir: Path
    exit_code: int


def load_case(path: str | Path, overrides: Iterable[str] = ()) -> Case:
    """Read and validate a case file; ``overrides`` are ``"dotted.key=value"`` strings."""
    return read_case(path, overrides)


def setup(case: Case | str | Path, overrides: Iterable[str] = ()) -> Setup:
    """Build a case (validated object or file path) into particles and derived numbers."""
    if isinstance(case, Case):
        return build_setup(case)
    return build_setup(load_case(case, overrides), str(case))


def run(
    case: Case | str | Path,
    out_dir: str | Path,
    *,
    overrides: Iterable[str] = (),
    threads: int | None = None,
    overwrite: bool = False,
    resume: bool = False,
    progress: bool = False,
    on_progress: Callable[[float, float, str], None] | None = None,
) -> RunResult:
    """Run a case to its duration, writing outputs into ``out_dir``; returns the results.

    ``resume=True`` continues the run whose checkpoint is in ``out_dir`` (see
    :func:`sphflume.simulation.loop.run_setup`); ``overwrite=True`` replaces an earlier run there.
    """
    from rich.console import Console

    built = setup(case, overrides)
    console = Console(stderr=True) if progress else None
    summary = run_setup(
        built,
        out_dir,
        threads=threads,
        console=console,
        overwrite=overwrite,
        resume=resume,
        on_progress=on_progress,
    )
    model = summary.model
    return RunResult(summary.data, model.particles, model.ids, summary.out_dir, summary.exit_code)
