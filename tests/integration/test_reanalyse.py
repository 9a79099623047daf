"""`sphflume reanalyse DIR...`: the overtopping window and Q* recomputed from a run's series,
the rest of its summary kept, the previous values recorded, bad folders exit 2."""

from __future__ import annotations

import json
import math
from pathlib import Path

import numpy as np
import pytest
from typer.testing import CliRunner

from sphflume.analysis.reanalysis import ReanalysisError, reanalyse
from sphflume.case.io import case_to_dict, read_case
from sphflume.cli import app
from sphflume.output.series import CsvSeries
from sphflume.output.summary import to_jsonable
from sphflume.studies.pages import saville_convergence, saville_convergence_page

CONFIG1 = Path(__file__).resolve().parents[2] / "cases" / "saville" / "config1.toml"
PERIOD, HEIGHT, DISCHARGE, ARRIVAL = 4.73, 1.0, 0.2, 5.0
EXIT_INVALID = 2

runner = CliRunner()


@pytest.fixture
def finished_run(tmp_path) -> Path:
    """A folder as a Saville run leaves it, its summary analysed by an older wave count that
    took the splash of each wave front for a wave of its own."""
    folder = tmp_path / "saville_config1"
    folder.mkdir()
    t = np.round(np.arange(0.0, 40.0 + 1e-9, 0.02), 10)
    eta = 0.5 * HEIGHT * np.sin(2 * np.pi * (t - ARRIVAL) / PERIOD) * (t > ARRIVAL)
    for k in range(1, 8):  # the broken fronts: up, down and up again within 0.1 s
        start = ARRIVAL + k * PERIOD
        eta[(t > start + 0.02) & (t < start + 0.06)] = 0.4
        eta[(t >= start + 0.06) & (t < start + 0.1)] = -0.28
    waves = np.maximum(t - ARRIVAL, 0.0) / PERIOD
    volume = DISCHARGE * PERIOD * (np.floor(waves) + np.clip((waves % 1.0 - 0.25) * 4, 0, 1))
    gauges = CsvSeries(folder / "gauges.csv", ["t", "offshore", "toe"], "elevation (m)")
    # the offshore gauge sees each wave 2 s before the toe, 0.9 H high
    offshore = 0.45 * HEIGHT * np.sin(2 * np.pi * (t - ARRIVAL + 2.0) / PERIOD)
    offshore *= t > ARRIVAL - 2.0
    gauges.extend(zip(t, offshore, eta, strict=True))
    gauges.flush()
    line = CsvSeries(folder / "overtopping.csv", ["t", "volume_m2", "discharge_m2_s"], "m2")
    line.extend(zip(t, volume, 0.0 * t, strict=True))
    line.flush()
    inputs = to_jsonable(case_to_dict(read_case(CONFIG1, ["numerics.particle_spacing=0.1"])))
    window = {"t_start_s": 9.7, "t_end_s": 14.5, "convention": "an older wave count"}
    stale = {"q_star": 0.5, "window": window}
    summary = {"status": "completed", "steps": 123, "inputs": inputs, "overtopping": stale}
    (folder / "summary.json").write_text(json.dumps(summary), encoding="utf-8")
    return folder


def test_the_window_and_q_star_come_from_the_series(finished_run) -> None:
    result = reanalyse(finished_run)
    summary = json.loads((finished_run / "summary.json").read_text(encoding="utf-8"))
    block = summary["overtopping"]
    assert block["waves_detected"] == 8
    # waves 2 to 6 start one and five periods after the first reaches the toe
    assert block["window"]["t_start_s"] == pytest.approx(ARRIVAL + PERIOD, abs=0.03)
    assert block["window"]["t_end_s"] == pytest.approx(ARRIVAL + 5 * PERIOD, abs=0.03)
    expected = DISCHARGE / (HEIGHT * math.sqrt(9.81 * HEIGHT))
    assert block["q_star"] == pytest.approx(expected, rel=0.01)
    assert result.q_star == block["q_star"] and result.previous_q_star == 0.5
    assert result.previous_window == (9.7, 14.5)
    assert block["reanalysed"]["previous_q_star"] == 0.5
    assert block["eurotop_2018_q_star"] == pytest.approx(0.0426, abs=5e-4)
    assert summary["steps"] == 123 and summary["status"] == "completed"  # the rest is kept
    assert result.warning is None and block["reanalysed"]["warning"] is None


