"""Stiff and extreme cases, coarse enough for CI: each runs stable to its end with a bounded
density error, or is refused with the right diagnosis. One thread; about 40 s in all."""

from __future__ import annotations

import subprocess
import sys
import tomllib
from pathlib import Path

import tomli_w

import sphflume
from sphflume.output.series import CsvSeries

HERE = Path(__file__).parent
DAM_BREAK_COARSE = "numerics.particle_spacing=0.005715"  # a/10


def run(case: Path, out: Path, *overrides: str) -> dict:
    result = sphflume.run(case, out, overrides=list(overrides), threads=1)
    return result.summary


def assert_stable(summary: dict, density_error: float) -> None:
    assert summary["status"] == "completed", summary["message"]
    assert summary["balance"]["particles_lost"] == 0
    assert summary["stability"]["largest_density_error"] < density_error


def test_sound_speed_coefficient_40(tmp_path, cases_dir) -> None:
    """A stiffer fluid: smaller steps, and density variations four times smaller than at 20."""
    summary = run(
        cases_dir / "dam_break.toml",
        tmp_path,
        "fluid.sound_speed_coefficient=40",
        DAM_BREAK_COARSE,
    )
    assert_stable(summary, 0.03)


def test_cfl_0_4(tmp_path, cases_dir) -> None:
    summary = run(cases_dir / "dam_break.toml", tmp_path, "numerics.cfl=0.4", DAM_BREAK_COARSE)
    assert_stable(summary, 0.05)


def test_tall_dam_break_impacting_a_wall(tmp_path) -> None:
    """A 10 m column: the front reaches the wall at ~20 m/s (u/c0 ~ 0.1) and runs up it."""
    summary = run(HERE / "tall_dam_break.toml", tmp_path)
    assert_stable(summary, 0.15)
    pressure = CsvSeries.load(tmp_path / "pressure.csv").column("wall_foot")
    assert pressure.max() > 1000.0 * 9.81 * 2.0  # the impact, well above the water's weight


def test_steep_wave_on_the_1_to_3_slope(tmp_path, cases_dir) -> None:
    """Saville config 1 with H = 2 m at T = 4.73 s in 3 m of water: H/L = 0.085, near the
    breaking limit 0.142 tanh(kd) = 0.09; it breaks on the beach and the 1:3 structure. The
    paddle does not absorb: an absorbing one's room (one more excursion forward) would reach
    the beach at this stroke."""
    summary = run(
        cases_dir / "saville" / "config1.toml",
        tmp_path,
        "wavemaker.wave_height=2.0",
        'wavemaker.absorption="none"',
        "numerics.particle_spacing=0.25",
        "run.duration=12.0",
    )
    # the largest, 0.13, is where overtopped water lands in the basin 2 m below the crest
    # (about 6 m/s, u/c0 = 0.12 with c0 = 10 sqrt(g d))
    assert_stable(summary, 0.2)


def test_water_four_particles_deep(tmp_path, data_dir) -> None:
    summary = run(
        data_dir / "flat_flume.toml",
        tmp_path,
        "numerics.particle_spacing=0.1",  # d = 0.4 m
        "run.duration=6.0",
    )
    assert_stable(summary, 0.05)


def test_paddle_stroke_longer_than_the_flat_bed_is_refused(tmp_path, cases_dir) -> None:
    case = tomllib.loads((cases_dir / "saville" / "config1.toml").read_text())
    del case["wavemaker"]["wave_height"]
    case["wavemaker"]["stroke"] = 5.0  # S/2 = 2.5 m forward; the beach starts 2.1 m away
    case["wavemaker"]["period"] = 15.0  # a long wave, so that this stroke makes H = 1.2 m < d
    path = tmp_path / "long_stroke.toml"
    path.write_text(tomli_w.dumps(case))
    command = [sys.executable, "-m", "sphflume", "run", str(path), "--out", str(tmp_path / "o")]
    result = subprocess.run(command, capture_output=True, text=True, timeout=300)
    assert result.returncode == 2
    assert "wavemaker.stroke = 5.0" in result.stderr and "bed slope" in result.stderr
    assert "absorbing paddle" in result.stderr  # half of the travel is its room
    assert "Traceback" not in result.stderr
