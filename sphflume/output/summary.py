"""Run summaries as JSON: case parameters, timings, validation metrics.

Summaries are built from whatever the solver has at hand, so :func:`write_json` accepts numpy
scalars and arrays next to plain Python values. JSON has no NaN or infinity (Python's ``json``
module would write the non-standard tokens ``NaN`` and ``Infinity``, which strict parsers
reject), so non-finite floats are written as ``null``: a diverged metric stays visible as
missing rather than making the whole file unreadable.
"""

from __future__ import annotations

import json
import math
import os
from collections.abc import Mapping
from pathlib import PurePath
from typing import Any

import numpy as np

from sphflume.output.atomic import atomic_write_text

__all__ = ["to_jsonable", "write_json"]


def to_jsonable(value: Any) -> Any:
    """Convert ``value`` recursively into plain JSON-compatible Python objects.

    Parameters
    ----------
    value
        Nested mappings, lists and tuples of ``None``, booleans, integers, floats, strings,
        paths, numpy scalars and numpy arrays.

    Returns
    -------
    Any
        The same structure with numpy values turned into Python ones (arrays into nested
        lists), tuples into lists, paths into strings and non-finite floats into ``None``.

    Raises
    ------
    TypeError
        For any other type, naming where in the structure it occurs.
    """
    return _convert(value, "data")


def _convert(value: Any, where: str) -> Any:
    if isinstance(value, np.ndarray):
        return _convert(value.tolist(), where)
    if isinstance(value, np.generic):
        return _convert(value.item(), where)
    if isinstance(value, float):  # bool and int are exact in JSON, only floats need care
        return value if math.isfinite(value) else None
    if value is None or isinstance(value, (bool, int, str)):
        return value
    if isinstance(value, PurePath):
        return str(value)
    if isinstance(value, Mapping):
        return {_key(k, where): _convert(item, f"{where}[{k!r}]") for k, item in value.items()}
    if isinstance(value, (list, tuple)):
        return [_convert(item, f"{where}[{index}]") for index, item in enumerate(value)]
    raise TypeError(f"{where}: cannot write {type(value).__name__} to JSON")


def _key(key: Any, where: str) -> str:
    """A mapping key as JSON requires it: a string (numbers are written as their text)."""
    if isinstance(key, np.generic):
        key = key.item()
    if isinstance(key, str):
        return key
    if isinstance(key, (bool, int, float)) or key is None:
        return json.dumps(key)  # the text json.dumps itself would use for such a key
    raise TypeError(f"{where}: mapping key {key!r} of type {type(key).__name__} is not allowed")


def write_json(path: str | os.PathLike[str], data: Mapping[str, Any]) -> None:
    """Write ``data`` as pretty-printed UTF-8 JSON, atomically.

    Parameters
    ----------
    path
        Destination file; its folder must exist.
    data
        The summary, see :func:`to_jsonable` for the accepted values.
    """
    # allow_nan=False guarantees the output is valid JSON should a non-finite value slip through.
    text = json.dumps(to_jsonable(data), indent=2, ensure_ascii=False, allow_nan=False)
    atomic_write_text(path, text + "\n")
