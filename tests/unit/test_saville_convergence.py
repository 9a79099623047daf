"""sphflume.studies.pages.saville_convergence (scripts/saville_convergence.py) without running the
study: Richardson extrapolation, and the page written from a fake batch folder."""

from __future__ import annotations

import json
from pathlib import Path

import matplotlib.image
import pytest

from sphflume import batch
from sphflume.studies.pages import saville_convergence
from sphflume.studies.pages import saville_convergence_page as page

SCRIPT = Path(__file__).resolve().parents[2] / "scripts" / "saville_convergence.py"


@pytest.fixture(scope="module")
def study():
    return saville_convergence


def row(case, dx, q, *, reference=None, status="completed", message="", wall=None):
    return {
        "case": case,
        "folder": f"{case}_particle_spacing-{dx}",
        "swept": f"numerics.particle_spacing={dx}",
        "dx_m": dx,
        "particles": int(50 / dx**2),
        "steps": int(400 / dx),
        "wall_time_s": wall if wall is not None else 2.0 / dx**3,
        "q_star": q,
        "reference": reference,
        "relative_error": None if reference is None or q is None else (q - reference) / reference,
        "eurotop_2018_q_star": 0.0426,
        "status": status,
        "message": message,
    }


DX = (0.1, 0.075, 0.05)


def table_rows(text: str, heading: str, every: bool = False):
    """The body rows of the first table after a heading: by first cell, or all in order."""
    lines = text.split(heading, 1)[1].splitlines()
    start = next(k for k, line in enumerate(lines) if line.startswith("|"))
    body = []
    for line in lines[start + 2 :]:
        if not line.startswith("|"):
            break
        body.append([cell.strip() for cell in line.strip().strip("|").split(" | ")])
    return body if every else {cells[0]: cells[1:] for cells in body}


def fake_table():
    return [
        *(row("saville_config1", dx, 0.05 + 3.0 * dx**2, reference=0.05) for dx in DX),
        *(row("saville_config2", dx, 0.02 + 0.1 * dx) for dx in DX),
        row("saville_config3", 0.1, 0.03),
        row("saville_config3", 0.075, 0.031),
        row("saville_config3", 0.05, None, status="unstable", message="the timestep collapsed"),
        *(row("saville_config4", dx, q) for dx, q in zip(DX, (0.01, 0.02, 0.012), strict=True)),
    ]


def test_richardson_recovers_the_order_for_any_spacing_ratio() -> None:
    """The extrapolation the page uses (sphflume.studies.resolution, also tested there)."""
    from sphflume.studies.resolution import richardson

    dx = [0.1, 0.075, 0.05]
    for order in (1.0, 1.5, 2.0):
        q = [0.04 + 0.7 * d**order for d in dx]
        result = richardson(dx, q)
        assert result.observed
        assert result.order == pytest.approx(order, rel=1e-6)
        assert result.value == pytest.approx(0.04, rel=1e-9)
    # a change that grows as dx is refined: the assumed order on the finest two, said so
    result = richardson(dx, [0.01, 0.011, 0.0125], assumed_order=1.0)
    assert not result.observed and "assumed order 1" in result.note
    assert "not yet in the asymptotic range" in result.note
    assert result.value == pytest.approx(0.0125 - (0.011 - 0.0125) * 0.05 / (0.075 - 0.05))
    # a negative extrapolated discharge is reported as not usable
    result = richardson(dx, [0.01, 0.02, 0.012])
    assert result.value is None and "not usable" in result.note
    assert "non-monotone" in result.note
    # a change that shrinks faster than dx^4
    result = richardson(dx, [0.02, 0.011, 0.0109])
    assert not result.observed and "above 4" in result.note
    assert richardson([0.1], [0.02]).value is None


