"""`sphflume validate` and `sphflume init` end to end: counts, templates, keyed errors, exits."""

from __future__ import annotations

import json
import os
import shutil
import subprocess
import sys
import tomllib
from pathlib import Path

import pytest
import tomli_w
from typer.testing import CliRunner

from sphflume.case.io import read_case, validate_case
from sphflume.case.templates import TEMPLATES
from sphflume.cli import app

CASES = Path(__file__).resolve().parents[2] / "cases"
SAVILLE1 = CASES / "saville" / "config1.toml"
EXIT_INVALID = 2

# Particle counts (fluid + wall) at dx = 0.05 m of the seed paper's Saville configurations, with
# its one row of repulsive wall particles (the shipped cases use dynamic walls, three layers).
PAPER_COUNTS = {1: 20618, 2: 20658, 3: 18113, 4: 18143}
PAPER_WALLS = ["--set", 'walls.kind="repulsive"']

runner = CliRunner()


def validate(*args: str) -> tuple[int, str, str]:
    result = runner.invoke(app, ["validate", *args])
    if result.exception is not None and not isinstance(result.exception, SystemExit):
        raise AssertionError("exception escaped the CLI") from result.exception
    assert "Traceback" not in result.output
    return result.exit_code, result.stdout, result.stderr


def validate_json(*args: str) -> dict:
    code, stdout, stderr = validate(*args, "--json")
    assert code == 0, stderr
    assert stdout.endswith("\n") and stdout.count("\n") == 1  # one JSON object, one line
    return json.loads(stdout)


def write(path: Path, data: dict) -> Path:
    path.write_text(tomli_w.dumps(data), encoding="utf-8")
    return path


def tank_data() -> dict:
    return tomllib.loads(tomli_w.dumps(TEMPLATES["hydrostatic_tank"]))


# --------------------------------------------------------------------------------------------
# valid cases
# --------------------------------------------------------------------------------------------
@pytest.mark.parametrize("n", sorted(PAPER_COUNTS))
def test_saville_particle_counts_match_the_paper(n: int) -> None:
    info = validate_json(str(CASES / "saville" / f"config{n}.toml"), *PAPER_WALLS)
    counts = info["particles"]
    assert {"fluid", "wall", "total"} <= set(counts)
    assert all(isinstance(counts[k], int) and counts[k] > 0 for k in ("fluid", "wall", "total"))
    assert counts["total"] == counts["fluid"] + counts["wall"] + counts.get("paddle", 0)
    assert abs(counts["total"] - PAPER_COUNTS[n]) <= 0.03 * PAPER_COUNTS[n]
    assert info["particle_spacing"] == 0.05
    assert info["case"] == f"saville_config{n}"


@pytest.mark.parametrize("path", sorted(CASES.rglob("*.toml")), ids=lambda p: p.stem)
def test_shipped_cases_validate(path: Path) -> None:
    info = validate_json(str(path))
    assert info["particles"]["fluid"] > 0
    assert info["steps_estimate"] > 0 and info["dt_estimate"] > 0


def test_human_readable_report() -> None:
    code, stdout, stderr = validate(str(CASES / "hydrostatic_tank.toml"))
    assert code == 0 and stderr == ""
    assert "particles" in stdout and "fluid" in stdout and "steps estimate" in stdout


def test_markup_like_text_is_printed_as_is(tmp_path: Path) -> None:
    data = tank_data()
    data["case"]["name"] = "[/b]tank[red]"
    folder = tmp_path / "q["
    folder.mkdir()
    path = write(folder / "c].toml", data)
    code, stdout, _ = validate(str(path))
    assert code == 0 and "[/b]tank[red]" in stdout
    code, _, stderr = validate(str(path), "--set", "run.duration=-1")
    assert code == EXIT_INVALID and f"invalid case {path}" in stderr


# --------------------------------------------------------------------------------------------
# init: every template is a valid case
# --------------------------------------------------------------------------------------------
@pytest.mark.parametrize("template", sorted(TEMPLATES))
def test_init_writes_a_valid_case(tmp_path: Path, template: str) -> None:
    path = tmp_path / "sub dir" / f"{template}.toml"
    path.parent.mkdir()
    result = runner.invoke(app, ["init", str(path), "--template", template])
    assert result.exit_code == 0, result.output
    assert path.exists()
    assert read_case(path) == validate_case(TEMPLATES[template])
    info = validate_json(str(path))
    assert info["case"] == TEMPLATES[template]["case"]["name"]


