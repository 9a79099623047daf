"""Reading and writing case files, with errors that name the file, the dotted key and the value."""

from __future__ import annotations

import tomllib
from collections.abc import Iterable, Mapping
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import tomli_w
from pydantic import ValidationError

from sphflume.case.schema import Case


@dataclass(frozen=True)
class Problem:
    """One thing wrong with a case: where (dotted key), what was given, and what is allowed."""

    key: str
    value: Any
    allowed: str

    def describe(self) -> str:
        shown = "(missing)" if self.value is _MISSING else repr(self.value)
        key = self.key if self.key.isprintable() else repr(self.key)  # one line per problem
        return f"{key or '(case)'} = {shown}: {self.allowed}"


class _Missing:
    def __repr__(self) -> str:
        return "(missing)"


_MISSING: Any = _Missing()


class CaseError(Exception):
    """An invalid case: one or more problems, each naming its key. Never shown as a traceback."""

    def __init__(self, source: str, problems: Iterable[Problem]):
        self.source = source
        self.problems = list(problems)
        super().__init__(self.report())

    def report(self) -> str:
        lines = [f"invalid case {self.source}:"]
        lines += [f"  - {problem.describe()}" for problem in self.problems]
        return "\n".join(lines)


def read_case(path: str | Path, overrides: Iterable[str] = ()) -> Case:
    """Read and validate a TOML case file, with ``KEY=VALUE`` overrides applied first."""
    path = Path(path)
    source = str(path)
    try:
        text = path.read_text(encoding="utf-8")
    except OSError as error:
        problem = Problem("", _MISSING, f"cannot read file: {error.strerror}")
        raise CaseError(source, [problem]) from None
    except UnicodeDecodeError:
        raise CaseError(source, [Problem("", _MISSING, "the file is not UTF-8 text")]) from None
    try:
        data = tomllib.loads(text)
    except tomllib.TOMLDecodeError as error:
        raise CaseError(source, [Problem("", _MISSING, f"malformed TOML: {error}")]) from None
    return case_from_data(_files_from(data, path.parent), source, overrides)


def _files_from(data: dict[str, Any], folder: Path) -> dict[str, Any]:
    """``data`` with a relative ``wavemaker.file`` made absolute from the case file's folder,
    so that the case means the same file wherever it is run, resumed or reanalysed from."""
    wavemaker = data.get("wavemaker")
    if isinstance(wavemaker, dict) and isinstance(wavemaker.get("file"), str):
        path = Path(wavemaker["file"]).expanduser()
        if not path.is_absolute():
            wavemaker["file"] = str((folder / path).resolve())
    return data


def case_from_data(
    data: dict[str, Any], source: str = "<case>", overrides: Iterable[str] = ()
) -> Case:
    """Validate a case given as nested dicts (a file read, a checkpoint's case), with
    ``KEY=VALUE`` overrides applied first; ``data`` is changed by them."""
    for override in overrides:
        key, value = parse_override(source, override)
        set_dotted(source, data, key, value)
    return validate_case(data, source)


def validate_case(data: Mapping[str, Any], source: str = "<case>") -> Case:
    """Validate a case given as nested dicts; raise :class:`CaseError` naming every bad key."""
    try:
        return Case.model_validate(data)
    except ValidationError as error:
        problems = [_problem_from_pydantic(data, item) for item in error.errors()]
        raise CaseError(source, problems) from None


def validate_saved_case(data: Mapping[str, Any], source: str = "<case>") -> Case:
    """Validate a case as a run saved it (a checkpoint's, a summary's inputs): a key whose
    default has changed since takes the value it had then where the saved case lacks it.
    :func:`case_to_dict` writes every key, so a saved case lacks one only if it was saved
    before the key existed, when it ran with the former default."""
    return validate_case(with_former_defaults(data), source)


def with_former_defaults(data: Mapping[str, Any]) -> dict[str, Any]:
    """``data`` with the defaults a saved case ran with where it lacks their keys: a piston
    saved before ``wavemaker.absorption`` existed did not absorb (the default became
    "active" after the absorber was validated)."""
    filled = dict(data)
    wavemaker = data.get("wavemaker")
    if isinstance(wavemaker, Mapping) and wavemaker.get("kind") == "piston":
        filled["wavemaker"] = {"absorption": "none", **wavemaker}
    return filled


