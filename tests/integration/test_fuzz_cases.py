"""Property-based fuzzing of `sphflume validate`: no case file or override gives a traceback.

Valid small cases (a coarse hydrostatic tank, a coarse Saville flume and a coarse dam break) are
mutated: keys deleted, values replaced by arbitrary TOML values, unknown keys added. Fully random
text and bytes are tried as file content too. Each is run through the CLI in-process; it must
exit with 0 (one JSON object on stdout) or 2 (a keyed report on stderr), never anything else.
"""

from __future__ import annotations

import copy
import json
import math
import tomllib
from pathlib import Path
from typing import Any

import pytest
import tomli_w
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from typer.testing import CliRunner

from sphflume.cli import app

CASES = Path(__file__).resolve().parents[2] / "cases"

FUZZ = settings(
    max_examples=150,
    deadline=None,
    suppress_health_check=[HealthCheck.too_slow, HealthCheck.data_too_large],
)


def _load(path: Path, **numerics: Any) -> dict[str, Any]:
    data = tomllib.loads(path.read_text(encoding="utf-8"))
    data["numerics"].update(numerics)
    return data


# Small enough that a valid mutant builds its lattice in milliseconds.
BASES = {
    "tank": _load(CASES / "hydrostatic_tank.toml", particle_spacing=0.1),
    "saville": _load(CASES / "saville" / "config1.toml", particle_spacing=0.25),
    "dam_break": _load(CASES / "dam_break.toml", particle_spacing=0.01),
}

# typer >= 0.16 vendors click: its CliRunner has no mix_stderr, and always keeps
# result.stdout and result.stderr apart (result.output holds both).
runner = CliRunner()


@pytest.fixture(scope="module")
def workdir(tmp_path_factory: pytest.TempPathFactory) -> Path:
    return tmp_path_factory.mktemp("fuzz")


# --------------------------------------------------------------------------------------------
# strategies
# --------------------------------------------------------------------------------------------
keys = st.text(min_size=1, max_size=12)
scalars = st.one_of(
    st.integers(min_value=-(2**63), max_value=2**63 - 1),
    st.integers(min_value=-5, max_value=5),
    st.floats(allow_nan=True, allow_infinity=True),
    st.floats(min_value=-10.0, max_value=10.0),
    st.sampled_from([0.0, -0.0, 1e-300, 1e300, -1e300, 1.7e308, 5e-324]),
    st.text(max_size=20),
    st.sampled_from(["none", "piston", "polyline", "dynamic", "artificial", "[/b]", ""]),
    st.booleans(),
)
values = st.recursive(
    scalars,
    lambda children: st.one_of(
        st.lists(children, max_size=4),
        st.dictionaries(keys, children, max_size=4),
    ),
    max_leaves=8,
)


def _paths(node: Any, prefix: tuple[Any, ...] = ()) -> list[tuple[Any, ...]]:
    """Every key path into nested dicts and lists (the root excluded)."""
    found: list[tuple[Any, ...]] = []
    items = node.items() if isinstance(node, dict) else enumerate(node)
    for key, child in items:
        path = (*prefix, key)
        found.append(path)
        if isinstance(child, dict | list):
            found += _paths(child, path)
    return found


def _tables(node: Any, prefix: tuple[Any, ...] = ()) -> list[tuple[Any, ...]]:
    """Paths of every dict (the root included), where unknown keys can be added."""
    found: list[tuple[Any, ...]] = [prefix] if isinstance(node, dict) else []
    items = node.items() if isinstance(node, dict) else enumerate(node)
    for key, child in items:
        if isinstance(child, dict | list):
            found += _tables(child, (*prefix, key))
    return found


def _is_number(value: Any) -> bool:
    return isinstance(value, int | float) and not isinstance(value, bool)


def _get(data: Any, path: tuple[Any, ...]) -> Any:
    for key in path:
        data = data[key]
    return data


@st.composite
def mutated_cases(draw: st.DrawFn) -> dict[str, Any]:
    data = copy.deepcopy(BASES[draw(st.sampled_from(sorted(BASES)))])
    for _ in range(draw(st.integers(min_value=1, max_value=3))):
        operation = draw(st.sampled_from(["delete", "replace", "add", "scale"]))
        paths = _paths(data)
        numbers = [p for p in paths if _is_number(_get(data, p))]
        if operation == "scale" and numbers:
            # stay near a valid case so that the geometry checks are reached, not only the schema
            path = draw(st.sampled_from(numbers))
            factor = draw(st.sampled_from([0.0, -1.0, 0.01, 0.3, 0.9, 1.1, 2.0, 10.0, 1e6]))
            parent = _get(data, path[:-1])
            parent[path[-1]] = float(parent[path[-1]]) * factor
            continue
        if operation in ("add", "scale") or not paths:
            table = _get(data, draw(st.sampled_from(_tables(data))))
            table[draw(keys)] = draw(values)
            continue
        path = draw(st.sampled_from(paths))
        parent = _get(data, path[:-1])
        if operation == "delete":
            del parent[path[-1]]
        else:
            parent[path[-1]] = draw(values)
    return data