def test_init_default_template_and_refusals(tmp_path: Path) -> None:
    path = tmp_path / "case.toml"
    assert runner.invoke(app, ["init", str(path)]).exit_code == 0
    assert validate_json(str(path))["case"] == "wave_flume"
    before = path.read_text(encoding="utf-8")

    result = runner.invoke(app, ["init", str(path), "--template", "dam_break"])
    assert result.exit_code == EXIT_INVALID and "exists" in result.stderr
    assert path.read_text(encoding="utf-8") == before

    result = runner.invoke(app, ["init", str(path), "--template", "dam_break", "--force"])
    assert result.exit_code == 0
    assert validate_json(str(path))["case"] == "dam_break"

    result = runner.invoke(app, ["init", str(tmp_path / "x.toml"), "--template", "bathtub"])
    assert result.exit_code == EXIT_INVALID
    assert "bathtub" in result.stderr and all(name in result.stderr for name in TEMPLATES)
    assert not (tmp_path / "x.toml").exists()


# --------------------------------------------------------------------------------------------
# bad input: file, dotted key, value and what is allowed; exit code 2
# --------------------------------------------------------------------------------------------
def _malformed(data: dict) -> str:
    return tomli_w.dumps(data).replace("[run]", "[run")


def _set(key: str, value):
    def edit(data: dict) -> dict:
        node = data
        *parents, last = key.split(".")
        for part in parents:
            node = node[int(part)] if isinstance(node, list) else node.setdefault(part, {})
        node[last] = value
        return data

    return edit


BAD_FILES = {
    "malformed TOML": (_malformed, "(case) = (missing): malformed TOML"),
    "unknown key": (_set("numerics.particle_spaceing", 0.05), "numerics.particle_spaceing = 0.05"),
    "unknown table": (_set("solver.threads", 4), "solver = {'threads': 4}: unknown key"),
    "wrong type": (_set("run.duration", "long"), "run.duration = 'long': Input should be"),
    "boolean as number": (_set("flume.water_depth", True), "flume.water_depth = True"),
    "out of range": (_set("numerics.cfl", 6.0), "numerics.cfl = 6.0: Input should be less"),
    "cfl above 1": (
        _set("numerics.cfl", 1.5),
        "numerics.cfl = 1.5: Input should be less than or equal to 1",
    ),
    "repeated point": (
        _set("flume.shape.points", [[0.0, 0.0], [0.5, 0.0], [0.5, 0.0], [1.0, 0.0]]),
        "flume.shape.points = [[0.0, 0.0], [0.5, 0.0], [0.5, 0.0], [1.0, 0.0]]: points 1 and 2 "
        "repeat the point [0.5, 0.0]",
    ),
    "profile folding back": (
        _set("flume.shape.points", [[0.0, 0.0], [0.5, 0.0], [0.5, 0.4], [0.5, 0.2], [1.0, 0.2]]),
        "flume.shape.points = [[0.0, 0.0], [0.5, 0.0], [0.5, 0.4], [0.5, 0.2], [1.0, 0.2]]: the "
        "profile folds back onto itself at point 2",
    ),
    "nan": (_set("numerics.particle_spacing", float("nan")), "numerics.particle_spacing = nan"),
    "bad option": (_set("viscosity.kind", "magic"), "viscosity.kind = 'magic': one of"),
    "option parameter": (_set("viscosity.alpha", -1.0), "viscosity.alpha = -1.0: Input should"),
    "no water": (
        _set("flume.water_extent", [2.0, 3.0]),
        "flume.water_extent = (2.0, 3.0): no water",
    ),
    "flume without length": (
        _set("flume.shape.points", [[0.0, 0.0], [0.0, 1.0]]),
        "flume.shape = {'kind': 'polyline', 'points': [(0.0, 0.0), (0.0, 1.0)]}: no water",
    ),
    "gauge outside": (
        _set("gauges", [{"name": "far", "x": 7.5}]),
        "gauges.0.x = 7.5: inside the flume, 0 < x < 1 m",
    ),
    "probe outside": (
        _set("pressure_probes", [{"name": "p", "x": 0.5, "z": 9.0}]),
        "pressure_probes.0.z = 9.0: between the lowest bed point and the wall top 1.5 m",
    ),
    "dx too coarse": (
        _set("numerics.particle_spacing", 0.3),
        "numerics.particle_spacing = 0.3: at most 0.25 m so that the deepest water (1 m) "
        "holds 4 particles",
    ),
    "dx too fine": (
        _set("numerics.particle_spacing", 1e-5),
        "numerics.particle_spacing = 1e-05: at least about",
    ),
    "walls below water": (
        _set("flume.wall_height", 0.5),
        "flume.wall_height = 0.5: the walls must reach above still water",
    ),
    "run too long": (_set("run.duration", 1e12), "run.duration = 1000000000000.0: at most"),
    "empty file": (lambda data: "", "case = (missing): required field is missing"),
}


