"""Case reading: dotted keys of errors (discriminated unions included), overrides, round trips."""

from __future__ import annotations

import copy
import math
import tomllib
from pathlib import Path
from typing import Any

import pytest
import tomli_w
from hypothesis import given, settings
from hypothesis import strategies as st

from sphflume.case.io import (
    CaseError,
    Problem,
    case_to_dict,
    parse_override,
    read_case,
    set_dotted,
    validate_case,
    write_case,
)
from sphflume.case.schema import Case, DeltaSPH, DynamicWalls, LaminarSPSViscosity
from sphflume.case.templates import TEMPLATES

CASES = Path(__file__).resolve().parents[2] / "cases"
SHIPPED = sorted(CASES.rglob("*.toml"))
SAVILLE1 = CASES / "saville" / "config1.toml"


def _tank() -> dict[str, Any]:
    return copy.deepcopy(TEMPLATES["hydrostatic_tank"])


def _flume() -> dict[str, Any]:
    return tomllib.loads(SAVILLE1.read_text(encoding="utf-8"))


def _shepard_flume() -> dict[str, Any]:
    data = _flume()
    data["numerics"]["density_treatment"] = {"kind": "shepard", "interval": 30}
    return data


def _dynamic() -> dict[str, Any]:
    return _tank() | {"walls": {"kind": "dynamic", "layers": 2}}


def _problems(data: dict[str, Any]) -> dict[str, Problem]:
    with pytest.raises(CaseError) as caught:
        validate_case(data, "test.toml")
    assert caught.value.source == "test.toml"
    return {problem.key: problem for problem in caught.value.problems}


def _edit(data: dict[str, Any], key: str, value: Any) -> dict[str, Any]:
    set_dotted("test.toml", data, key, value)
    return data


MISSING = "(missing)"


# --------------------------------------------------------------------------------------------
# dotted keys of validation errors
# --------------------------------------------------------------------------------------------
@pytest.mark.parametrize(
    ("make", "key", "value", "shown", "allowed"),
    [
        # discriminated unions: the tag ("artificial", "piston", ...) is not part of the key
        (_tank, "viscosity.alpha", 5, "5", "less than or equal to 1"),
        (_tank, "viscosity.alpha", "x", "'x'", "valid number"),
        (
            _shepard_flume,
            "numerics.density_treatment.interval",
            0,
            "0",
            "greater than or equal to 1",
        ),
        (_shepard_flume, "numerics.density_treatment.interval", 2.5, "2.5", "valid integer"),
        (_flume, "numerics.density_treatment.delta", 0, "0", "greater than 0"),
        (_dynamic, "walls.layers", 9, "9", "less than or equal to 6"),
        (_dynamic, "walls.layers", True, "True", "valid integer"),
        (_flume, "wavemaker.period", -4.73, "-4.73", "greater than 0"),
        (_flume, "wavemaker.ramp_periods", math.inf, "inf", "less than or equal to 20"),
        (_flume, "flume.shape.toe_depth", -0.5, "-0.5", "greater than or equal to 0"),
        (_flume, "flume.shape.beach_slope", 2.0, "2.0", "less than or equal to 1"),
        (_tank, "flume.shape.points.1.0", "far", "'far'", "valid number"),
        # plain sections and lists
        (_tank, "numerics.particle_spacing", math.nan, "nan", "finite number"),
        (_tank, "numerics.cfl", 0.0, "0.0", "greater than 0"),
        (_tank, "numerics.kernel", "gauss", "'gauss'", "'quadratic', 'cubic_spline'"),
        (_tank, "run.duration", -2, "-2", "greater than 0"),
        (_tank, "output.snapshot_interval", "often", "'often'", "valid number"),
        (_tank, "fluid.gamma", 11.0, "11.0", "less than or equal to 10"),
        (_flume, "gauges.1.name", "to e", "'to e'", "should match pattern"),
        (_flume, "gauges.0.x", [7.0], "[7.0]", "valid number"),
        (_tank, "case.name", "", "''", "at least 1 character"),
        # TOML values are typed: a boolean or a quoted number is not a number
        (_tank, "flume.water_depth", True, "True", "valid number"),
        (_tank, "numerics.cfl", "0.3", "'0.3'", "valid number"),
    ],
)
def test_field_errors_name_the_dotted_key(make, key, value, shown, allowed) -> None:
    problems = _problems(_edit(make(), key, value))
    assert list(problems) == [key]
    problem = problems[key]
    assert problem.value == value or (isinstance(value, float) and math.isnan(value))
    assert allowed in problem.allowed
    assert problem.describe().startswith(f"{key} = {shown}: ")


