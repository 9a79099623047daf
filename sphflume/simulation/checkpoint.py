"""Checkpoints: the whole state of a run in one HDF5 file, so that it can be continued.

``DIR/checkpoint.h5`` holds the particles (every per-particle array, in memory order), the
clock and step counters, the probe accumulators (the overtopping line's per-particle sides and
volume), the stability monitor's reference energy and extremes, and the case (as JSON). It is
written atomically (temporary file + rename), so a run killed at any moment leaves the previous
complete checkpoint. The simulation writes it only right after the particles were re-sorted and
the neighbour list dropped, the one moment where the state in the file determines the rest of
the run exactly: a resumed run is bit-identical to an uninterrupted one at the same thread count.
"""

from __future__ import annotations

import json
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import h5py
import numpy as np

from sphflume.case.io import CaseError, case_to_dict, validate_saved_case
from sphflume.output.atomic import atomic_path
from sphflume.version import __version__

CHECKPOINT = "checkpoint.h5"
FAILED_CHECKPOINT = "checkpoint_unstable.h5"
FORMAT_VERSION = 1

# Case values that may differ between a checkpoint and the case it is resumed with: they change
# how long the run goes on and what it writes, not the state it continues from.
RESUMABLE_CHANGES = ("case.description", "run.", "output.", "stability.", "numerics.cfl")


class ResumeError(ValueError):
    """A checkpoint that cannot be resumed with the given case (or is not a checkpoint)."""


@dataclass
class Checkpoint:
    """A run's state at time ``t``."""

    t: float
    steps: int
    force_evaluations: int
    wall_time_s: float
    resumes: int
    fluid_mass0: float
    case: dict[str, Any]
    particles: dict[str, np.ndarray]
    recorder: dict[str, Any] = field(default_factory=dict)
    monitor: dict[str, float] = field(default_factory=dict)


def write_checkpoint(path: str | Path, checkpoint: Checkpoint) -> None:
    """Write ``checkpoint`` to ``path`` atomically."""
    with atomic_path(path) as temporary, h5py.File(temporary, "w") as f:
        f.attrs["format_version"] = FORMAT_VERSION
        f.attrs["sphflume_version"] = __version__
        for name in ("t", "steps", "force_evaluations", "wall_time_s", "resumes"):
            f.attrs[name] = getattr(checkpoint, name)
        f.attrs["fluid_mass0"] = checkpoint.fluid_mass0
        f.attrs["case_json"] = json.dumps(checkpoint.case)
        _write_group(f.create_group("particles"), checkpoint.particles)
        _write_group(f.create_group("recorder"), checkpoint.recorder)
        _write_group(f.create_group("monitor"), checkpoint.monitor)


def read_checkpoint(path: str | Path) -> Checkpoint:
    """Read a checkpoint; raises ResumeError when the file is missing or not a checkpoint."""
    path = Path(path)
    if not path.exists():
        raise ResumeError(f"{path} does not exist: no checkpoint to resume from")
    try:
        with h5py.File(path, "r") as f:
            version = int(f.attrs["format_version"])
            if version != FORMAT_VERSION:
                raise ResumeError(
                    f"{path}: checkpoint format {version}, this sphflume reads {FORMAT_VERSION}"
                )
            return Checkpoint(
                t=float(f.attrs["t"]),
                steps=int(f.attrs["steps"]),
                force_evaluations=int(f.attrs["force_evaluations"]),
                wall_time_s=float(f.attrs["wall_time_s"]),
                resumes=int(f.attrs["resumes"]),
                fluid_mass0=float(f.attrs["fluid_mass0"]),
                case=json.loads(f.attrs["case_json"]),
                particles=_read_group(f["particles"]),
                recorder=_read_group(f["recorder"]),
                monitor=_read_group(f["monitor"]),
            )
    except (OSError, KeyError, ValueError) as error:
        if isinstance(error, ResumeError):
            raise
        raise ResumeError(f"{path} is not a readable sphflume checkpoint ({error})") from None


def read_checkpoint_case(path: str | Path) -> dict[str, Any]:
    """The case a checkpoint was written with (as nested dicts), without reading its particles;
    raises ResumeError when the file is missing or not a checkpoint."""
    path = Path(path)
    if not path.exists():
        raise ResumeError(f"{path} does not exist: no checkpoint to resume from")
    try:
        with h5py.File(path, "r") as f:
            return json.loads(f.attrs["case_json"])
    except (OSError, KeyError, ValueError) as error:
        raise ResumeError(f"{path} is not a readable sphflume checkpoint ({error})") from None


def changed_keys(saved: dict[str, Any], given: dict[str, Any]) -> list[str]:
    """Dotted keys whose values differ between two case dicts, each read as the present
    schema reads it: a key added since a run was saved, at its default, is no difference."""
    saved_flat, given_flat = _flatten(_as_read_now(saved)), _flatten(_as_read_now(given))
    keys = sorted(set(saved_flat) | set(given_flat))
    return [k for k in keys if saved_flat.get(k) != given_flat.get(k)]


def incompatible_keys(saved: dict[str, Any], given: dict[str, Any]) -> list[str]:
    """Dotted keys whose values differ between the checkpoint's case and the given one,
    leaving out those a resume may change (RESUMABLE_CHANGES)."""
    return [k for k in changed_keys(saved, given) if not k.startswith(RESUMABLE_CHANGES)]


def _as_read_now(case: dict[str, Any]) -> dict[str, Any]:
    """The case dict with the present schema's defaults filled in (as it is, if it no longer
    validates: then its keys themselves are the difference)."""

    try:
        return json.loads(json.dumps(case_to_dict(validate_saved_case(case))))
    except CaseError:
        return case


def _flatten(tree: dict[str, Any], prefix: str = "") -> dict[str, Any]:
    flat: dict[str, Any] = {}
    for key, value in tree.items():
        if isinstance(value, dict):
            flat.update(_flatten(value, f"{prefix}{key}."))
        else:
            flat[f"{prefix}{key}"] = value
    return flat


def _write_group(group: h5py.Group, values: dict[str, Any]) -> None:
    for name, value in values.items():
        if isinstance(value, np.ndarray):
            group.create_dataset(name, data=value)
        else:
            group.attrs[name] = value


def _read_group(group: h5py.Group) -> dict[str, Any]:
    values: dict[str, Any] = {name: group[name][()] for name in group}
    for name, value in group.attrs.items():
        values[name] = value.item() if isinstance(value, np.generic) else value
    return values