@pytest.mark.parametrize("name", sorted(BAD_FILES))
def test_bad_case_files_report_key_value_and_allowed(tmp_path: Path, name: str) -> None:
    make, expected = BAD_FILES[name]
    content = make(tank_data())
    path = tmp_path / "bad case.toml"
    if isinstance(content, str):
        path.write_text(content, encoding="utf-8")
    else:
        write(path, content)
    code, stdout, stderr = validate(str(path), "--json")
    assert code == EXIT_INVALID
    assert stdout == ""
    lines = stderr.rstrip("\n").split("\n")
    assert lines[0] == f"error: invalid case {path}"
    assert any(line.startswith(f"  - {expected}") for line in lines[1:]), stderr


def test_toe_depth_deeper_than_the_water(tmp_path: Path) -> None:
    code, _, stderr = validate(str(SAVILLE1), "--set", "flume.shape.toe_depth=3.5")
    assert code == EXIT_INVALID
    assert (
        "  - flume.shape.toe_depth = 3.5: toe_depth must be at most the water depth 3 m" in stderr
    )


def test_paddle_motion_must_fit_the_flume() -> None:
    # a long wave of legal height whose stroke runs the paddle into the beach
    code, _, stderr = validate(str(SAVILLE1), "--set", "wavemaker.period=60")
    assert code == EXIT_INVALID and "  - wavemaker.wave_height = 1.0: smaller" in stderr
    code, _, stderr = validate(str(SAVILLE1), "--set", "wavemaker.period=1e-300")
    assert code == EXIT_INVALID and "  - wavemaker.period = 1e-300: a period for which" in stderr


@pytest.mark.parametrize(
    ("overrides", "expected"),
    [
        (
            ["wavemaker.wave_height=3.5"],
            "  - wavemaker.wave_height = 3.5: H must be below the still-water depth at the "
            "paddle, 3 m",
        ),
        (
            ["wavemaker.wave_height=2.5"],
            "  - wavemaker.wave_height = 2.5: H must be at most 2.215 m: steeper waves break at "
            "the paddle (Miche: H/L <= 0.142 tanh(kd) = 0.09489",
        ),
        (
            ['wavemaker={kind="piston",stroke=4.0,period=4.73}'],
            "  - wavemaker.stroke = 4.0: H (the stroke makes H = 3.203 m) must be below the "
            "still-water depth",
        ),
    ],
)
def test_waves_that_cannot_be_made_are_refused(overrides, expected) -> None:
    code, _, stderr = validate(str(SAVILLE1), *[a for o in overrides for a in ("--set", o)])
    assert code == EXIT_INVALID and expected in stderr, stderr