def test_the_command_reports_each_folder_and_exits_2_on_a_bad_one(finished_run, tmp_path):
    result = runner.invoke(app, ["reanalyse", str(finished_run), str(tmp_path / "nothing")])
    assert result.exit_code == EXIT_INVALID
    assert "Q* 0.5 -> 0.06386, window 9.70-14.50 s -> 9.73-28.65 s" in result.stdout
    assert "nothing does not exist" in result.stderr


def test_each_wave_has_its_volume_and_offshore_height(finished_run) -> None:
    reanalyse(finished_run)
    block = json.loads((finished_run / "summary.json").read_text(encoding="utf-8"))["overtopping"]
    waves = block["waves"]
    assert [w["wave"] for w in waves] == list(range(1, 9))
    assert all(w["complete"] for w in waves[:-1]) and not waves[-1]["complete"]
    for w in waves[1:-1]:  # whole waves: the discharge times the period
        assert w["overtopped_volume_m2"] == pytest.approx(DISCHARGE * PERIOD, rel=0.02)
        assert w["t_end_s"] - w["t_start_s"] == pytest.approx(PERIOD, abs=0.03)
    heights = [w["offshore_height_m"] for w in waves]
    assert heights[1:6] == pytest.approx([0.9 * HEIGHT] * 5, rel=0.01)
    window = block["window"]
    assert window["wave_volume_mean_m2"] == pytest.approx(DISCHARGE * PERIOD, rel=0.02)
    assert window["wave_volume_std_m2"] < 0.02 * DISCHARGE * PERIOD


def test_the_window_of_waves_can_be_chosen(finished_run) -> None:
    result = runner.invoke(app, ["reanalyse", str(finished_run), "--waves", "3-8"])
    assert result.exit_code == 0, result.output
    block = json.loads((finished_run / "summary.json").read_text(encoding="utf-8"))["overtopping"]
    assert (block["window"]["first_wave"], block["window"]["last_wave"]) == (3, 8)
    assert block["window"]["t_start_s"] == pytest.approx(ARRIVAL + 2 * PERIOD, abs=0.03)
    assert block["q_star"] == pytest.approx(
        DISCHARGE / (HEIGHT * math.sqrt(9.81 * HEIGHT)), rel=0.01
    )
    for bad in ("8-3", "0-4", "2", "a-b"):
        refused = runner.invoke(app, ["reanalyse", str(finished_run), "--waves", bad])
        assert refused.exit_code == EXIT_INVALID and "--waves" in refused.stderr
    too_long = runner.invoke(app, ["reanalyse", str(finished_run), "--waves", "2-20"])
    assert too_long.exit_code == 0  # the run is too short: said, no Q*
    block = json.loads((finished_run / "summary.json").read_text(encoding="utf-8"))["overtopping"]
    assert block["q_star"] is None and "too short" in block["message"]


def test_an_unfinished_run_is_reanalysed_with_a_warning(finished_run) -> None:
    path = finished_run / "summary.json"
    summary = json.loads(path.read_text(encoding="utf-8"))
    summary["status"] = "interrupted"
    path.write_text(json.dumps(summary), encoding="utf-8")
    result = runner.invoke(app, ["reanalyse", str(finished_run)])
    assert result.exit_code == 0
    assert "warning:" in result.stderr and "interrupted" in result.stderr
    assert "window may miss waves" in result.stderr
    block = json.loads(path.read_text(encoding="utf-8"))["overtopping"]
    assert "interrupted" in block["reanalysed"]["warning"]
    assert reanalyse(finished_run).warning is not None


def test_a_run_without_an_overtopping_line_is_refused(finished_run) -> None:
    (finished_run / "overtopping.csv").unlink()
    with pytest.raises(ReanalysisError, match="no overtopping line"):
        reanalyse(finished_run)


