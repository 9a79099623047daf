"""How fast this machine runs sphflume, measured: for the wall-time estimate of `validate`.

Each completed run long enough to be representative adds its particle-steps per second to a
small record kept per machine (``~/.cache/sphflume/throughput.json``; the environment variable
``SPHFLUME_THROUGHPUT_FILE`` moves it). An estimate of a case's wall time is its particles
times its estimated steps over the median speed of the recorded runs with the same
integrator (one force evaluation per step for the leapfrog, two for the others) and thread
count, or, with ``validate --calibrate``, over the speed of a few steps of the case itself.
Every estimate says which of the two it came from.
"""

from __future__ import annotations

import json
import os
import statistics
import time
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from sphflume.output.atomic import atomic_write_text

FILE_ENVIRONMENT = "SPHFLUME_THROUGHPUT_FILE"


KEPT_RECORDS = 50


MIN_STEPS, MIN_WALL_S = 500, 5.0  # shorter runs measure start-up more than speed


@dataclass(frozen=True)
class Estimate:
    """A wall-time estimate and what it rests on."""

    seconds: float
    particle_steps_per_s: float
    basis: str

    def as_dict(self) -> dict[str, Any]:
        return {
            "seconds": self.seconds,
            "particle_steps_per_s": self.particle_steps_per_s,
            "basis": self.basis,
        }


def record_path() -> Path:
    if os.environ.get(FILE_ENVIRONMENT):
        return Path(os.environ[FILE_ENVIRONMENT])
    base = os.environ.get("XDG_CACHE_HOME") or Path.home() / ".cache"
    return Path(base) / "sphflume" / "throughput.json"


def read_records() -> list[dict[str, Any]]:
    try:
        records = json.loads(record_path().read_text(encoding="utf-8"))
    except (OSError, ValueError):
        return []
    return records if isinstance(records, list) else []


def record_run(summary: dict[str, Any], integrator: str) -> None:
    """Add a completed run's speed to the record (runs too short to measure it are left out;
    a record that cannot be written is skipped: it only feeds estimates)."""
    steps = summary.get("steps") or 0
    wall = summary.get("wall_time_s") or 0.0
    rate = summary.get("particle_steps_per_s")
    if summary.get("status") != "completed" or steps < MIN_STEPS or wall < MIN_WALL_S or not rate:
        return
    entry = {
        "date": time.strftime("%Y-%m-%d %H:%M"),
        "case": summary.get("case"),
        "particles": summary["particles"]["total"],
        "steps": steps,
        "threads": summary.get("threads"),
        "integrator": integrator,
        "particle_steps_per_s": rate,
    }
    records = [*read_records(), entry][-KEPT_RECORDS:]
    try:
        path = record_path()
        path.parent.mkdir(parents=True, exist_ok=True)
        atomic_write_text(path, json.dumps(records, indent=1) + "\n")
    except OSError:
        pass


def from_records(particles: int, steps: int, integrator: str, threads: int) -> Estimate | None:
    """The estimate from the recorded runs of this integrator (and thread count, where there
    are such runs); None when none is recorded."""
    same = [r for r in read_records() if r.get("integrator") == integrator]
    if not same:
        return None
    by_threads = [r for r in same if r.get("threads") == threads]
    chosen = by_threads or same
    rate = statistics.median(float(r["particle_steps_per_s"]) for r in chosen)
    counts = sorted({r.get("threads") for r in chosen})
    basis = (
        f"the median speed of the last {len(chosen)} {integrator} run(s) recorded on this "
        f"machine ({'/'.join(str(c) for c in counts)} thread(s), {record_path()})"
    )
    return Estimate(particles * steps / rate, rate, basis)