def test_waves_are_described_and_unlikely_ones_warned_of() -> None:
    info = validate_json(str(SAVILLE1))["waves"]
    assert any("Ursell number H L^2/d^3 = 20.2" in fact for fact in info["facts"])
    assert any("S = 1.249 m" in fact for fact in info["facts"])
    assert [w.split(" is ")[0] for w in info["warnings"]] == ["H/d = 0.33"]
    # these strokes leave the flat bed no room for an absorbing paddle's offset
    reflecting = ("--set", 'wavemaker.absorption="none"')
    code, stdout, stderr = validate(str(SAVILLE1), "--set", "wavemaker.period=12", *reflecting)
    assert code == 0 and "wave at the paddle" in stdout
    assert "warning: Ursell number" in stderr and "cnoidal" in stderr
    code, _, stderr = validate(str(SAVILLE1), "--set", "wavemaker.wave_height=2.0", *reflecting)
    assert code == 0 and "of Miche's breaking steepness at the paddle" in stderr
    code, _, stderr = validate(str(SAVILLE1), "--set", "wavemaker.wave_height=2.0")
    assert code == EXIT_INVALID and "room an absorbing paddle keeps" in stderr
    tank = validate_json(str(CASES / "hydrostatic_tank.toml"))
    assert tank["waves"] is None


def test_run_warns_of_its_waves_at_the_start(tmp_path: Path) -> None:
    (tmp_path / "summary.json").write_text("{}")  # a folder holding a run: refused after
    result = runner.invoke(app, ["run", str(SAVILLE1), "--out", str(tmp_path)])
    assert result.exit_code == EXIT_INVALID
    assert result.stderr.startswith("warning: H/d = 0.33 is large for first-order generation")


def test_every_problem_is_reported_at_once(tmp_path: Path) -> None:
    data = tank_data()
    data["numerics"]["cfl"] = -1
    data["run"]["duration"] = "x"
    data["viscosity"]["alpha"] = 2
    data["typo"] = 1
    code, _, stderr = validate(str(write(tmp_path / "c.toml", data)))
    assert code == EXIT_INVALID
    keys = sorted(line.split(" = ")[0][4:] for line in stderr.splitlines()[1:])
    assert keys == ["numerics.cfl", "run.duration", "typo", "viscosity.alpha"]


def test_missing_case_file(tmp_path: Path) -> None:
    path = tmp_path / "nowhere.toml"
    code, stdout, stderr = validate(str(path), "--json")
    assert code == EXIT_INVALID and stdout == ""
    assert f"invalid case {path}" in stderr and "cannot read file" in stderr


def test_narrow_terminal_keeps_each_problem_on_one_line(tmp_path: Path) -> None:
    path = tmp_path / ("long-name-" * 8 + ".toml")
    write(path, tank_data())
    result = CliRunner(env={"COLUMNS": "40"}).invoke(
        app, ["validate", str(path), "--set", "numerics.particle_spacing=0.3"]
    )
    assert result.exit_code == EXIT_INVALID
    assert result.stderr.splitlines()[0] == f"error: invalid case {path}"
    assert len(result.stderr.splitlines()) == 2


# --------------------------------------------------------------------------------------------
# --set overrides
# --------------------------------------------------------------------------------------------
def test_overrides_take_effect(tmp_path: Path) -> None:
    path = write(tmp_path / "tank.toml", tank_data())
    base = validate_json(str(path))
    assert base["particles"]["fluid"] == 400 and base["duration"] == 5.0
    info = validate_json(
        str(path),
        "--set",
        "numerics.particle_spacing=0.1",
        "--set",
        "run.duration=2",
        "--set",
        "numerics.cfl=0.3",
        "--set",
        "output.snapshot_interval=0.1",
    )
    assert info["particle_spacing"] == 0.1
    assert info["particles"]["fluid"] == 100
    assert info["duration"] == 2.0
    coarse = validate_json(str(path), "--set", "numerics.particle_spacing=0.1")
    assert info["dt_estimate"] == pytest.approx(1.5 * coarse["dt_estimate"])
    assert path.read_text(encoding="utf-8") == tomli_w.dumps(tank_data())  # file untouched


def test_list_item_overrides() -> None:
    assert validate(str(SAVILLE1), "--set", "gauges.0.x=3.0")[0] == 0
    code, _, stderr = validate(str(SAVILLE1), "--set", "gauges.0.x=40.0")
    assert code == EXIT_INVALID and "  - gauges.0.x = 40.0: inside the flume, 0 < x <" in stderr
    code, _, stderr = validate(str(SAVILLE1), "--set", "gauges.5.x=3.0")
    assert code == EXIT_INVALID and "  - gauges.5 = '5': a list index 0..1" in stderr