def test_unknown_keys_are_named_inside_unions_too() -> None:
    data = _tank()
    data["viscosity"]["alhpa"] = 0.1
    data["numerics"]["density_treatment"] = {"kind": "shepard", "intreval": 3}
    data["flume"]["shape"]["point"] = []
    data["walls"] = {"kind": "repulsive", "artificial": 1}  # spelt like another option's tag
    data["viscosity"]["artificial"] = 2  # a key spelt like its own option's tag
    data["extra"] = {"a": 1}
    problems = _problems(data)
    assert sorted(problems) == [
        "extra",
        "flume.shape.point",
        "numerics.density_treatment.intreval",
        "viscosity.alhpa",
        "viscosity.artificial",
        "walls.artificial",
    ]
    assert all("unknown key" in p.allowed for p in problems.values())
    assert problems["viscosity.artificial"].value == 2
    assert problems["extra"].value == {"a": 1}


@pytest.mark.parametrize(
    ("key", "kind"),
    [
        ("viscosity", "bogus"),
        ("walls", "ghost"),
        ("wavemaker", 3),
        ("numerics.density_treatment", "sheppard"),
        ("flume.shape", "beach"),
    ],
)
def test_a_bad_option_tag_names_the_kind_key(key: str, kind: Any) -> None:
    data = _edit(_flume(), f"{key}.kind", kind)
    problems = _problems(data)
    assert list(problems) == [f"{key}.kind"]
    assert problems[f"{key}.kind"].value == kind
    assert problems[f"{key}.kind"].allowed.startswith("one of '")


def test_a_missing_option_tag_names_the_kind_key() -> None:
    data = _tank()
    del data["viscosity"]["kind"]
    problem = _problems(data)["viscosity.kind"]
    assert problem.describe() == (
        "viscosity.kind = (missing): required field is missing: it selects the option"
    )


def test_missing_required_fields() -> None:
    data = _flume()
    del data["run"]
    del data["wavemaker"]["period"]
    del data["flume"]["shape"]["toe_depth"]
    problems = _problems(data)
    assert sorted(problems) == ["flume.shape.toe_depth", "run", "wavemaker.period"]
    for problem in problems.values():
        assert problem.describe().endswith("= (missing): required field is missing")


def test_model_level_rules_name_their_section() -> None:
    data = _flume()
    data["wavemaker"]["stroke"] = 1.2  # as well as wave_height
    data["overtopping"] = {"first_wave": 5, "last_wave": 3}
    data["flume"]["shape"] = {"kind": "polyline", "points": [[0.0, 0.0], [2.0, 0.0], [1.0, 0]]}
    problems = _problems(data)
    # the polyline's rule is on its points alone, so it names them
    assert sorted(problems) == ["flume.shape.points", "overtopping", "wavemaker"]
    assert "exactly one of stroke or wave_height" in problems["wavemaker"].allowed
    assert "last_wave must be greater than first_wave" in problems["overtopping"].allowed
    assert "must not decrease" in problems["flume.shape.points"].allowed
    # whole-case rules run once every section is valid
    data = _flume()
    data["gauges"][1]["name"] = "offshore"
    problems = _problems(data)
    assert list(problems) == [""]
    assert "names must be unique" in problems[""].allowed
    assert problems[""].describe().startswith("(case) = ")


def test_wrong_table_types() -> None:
    data = _tank()
    data["numerics"] = 0.05
    data["gauges"] = {"name": "a", "x": 0.5}
    problems = _problems(data)
    assert sorted(problems) == ["gauges", "numerics"]
    assert "valid list" in problems["gauges"].allowed
    assert "valid dictionary" in problems["numerics"].allowed


def test_report_lists_every_problem_on_its_own_line() -> None:
    data = _tank()
    data["run"]["duration"] = -1
    data["numerics"]["cfl"] = 9
    data["bad\nkey"] = 1
    with pytest.raises(CaseError) as caught:
        validate_case(data, "here.toml")
    lines = caught.value.report().split("\n")
    assert lines[0] == "invalid case here.toml:"
    assert len(lines) == 4
    assert "  - 'bad\\nkey' = 1: unknown key" in caught.value.report()
    assert str(caught.value) == caught.value.report()