def test_the_page_from_a_batch_folder(study, tmp_path, capsys) -> None:
    folder = tmp_path / "batch"
    batch.write_tables(fake_table(), folder)
    machine = {"cpu": "Test CPU", "cores": 2, "logical_cpus": 2, "commit": "abc1234"}
    machine |= {"python": "3.11", "numba": "0.60"}
    record = {
        "date": "2026-12-12 17:00 UTC",
        "machine": machine,
        "command": "python scripts/saville_convergence.py --jobs 2",
        "batch_command": "sphflume batch cases/saville/config1.toml --jobs 2",
    }
    (folder / study.STUDY_FILE).write_text(json.dumps({"runs": [record]}))
    page = tmp_path / "VALIDATION.md"
    code = study.main(["--page-only", "--out", str(folder), "--page", str(page)])
    assert code == 0
    text = page.read_text()
    assert "Test CPU (2 cores, 2 logical CPUs)" in text and "commit abc1234" in text
    assert "`python scripts/saville_convergence.py --jobs 2`" in text
    assert "--page-only" in text  # the command that wrote the page
    # the batch table is on the page
    assert batch.markdown_table(batch.read_table(folder / "batch.csv")) in text
    extrapolated = table_rows(text, "## Extrapolated Q* per configuration")
    assert extrapolated["saville_config1"][:4] == [
        "0.05",
        "2.00",
        "observed order, finest three",
        "0.05",
    ]
    assert extrapolated["saville_config2"][:3] == ["0.02", "1.00", "observed order, finest three"]
    assert extrapolated["saville_config3"][:3] == ["0.034", "1.00", "assumed order 1, finest two"]
    assert extrapolated["saville_config4"][0] == "-"  # negative: not usable
    assert "not usable" in extrapolated["saville_config4"][2]
    errors = table_rows(text, "## Error of each resolution", every=True)
    # config1 cites a laboratory value, config2 does not: its errors are against Richardson
    assert errors[2][:6] == [
        "saville_config1",
        "0.05",
        "0.0575",
        "+15.0%",
        "laboratory value",
        "16000",
    ]
    assert errors[2][6] == "10,000"  # particles x steps / wall time: 20000 x 8000 / 16000 s
    assert errors[5][3:5] == ["+25.0%", "**extrapolated value** (no laboratory value cited)"]
    assert errors[8][1:5] == ["0.05", "-", "-", "unstable: the timestep collapsed"]
    assert errors[9][3:5] == ["-", "no laboratory value cited, no usable extrapolation"]
    plot = tmp_path / "VALIDATION_error_vs_wall_time.png"
    assert f"]({plot.name})" in text
    assert matplotlib.image.imread(plot).ndim == 3
    assert "wrote" in capsys.readouterr().out


def test_page_only_needs_a_batch_table(study, tmp_path, capsys) -> None:
    code = study.main(["--page-only", "--out", str(tmp_path), "--page", str(tmp_path / "p.md")])
    assert code == 2
    assert "run the study first" in capsys.readouterr().err


def test_the_batch_command_sweeps_the_spacings(study, tmp_path) -> None:
    args = study.argparse.Namespace(dx="0.1,0.05", out=tmp_path, jobs=2, threads=None, set=None)
    args.scheduler, args.configs = None, [1, 2, 3, 4]
    command = study.batch_command(args)
    assert command[:2] == ["sphflume", "batch"]
    assert [Path(c).name for c in command[2:6]] == [f"config{k}.toml" for k in (1, 2, 3, 4)]
    assert command[6:] == [
        "--sweep",
        "numerics.particle_spacing=0.1,0.05",
        "--out",
        str(tmp_path),
        "--set",
        'wavemaker.absorption="none"',
        "--set",
        'numerics.density_treatment={kind="shepard", interval=30}',
        "--set",
        'numerics.integrator="predictor_corrector"',
        "--jobs",
        "2",
    ]
    # every configuration validates at these spacings (the batch checks all before running)
    jobs = batch.plan(
        [Path(c) for c in study.CONFIGS], tmp_path, sweeps=["numerics.particle_spacing=0.1,0.05"]
    )
    assert len(jobs) == 8 and {job.action for job in jobs} == {"run"}
    args.configs = [3, 4]  # a subset (the rest run elsewhere, or later)
    assert [Path(c).name for c in study.batch_command(args)[2:4]] == [
        "config3.toml",
        "config4.toml",
    ]