def case_to_dict(case: Case) -> dict[str, Any]:
    """The case as plain TOML-ready data (fields left at None are omitted)."""
    return case.model_dump(mode="json", exclude_none=True)


def write_case(path: str | Path, case: Case) -> None:
    Path(path).write_text(tomli_w.dumps(case_to_dict(case)), encoding="utf-8")


def parse_override(source: str, text: str) -> tuple[str, Any]:
    """Split ``KEY=VALUE``; VALUE is read as a TOML value, else taken as a plain string."""
    key, sep, raw = text.partition("=")
    key = key.strip()
    if not sep or not key:
        problem = Problem(text, _MISSING, "an override looks like KEY=VALUE, e.g. run.duration=2")
        raise CaseError(source, [problem])
    raw = raw.strip()
    try:
        value = tomllib.loads(f"v = {raw}")["v"]
    except tomllib.TOMLDecodeError:
        value = raw
    return key, value


def set_dotted(source: str, data: dict[str, Any], key: str, value: Any) -> None:
    """Set ``data[a][b][c] = value`` for ``key = "a.b.c"``; list items are addressed by index."""
    parts = key.split(".")
    node: Any = data
    for depth, part in enumerate(parts[:-1]):
        node = _child(source, node, part, ".".join(parts[: depth + 1]))
    last = parts[-1]
    if isinstance(node, list):
        index = _index(source, node, last, key)
        node[index] = value
    elif isinstance(node, dict):
        node[last] = value
    else:
        raise CaseError(source, [Problem(".".join(parts[:-1]), node, _NOT_A_TABLE)])


def _child(source: str, node: Any, part: str, key: str) -> Any:
    if isinstance(node, list):
        return node[_index(source, node, part, key)]
    if not isinstance(node, dict):  # name the key whose value is not a table: the parent
        raise CaseError(source, [Problem(key.rpartition(".")[0], node, _NOT_A_TABLE)])
    return node.setdefault(part, {})


_NOT_A_TABLE = "is not a table, cannot set keys inside it"


def _index(source: str, node: list[Any], part: str, key: str) -> int:
    if not part.isdigit() or int(part) >= len(node):
        allowed = f"a list index 0..{len(node) - 1}"
        raise CaseError(source, [Problem(key, part, allowed)])
    return int(part)


def _problem_from_pydantic(data: Mapping[str, Any], item: Mapping[str, Any]) -> Problem:
    """Turn one pydantic error into a Problem with the user's dotted key.

    Discriminated unions add the tag (e.g. ``artificial``) to the location; it is not a key the
    user wrote, so it is dropped by walking the input alongside the location.
    """
    parts: list[str] = []
    node: Any = data
    tagged: Any = None  # the union input whose tag was dropped: its keys are never tags again
    for element in item["loc"]:
        if isinstance(node, Mapping) and node is not tagged and node.get("kind") == element:
            tagged = node
            continue
        parts.append(str(element))
        if isinstance(node, Mapping):
            node = node.get(element, _MISSING)
        elif isinstance(node, list) and isinstance(element, int) and element < len(node):
            node = node[element]
        else:
            node = _MISSING
    value = _MISSING if item["type"] == "missing" else item.get("input", _MISSING)
    if isinstance(value, Mapping):
        value = _MISSING if item["type"] == "missing" else dict(value)
    if item["type"] in _TAG_ERRORS and isinstance(node, Mapping):
        parts.append("kind")  # the option's tag is what is wrong: name it, not the whole table
        value = node.get("kind", _MISSING)
    return Problem(".".join(parts), value, _allowed(item))


_TAG_ERRORS = ("union_tag_invalid", "union_tag_not_found")


def _allowed(item: Mapping[str, Any]) -> str:
    kind = item["type"]
    if kind == "missing":
        return "required field is missing"
    if kind == "extra_forbidden":
        return "unknown key (check the spelling; see `sphflume init` for a complete case)"
    if kind == "union_tag_invalid":
        return f"one of {item.get('ctx', {}).get('expected_tags', '')}"
    if kind == "union_tag_not_found":
        return "required field is missing: it selects the option"
    message = str(item["msg"])
    return message.removeprefix("Value error, ")