# --------------------------------------------------------------------------------------------
# reading files
# --------------------------------------------------------------------------------------------
def test_read_errors(tmp_path: Path) -> None:
    cases = {
        "missing.toml": (None, "cannot read file"),
        "bad.toml": ("[run\nduration = 1\n", "malformed TOML"),
        "latin1.toml": (b"[case]\nname = '\xe9'\n", "not UTF-8"),
        "dup.toml": ("[run]\nduration = 1\nduration = 2\n", "malformed TOML"),
    }
    for name, (content, allowed) in cases.items():
        path = tmp_path / name
        if isinstance(content, bytes):
            path.write_bytes(content)
        elif content is not None:
            path.write_text(content, encoding="utf-8")
        with pytest.raises(CaseError) as caught:
            read_case(path)
        assert caught.value.source == str(path)
        [problem] = caught.value.problems
        assert problem.key == "" and allowed in problem.allowed
    with pytest.raises(CaseError, match="cannot read file"):
        read_case(tmp_path)  # a folder


@pytest.mark.parametrize("path", SHIPPED, ids=lambda p: p.stem)
def test_shipped_cases_read(path: Path) -> None:
    case = read_case(path)
    assert isinstance(case, Case)


def test_defaults_fill_in() -> None:
    data = _tank()
    for section in ("viscosity", "walls", "fluid"):
        data.pop(section, None)
    data["numerics"].pop("density_treatment", None)
    case = validate_case(data)
    assert case.fluid.density == 1000.0
    assert isinstance(case.viscosity, LaminarSPSViscosity)
    assert case.walls.kind == "dynamic"
    assert case.numerics.kernel == "wendland_c2"
    assert case.numerics.density_treatment.kind == "delta_sph"
    assert case.numerics.density_treatment.delta == 0.1
    assert case.wavemaker.kind == "none"
    assert case.gauges == [] and case.overtopping is None


# --------------------------------------------------------------------------------------------
# overrides
# --------------------------------------------------------------------------------------------
@pytest.mark.parametrize(
    ("text", "key", "value"),
    [
        ("run.duration=2", "run.duration", 2),
        ("numerics.particle_spacing=0.1", "numerics.particle_spacing", 0.1),
        (" numerics.cfl = 0.3 ", "numerics.cfl", 0.3),
        ("numerics.kernel=wendland_c2", "numerics.kernel", "wendland_c2"),
        ('case.name="a b"', "case.name", "a b"),
        ("case.description=a=b", "case.description", "a=b"),
        ("case.description=", "case.description", ""),
        ("walls.layers=-3", "walls.layers", -3),
        ("x=true", "x", True),
        ("x=nan", "x", "nan"),  # compared below: TOML nan
        ("x=inf", "x", math.inf),
        ("x=1e400", "x", math.inf),
        ("x=[1, 2.5]", "x", [1, 2.5]),
        ('walls={kind="dynamic", layers=2}', "walls", {"kind": "dynamic", "layers": 2}),
        ("gauges.0.x=3.0", "gauges.0.x", 3.0),
    ],
)
def test_parse_override(text: str, key: str, value: Any) -> None:
    got_key, got_value = parse_override("s", text)
    assert got_key == key
    if value == "nan":
        assert math.isnan(got_value)
    else:
        assert got_value == value and type(got_value) is type(value)


@pytest.mark.parametrize("text", ["run.duration", "=2", " = 2", ""])
def test_parse_override_needs_key_and_equals(text: str) -> None:
    with pytest.raises(CaseError) as caught:
        parse_override("s.toml", text)
    assert "KEY=VALUE" in caught.value.problems[0].allowed


@settings(max_examples=60, deadline=None)
@given(
    value=st.one_of(
        st.integers(min_value=-(2**63), max_value=2**63 - 1),
        st.floats(allow_nan=False),
        st.booleans(),
        st.text(),
        st.lists(st.integers(min_value=-9, max_value=9), max_size=3),
    )
)
def test_parse_override_reads_toml_literals(value: Any) -> None:
    literal = tomli_w.dumps({"v": value}).partition("=")[2].strip()
    assert parse_override("s", f"a.b={literal}") == ("a.b", value)


def test_set_dotted_creates_tables_and_indexes_lists() -> None:
    data: dict[str, Any] = {"gauges": [{"x": 1.0}, {"x": 2.0}], "run": {"duration": 1.0}}
    set_dotted("s", data, "gauges.1.x", 5.0)
    set_dotted("s", data, "output.snapshot_interval", 0.1)
    set_dotted("s", data, "run.duration", 2)
    set_dotted("s", data, "gauges.0", {"x": 0.0})
    assert data == {
        "gauges": [{"x": 0.0}, {"x": 5.0}],
        "run": {"duration": 2},
        "output": {"snapshot_interval": 0.1},
    }