def test_a_bad_configs_subset_is_refused(study, capsys) -> None:
    with pytest.raises(SystemExit) as stop:
        study.main(["--configs", "1,5", "--page-only"])
    assert stop.value.code == 2
    assert "allowed are 1, 2, 3, 4" in capsys.readouterr().err


def test_the_page_checks_the_ordering_eurotop_and_convergence(study) -> None:
    q = {  # Q* at dx 0.075 and 0.05 per configuration: ordered as Saville's data
        "saville_config1": (0.050, 0.052),
        "saville_config2": (0.012, 0.010),
        "saville_config3": (0.070, 0.080),
        "saville_config4": (0.020, 0.021),
    }
    pairs = [(case, zip(DX[1:], values, strict=True)) for case, values in q.items()]
    table = [row(case, dx, value) for case, values in pairs for dx, value in values]
    analysis = page.analyse(table)
    eurotop = {"saville_config1": 0.043, "saville_config2": 0.017}
    eurotop.update(saville_config3=0.043, saville_config4=0.017)
    text = "\n".join(page.physics_checks(analysis, eurotop))
    assert "At dx = 0.05 m" in text and "**no**" not in text
    assert (
        "saville_config2: Q* changes by -20.0% from dx = 0.075 m to 0.05 m "
        "(of the finer value; **not below** 10 %)" in text
    )
    # two resolutions: assumed order 1, Q*_0 = 0.006, C = 0.08; the change from 1.5 dx to dx,
    # 0.04 dx / (0.006 + 0.08 dx), falls below 10 % at dx = 0.01875 m: 19x the wall time
    assert (
        "needed resolution: by the extrapolation (assumed order 1), refining by 1.5x changes Q* "
        "by less than 10 % from dx = 0.019 m, about 19x the wall time of dx = 0.05 m "
        "(cost ~ dx^-3); with an assumed order this is an estimate, to be confirmed by runs there "
        "(`python scripts/saville_convergence.py --configs 2 --dx 0.019`)" in text
    )
    assert "saville_config3: Q* / EurOtop 2018 = 1.86 (within a factor of 2)" in text
    analysis = page.analyse([r for r in table if r["case"] != "saville_config4"])
    assert "not yet" in page.physics_checks(analysis, eurotop)[0]


def run_folder(study, out: Path, config: int, summary: dict) -> Path:
    """A run folder of the study at dx 0.1 m holding ``summary`` (and a series file)."""
    from sphflume.case.io import case_to_dict, read_case
    from sphflume.output.summary import to_jsonable

    folder = out / f"saville_config{config}_particle_spacing-0.1"
    folder.mkdir(parents=True)
    (folder / "particles.pvd").write_text("<VTKFile/>")
    (folder / "overtopping.csv").write_text("t,volume\n0,0\n")
    overrides = ["numerics.particle_spacing=0.1", *study.STUDY_SETTINGS]
    case = read_case(study.CONFIGS[config - 1], overrides)
    summary |= {"inputs": to_jsonable(case_to_dict(case)), "particle_spacing_m": 0.1}
    (folder / "summary.json").write_text(json.dumps(summary))
    return folder


def completed(q_star: float) -> dict:
    from sphflume.probes.overtopping import WINDOW_CONVENTION

    window = {"convention": WINDOW_CONVENTION}
    return {"status": "completed", "overtopping": {"q_star": q_star, "window": window}}


def test_collect_gathers_the_table_from_the_run_folders(study, tmp_path) -> None:
    run_folder(study, tmp_path, 1, completed(0.06))
    run_folder(study, tmp_path, 2, {"status": "interrupted", "simulated_time_s": 12.34})
    page = tmp_path / "VALIDATION.md"
    results = tmp_path / "kept"
    code = study.main(
        ["--collect", "--dx", "0.1", "--out", str(tmp_path), "--page", str(page)]
        + ["--results", str(results)]
    )
    assert code == 0
    table = {row["case"]: row for row in batch.read_table(tmp_path / "batch.csv")}
    assert table["saville_config1"]["q_star"] == 0.06
    assert table["saville_config2"]["status"] == "interrupted"
    assert "t = 12.3 s" in table["saville_config2"]["message"]
    assert table["saville_config3"]["status"] == "not run"
    assert "| saville_config1 (particle_spacing=0.1) | 0.1 |" in page.read_text()
    # only the completed run is kept
    assert [path.name for path in results.iterdir()] == ["saville_config1_particle_spacing-0.1"]


