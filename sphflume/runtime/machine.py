"""What a figure was measured on: the CPU, the commit and the library versions, written beside
every benchmark, validation page and study."""

from __future__ import annotations

import os
import platform
import subprocess
from pathlib import Path

PACKAGE_ROOT = Path(__file__).resolve().parents[1]


def describe(outputs: tuple[str, ...] = (), root: Path = PACKAGE_ROOT) -> dict:
    """CPU, commit and library versions; ``outputs`` are paths (relative to ``root``) a script
    writes itself (its results), which do not count as uncommitted changes to the code that
    produced them."""
    model = platform.processor() or "unknown CPU"
    physical = None
    try:
        for line in Path("/proc/cpuinfo").read_text().splitlines():
            key, _, value = line.partition(":")
            if key.strip() == "model name":
                model = value.strip()
            elif key.strip() == "cpu cores" and physical is None:
                physical = int(value)
    except OSError:
        pass
    import numba

    return {
        "cpu": model,
        "logical_cpus": os.cpu_count(),
        "cores": physical,
        "commit": _commit(outputs, root),
        "python": platform.python_version(),
        "numba": numba.__version__,
    }


def _commit(outputs: tuple[str, ...], root: Path) -> str:
    try:
        commit = subprocess.run(
            ["git", "rev-parse", "--short", "HEAD"],
            cwd=root,
            capture_output=True,
            text=True,
            check=True,
        ).stdout.strip()
        dirty = subprocess.run(
            ["git", "status", "--porcelain", "--untracked-files=no", "--", "."]
            + [f":(exclude){path}" for path in outputs],
            cwd=root,
            capture_output=True,
            text=True,
        ).stdout.strip()
    except (OSError, subprocess.CalledProcessError):
        return "unknown"
    return commit + (" (with uncommitted changes)" if dirty else "")