def _dotted_keys(data: dict[str, Any]) -> list[str]:
    return [".".join(str(k) for k in path) for path in _paths(data)]


@st.composite
def overrides(draw: st.DrawFn) -> list[str]:
    base = BASES[draw(st.sampled_from(sorted(BASES)))]
    key = st.one_of(st.sampled_from(_dotted_keys(base)), st.text(max_size=20))
    literal = values.map(lambda v: tomli_w.dumps({"v": v}).partition("=")[2].strip())
    value = st.one_of(literal, st.text(max_size=20))
    pairs = st.tuples(key, value).map(lambda kv: f"{kv[0]}={kv[1]}")
    return draw(st.lists(st.one_of(pairs, st.text(max_size=20)), min_size=1, max_size=3))


# --------------------------------------------------------------------------------------------
# the property
# --------------------------------------------------------------------------------------------
def _reject_constant(name: str) -> float:
    raise ValueError(f"not JSON: {name}")


def _check(args: list[str], path: Path, as_json: bool = True) -> int:
    """Run `sphflume validate` in-process and assert it ended as a CLI should."""
    result = runner.invoke(app, ["validate", str(path), *(["--json"] if as_json else []), *args])
    if result.exception is not None and not isinstance(result.exception, SystemExit):
        raise AssertionError(f"exception escaped for {args}") from result.exception
    assert result.exit_code in (0, 2), (result.exit_code, result.output)
    assert "Traceback" not in result.stdout
    assert "Traceback" not in result.stderr
    if result.exit_code == 0 and not as_json:
        assert "particles" in result.stdout
        # a valid case may only be warned of (waves it probably does not mean)
        assert all(line.startswith("warning: ") for line in result.stderr.splitlines())
    elif result.exit_code == 0:
        info = json.loads(result.stdout, parse_constant=_reject_constant)
        assert result.stdout.count("\n") == 1
        counts = info["particles"]
        assert counts["fluid"] > 0
        assert counts["total"] == counts["fluid"] + counts["wall"] + counts["paddle"]
        assert all(math.isfinite(v) for v in info["domain"].values())
    else:
        assert result.stdout == ""
        lines = result.stderr.rstrip("\n").split("\n")
        assert lines[0] == f"error: invalid case {path}"
        assert len(lines) >= 2
        assert all(line.startswith("  - ") for line in lines[1:]), result.stderr
    return result.exit_code


@FUZZ
@given(data=mutated_cases(), as_json=st.booleans())
def test_mutated_case_files_never_crash(workdir: Path, data: dict[str, Any], as_json: bool):
    path = workdir / "mutated.toml"
    path.write_text(tomli_w.dumps(data), encoding="utf-8")
    _check([], path, as_json)


@FUZZ
@given(sets=overrides())
def test_random_overrides_never_crash(workdir: Path, sets: list[str]) -> None:
    path = workdir / "base.toml"
    path.write_text(tomli_w.dumps(BASES["saville"]), encoding="utf-8")
    _check([f"--set={item}" for item in sets], path)


@settings(FUZZ, max_examples=100)
@given(text=st.one_of(st.text(), st.from_regex(r"\[[a-z_.]{0,12}\]\n[a-z_]{1,10} = .{0,10}")))
def test_random_text_never_crashes(workdir: Path, text: str) -> None:
    path = workdir / "text.toml"
    path.write_text(text, encoding="utf-8")
    assert _check([], path) == 2


@settings(FUZZ, max_examples=50)
@given(content=st.binary())
def test_random_bytes_never_crash(workdir: Path, content: bytes) -> None:
    path = workdir / "bytes.toml"
    path.write_bytes(content)
    assert _check([], path) == 2


def test_unmutated_bases_are_valid(workdir: Path) -> None:
    """The fuzzing starts from valid cases, so the mutants probe the edge of validity."""
    for name, data in BASES.items():
        path = workdir / f"{name}.toml"
        path.write_text(tomli_w.dumps(data), encoding="utf-8")
        assert _check([], path) == 0