@pytest.mark.parametrize(
    ("key", "problem_key", "allowed"),
    [
        ("gauges.2.x", "gauges.2", "a list index 0..1"),
        ("gauges.-1.x", "gauges.-1", "a list index 0..1"),
        ("gauges.first.x", "gauges.first", "a list index 0..1"),
        ("gauges.5", "gauges.5", "a list index 0..1"),
        ("run.duration.value", "run.duration", "is not a table"),
        ("run.duration.value.more", "run.duration", "is not a table"),
    ],
)
def test_set_dotted_errors_name_the_key(key: str, problem_key: str, allowed: str) -> None:
    data: dict[str, Any] = {"gauges": [{"x": 1.0}, {"x": 2.0}], "run": {"duration": 1.0}}
    with pytest.raises(CaseError) as caught:
        set_dotted("s.toml", data, key, 1)
    [problem] = caught.value.problems
    assert problem.key == problem_key
    assert allowed in problem.allowed


def test_overrides_take_effect() -> None:
    case = read_case(
        SAVILLE1,
        [
            "numerics.particle_spacing=0.1",
            "run.duration=2",
            "numerics.cfl=0.3",
            "output.snapshot_interval=0.1",
            "gauges.0.x=3.0",
            "gauges.1.name=toe_gauge",
            'numerics.density_treatment={kind="delta_sph"}',
            'walls={kind="dynamic", layers=3}',
            "viscosity.smagorinsky_constant=0.2",
        ],
    )
    assert case.numerics.particle_spacing == 0.1
    assert case.run.duration == 2.0
    assert case.numerics.cfl == 0.3
    assert case.output.snapshot_interval == 0.1
    assert case.gauges[0].x == 3.0 and case.gauges[0].name == "offshore"
    assert case.gauges[1].name == "toe_gauge"
    assert case.numerics.density_treatment == DeltaSPH(kind="delta_sph", delta=0.1)
    assert case.walls == DynamicWalls(kind="dynamic", layers=3)
    assert case.viscosity.smagorinsky_constant == 0.2
    # later overrides win; the file itself is not changed
    assert read_case(SAVILLE1, ["run.duration=2", "run.duration=3"]).run.duration == 3.0
    assert read_case(SAVILLE1).run.duration == 40.0


@pytest.mark.parametrize(
    ("override", "key"),
    [
        ("numerics.particle_spacing=-0.1", "numerics.particle_spacing"),
        ("run.duration=soon", "run.duration"),
        ("numerics.cfl=7", "numerics.cfl"),
        ("output.snapshot_interval=0", "output.snapshot_interval"),
        ("gauges.0.name=a/b", "gauges.0.name"),
        ("gauges.9.x=1", "gauges.9"),
        ("viscosity.alpha=0.1", "viscosity.alpha"),  # not a parameter of laminar_sps
        ("wavemaker.kind=wedge", "wavemaker.kind"),
        ("numerics.typo=1", "numerics.typo"),
        ("run", "run"),
    ],
)
def test_bad_overrides_are_validated_like_the_file(override: str, key: str) -> None:
    with pytest.raises(CaseError) as caught:
        read_case(SAVILLE1, [override])
    assert caught.value.source == str(SAVILLE1)
    assert [p.key for p in caught.value.problems] == [key]


# --------------------------------------------------------------------------------------------
# round trips
# --------------------------------------------------------------------------------------------
@pytest.mark.parametrize("name", sorted(TEMPLATES))
def test_templates_round_trip(tmp_path: Path, name: str) -> None:
    case = validate_case(TEMPLATES[name], name)
    path = tmp_path / f"{name}.toml"
    write_case(path, case)
    again = read_case(path)
    assert again == case
    assert case_to_dict(again) == case_to_dict(case)


@pytest.mark.parametrize("path", SHIPPED, ids=lambda p: p.stem)
def test_shipped_cases_round_trip(tmp_path: Path, path: Path) -> None:
    case = read_case(path)
    out = tmp_path / "again.toml"
    write_case(out, case)
    assert read_case(out) == case
    write_case(out, read_case(out))  # a written case writes itself back unchanged
    assert tomllib.loads(out.read_text(encoding="utf-8")) == case_to_dict(case)