def test_kept_results_carry_the_study_to_a_fresh_checkout(study, tmp_path) -> None:
    out, results, fresh = tmp_path / "runs", tmp_path / "kept", tmp_path / "fresh"
    run_folder(study, out, 1, completed(0.06))
    run_folder(study, out, 2, {"status": "interrupted", "simulated_time_s": 3.0})
    record = {"date": "2026-12-12 17:00 UTC", "command": "python scripts/saville_convergence.py"}
    (out / study.STUDY_FILE).write_text(json.dumps({"runs": [record]}))
    assert study.keep_results(out, results) == ["saville_config1_particle_spacing-0.1"]
    assert study.keep_results(out, results) == []  # unchanged: nothing to copy again
    kept = results / "saville_config1_particle_spacing-0.1"
    # the summary only: the page reads no series (they stay in the run folder)
    assert sorted(path.name for path in kept.iterdir()) == ["summary.json"]
    # a fresh checkout: the batch folder is gone, the kept results are in git
    assert study.restore_results(results, fresh) == ["saville_config1_particle_spacing-0.1"]
    jobs = batch.plan(
        [Path(study.CONFIGS[k]) for k in (0, 1)],
        fresh,
        overrides=study.STUDY_SETTINGS,
        sweeps=["numerics.particle_spacing=0.1"],
    )
    assert [job.action for job in jobs] == ["skip", "run"]  # config1 is not run again
    assert json.loads((fresh / study.STUDY_FILE).read_text())["runs"] == [record]
    # a later invocation's record joins the kept ones, none twice
    later = {"date": "2026-12-15 08:00 UTC", "command": "python scripts/saville_convergence.py"}
    (fresh / study.STUDY_FILE).write_text(json.dumps({"runs": [later, record]}))
    study.keep_results(fresh, results)
    assert json.loads((results / study.STUDY_FILE).read_text())["runs"] == [record, later]


def test_convergence_is_checked_at_each_configurations_finest_spacings(study) -> None:
    table = [row(case, dx, 0.05 - 0.01 * dx) for case in page.CONFIGURATIONS for dx in DX[:2]]
    table.append(row("saville_config1", 0.05, 0.0495))
    table.append(row("saville_config3", 0.05, None, status="interrupted", message="at t = 20 s"))
    eurotop = dict.fromkeys(page.CONFIGURATIONS, 0.04)
    text = "\n".join(page.physics_checks(page.analyse(table), eurotop))
    assert "At dx = 0.075 m" in text  # the ordering: the finest spacing all four have
    finer = "(of the finer value; below 10 %)"
    assert f"saville_config1: Q* changes by +0.5% from dx = 0.075 m to 0.05 m {finer}" in text
    assert f"saville_config3: Q* changes by +0.5% from dx = 0.1 m to 0.075 m {finer}" in text
    assert "dx = 0.05 m not finished: interrupted at t = 20 s" in text


def test_the_committed_page_is_what_the_kept_results_give(study, tmp_path, capsys) -> None:
    """The page rebuilt from cases/saville/results (no runs) has the committed page's numbers:
    only the lines naming the commit and dates of the writing differ."""
    root = SCRIPT.parents[1]
    page = tmp_path / "VALIDATION.md"
    code = study.main(["--collect", "--out", str(tmp_path / "out"), "--page", str(page)])
    assert code == 0

    def numbers(text: str) -> list[str]:
        skipped = ("commit", "written", "Written")
        return [line for line in text.splitlines() if not any(s in line for s in skipped)]

    committed = (root / "cases" / "saville" / "VALIDATION.md").read_text(encoding="utf-8")
    assert numbers(page.read_text(encoding="utf-8")) == numbers(committed)