def test_the_study_reanalyses_summaries_of_an_older_wave_count_once(finished_run) -> None:
    study, page = saville_convergence, saville_convergence_page
    out = finished_run.parent
    (changed,) = study.reanalyse_stale(out)
    assert changed["folder"] == finished_run.name and changed["previous_q_star"] == 0.5
    assert study.reanalyse_stale(out) == []  # now under this version's convention
    record = json.loads((out / "study.json").read_text(encoding="utf-8"))
    text = page.page_text([], record, "plot.png")
    assert f"{finished_run.name} 0.5 -> 0.06386" in text


ARRAY = {"array_3": 3.0, "array_5": 5.0, "offshore": 7.0, "array_8_5": 8.5}


def test_each_wave_is_split_into_incident_and_reflected_over_the_incident_array(tmp_path):
    """An array named by overtopping.incident_gauges: each wave at the offshore gauge, an
    incident wave 0.9 m high and a reflected one 0.3 m (on the 1:10 beach, phases and
    shoaling as linear theory has them), comes back as such in summary.json."""
    from sphflume.analysis.reflection import ArrayGeometry
    from sphflume.build.setup import build_setup

    gauges_set = "gauges=[" + ", ".join(f'{{name="{n}", x={x}}}' for n, x in ARRAY.items())
    gauges_set += ', {name="toe", x=24.6}]'
    names = '["array_3", "array_5", "array_8_5"]'
    overrides = [
        "numerics.particle_spacing=0.1",
        gauges_set,
        f"overtopping.incident_gauges={names}",
    ]
    case = read_case(CONFIG1, overrides)
    setup = build_setup(case, str(CONFIG1))
    geometry = ArrayGeometry.along(list(ARRAY.values()), 7.0, setup.profile.water_depth_at, PERIOD)
    folder = tmp_path / "split"
    folder.mkdir()
    t = np.round(np.arange(0.0, 40.0 + 1e-9, 0.02), 10)
    omega = 2 * np.pi / PERIOD
    rows = []
    for j in range(len(ARRAY)):
        theta, shoal = geometry.phase[j], geometry.shoaling[j]
        rows.append(
            shoal
            * (0.45 * np.sin(omega * (t - ARRIVAL) - theta) + 0.15 * np.sin(omega * t + theta + 1))
        )
    toe = 0.5 * HEIGHT * np.sin(omega * (t - ARRIVAL)) * (t > ARRIVAL)
    series = CsvSeries(folder / "gauges.csv", ["t", *ARRAY, "toe"], "elevation (m)")
    series.extend(zip(t, *rows, toe, strict=True))
    series.flush()
    line = CsvSeries(folder / "overtopping.csv", ["t", "volume_m2", "discharge_m2_s"], "m2")
    line.extend(zip(t, DISCHARGE * t, 0.0 * t, strict=True))
    line.flush()
    inputs = to_jsonable(case_to_dict(case))
    summary = {"status": "completed", "inputs": inputs, "overtopping": {}}
    (folder / "summary.json").write_text(json.dumps(summary), encoding="utf-8")
    reanalyse(folder)
    waves = json.loads((folder / "summary.json").read_text(encoding="utf-8"))["overtopping"][
        "waves"
    ]
    split = [w for w in waves if w.get("offshore_incident_height_m") is not None]
    assert len(split) >= 5
    for wave in split:
        assert wave["offshore_incident_height_m"] == pytest.approx(0.9, rel=0.01)
        assert wave["offshore_incident_first_harmonic_height_m"] == pytest.approx(0.9, rel=0.01)
        assert wave["offshore_reflection"] == pytest.approx(1 / 3, rel=0.02)


@pytest.mark.parametrize(
    ("names", "said"),
    [
        ('["array_3", "nowhere"]', "not ['nowhere']"),
        ('["offshore"]', "at least one besides"),
    ],
)
def test_an_incident_array_of_unknown_or_too_few_gauges_is_refused(names, said) -> None:
    from sphflume.build.setup import build_setup
    from sphflume.case.io import CaseError

    gauges_set = 'gauges=[{name="offshore", x=7.0}, {name="array_3", x=3.0}]'
    case = read_case(CONFIG1, [gauges_set, f"overtopping.incident_gauges={names}"])
    with pytest.raises(CaseError) as error:
        build_setup(case, str(CONFIG1))
    assert "overtopping.incident_gauges" in str(error.value) and said in str(error.value)