@pytest.mark.parametrize(
    ("override", "expected"),
    [
        ("numerics.cfl=7", "numerics.cfl = 7: Input should be less than or equal to 1"),
        ("numerics.particle_spacing=0", "numerics.particle_spacing = 0: Input should be greater"),
        ("output.snapshot_interval=-0.1", "output.snapshot_interval = -0.1: Input should be"),
        ("run.duration=soon", "run.duration = 'soon': Input should be a valid number"),
        ("numerics.kernel=gauss", "numerics.kernel = 'gauss': Input should be"),
        ("wavemaker.kind=wedge", "wavemaker.kind = 'wedge': one of 'none', 'piston'"),
        ("numerics.cfl", "numerics.cfl = (missing): an override looks like KEY=VALUE"),
        ("run.duration.x=1", "run.duration = 40.0: is not a table"),
        ("flume.shape.toe_depth=3.5", "flume.shape.toe_depth = 3.5: toe_depth must be at most"),
    ],
)
def test_bad_overrides_exit_2_naming_the_key(override: str, expected: str) -> None:
    code, stdout, stderr = validate(str(SAVILLE1), "--json", "--set", override)
    assert code == EXIT_INVALID and stdout == ""
    assert f"  - {expected}" in stderr, stderr


# --------------------------------------------------------------------------------------------
# the installed console script, in a real process
# --------------------------------------------------------------------------------------------
def _console_script() -> str:
    beside = Path(sys.executable).with_name("sphflume")
    found = str(beside) if beside.exists() else shutil.which("sphflume")
    if found is None:
        pytest.skip("the sphflume console script is not installed")
    return found


def _run(*args: str, cwd: Path) -> subprocess.CompletedProcess[str]:
    env = os.environ | {"COLUMNS": "50"}
    return subprocess.run(
        [_console_script(), *args], capture_output=True, text=True, timeout=60, cwd=cwd, env=env
    )


def test_console_script_end_to_end(tmp_path: Path) -> None:
    bad = tmp_path / "bad.toml"
    bad.write_text("[case\nname = 1\n", encoding="utf-8")
    for args, expected in [
        (["validate", "missing.toml"], "  - (case) = (missing): cannot read file"),
        (["validate", "bad.toml", "--json"], "  - (case) = (missing): malformed TOML"),
        (
            ["validate", str(SAVILLE1), "--set", "numerics.particle_spacing=1.0"],
            "  - numerics.particle_spacing = 1.0: at most 0.75 m so that the deepest water (3 m) "
            "holds 4 particles",
        ),
    ]:
        proc = _run(*args, cwd=tmp_path)
        assert proc.returncode == EXIT_INVALID, proc.stderr
        assert "Traceback" not in proc.stderr and proc.stdout == ""
        assert proc.stderr.startswith("error: invalid case ")
        assert any(line.startswith(expected) for line in proc.stderr.splitlines())

    proc = _run("validate", str(SAVILLE1), "--json", *PAPER_WALLS, cwd=tmp_path)
    assert proc.returncode == 0, proc.stderr
    info = json.loads(proc.stdout)
    assert abs(info["particles"]["total"] - PAPER_COUNTS[1]) <= 0.03 * PAPER_COUNTS[1]


def test_second_order_generation_is_described_and_refused_beyond_stokes_waves() -> None:
    info = validate_json(str(SAVILLE1), "--set", "wavemaker.order=2")["waves"]
    assert any("second order (Madsen 1971): the paddle adds a2" in fact for fact in info["facts"])
    assert info["warnings"] == []  # the H/d warning is of first-order generation
    longer = ("--set", "wavemaker.order=2", "--set", "wavemaker.period=8")
    code, _, stderr = validate(str(SAVILLE1), *longer)
    assert code == EXIT_INVALID
    assert (
        "  - wavemaker.order = 2: 1 for this wave: second-order generation (Madsen 1971) holds "
        "for Stokes waves, Ursell number H L^2/d^3 below 26, and this wave's is 65.4 (a "
        "cnoidal wave)" in stderr
    ), stderr
    code, _, stderr = validate(str(SAVILLE1), "--set", "wavemaker.order=3")
    assert code == EXIT_INVALID and "wavemaker.order = 3" in stderr, stderr
