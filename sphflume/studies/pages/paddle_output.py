"""The SPH piston's wave near the paddle, with and without active absorption, against Biesel.

The irregular flume's incident sea arrives 2-3.5 % short in height over its peak band before
it has travelled (docs/validation/irregular_resolution.md): either the absorber trims the
paddle's motion (its gauge, 2h + dx from the face, reading more than the target wave there),
or the SPH piston makes less than Biesel's wave for its stroke, or the wave loses height in
its first metres. A regular wave at the sea's peak (d = 0.4 m, T = 1.1 s, H = 0.06 m, the
irregular flume's Hm0), made in a flume 8 m long (tests/data/absorption_flume.toml, dx = 0.02
m, the predictor-corrector of the irregular runs) so that the end wall's reflection comes
back late, is measured at gauges 0.1-2 m from the paddle before it does: the first-harmonic
height (least squares at the wave's frequency, the window from the front plus three periods to
the reflection's return, less a period) against Biesel's, once with the paddle on its target
motion ("none") and once with active absorption ("active"), whose paddle motion is also
compared with its target over the same window; "_mdbc" runs have modified dynamic walls
(walls.kind = "modified_dynamic") in place of the dynamic walls.

    python scripts/paddle_output.py [--threads 1] [--jobs 2]   # runs into runs/paddle_output
    python scripts/paddle_output.py --collect                  # the page from the runs

writes docs/validation/paddle_output.md; each completed run's summary, record and what the page
prints of its gauge and paddle series (figures.json) are kept in
docs/validation/paddle_output_runs (in git).
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np

from sphflume.analysis.harmonics import harmonic_amplitudes
from sphflume.studies.campaign import (
    completed,
    gauges_override,
    page_header,
    run_and_keep,
    run_facts,
    run_named_then_write,
)
from sphflume.studies.pages import REPOSITORY
from sphflume.studies.records import read_figures
from sphflume.wavemaker.theory import (
    group_velocity,
    piston_height_to_stroke,
    wavenumber,
)

ROOT = REPOSITORY

CASE = ROOT / "tests" / "data" / "absorption_flume.toml"
OUT = ROOT / "runs" / "paddle_output"
PAGE = ROOT / "docs" / "validation" / "paddle_output.md"
KEPT = ROOT / "docs" / "validation" / "paddle_output_runs"
# the page prints the rest from figures.json (computed from the gauge and paddle series when
# the run is kept); the series stay in runs/ (those kept before: git history at 4d30596)
KEPT_FILES = ("summary.json", "script_run.json")
DEPTH, PERIOD, HEIGHT, LENGTH = 0.4, 1.1, 0.06, 8.0
GAUGES = (0.1, 0.25, 0.5, 1.0, 1.5, 2.0)
FRONT_PERIODS = 3  # the front and the ramp (one period) have passed


def group() -> float:
    return group_velocity(PERIOD, DEPTH)


def window(x: float) -> tuple[float, float]:
    """From the front plus three periods to the end wall's reflection less a period."""
    return x / group() + FRONT_PERIODS * PERIOD, (2 * LENGTH - x) / group() - PERIOD


def gauge_name(x: float) -> str:
    return f"x{x:g}".replace(".", "_")


def overrides(absorption: str) -> list[str]:
    duration = round(window(max(GAUGES))[1] + PERIOD, 1)
    return [
        f"flume.shape.points=[[0.0, 0.0], [{LENGTH}, 0.0]]",
        f"wavemaker.wave_height={HEIGHT}",
        f"wavemaker.period={PERIOD}",
        f"wavemaker.absorption={absorption}",
        gauges_override([(gauge_name(x), x) for x in GAUGES]),
        "output.snapshot_interval=2.0",
        "output.probe_interval=0.01",
        f"run.duration={duration}",
    ]


MODIFIED_WALLS = ["walls.kind=modified_dynamic"]  # English et al. (2022)'s mDBC
RUNS = {
    "none": overrides("none"),
    "active": overrides("active"),
    "none_mdbc": overrides("none") + MODIFIED_WALLS,
    "active_mdbc": overrides("active") + MODIFIED_WALLS,
}


def run(name: str, threads: int) -> str:
    return run_and_keep(
        CASE, name, RUNS[name], threads, (OUT, KEPT), KEPT_FILES, ROOT, figures=figures
    )


def _columns(path: Path) -> dict[str, np.ndarray]:
    names = path.read_text(encoding="utf-8").split("\n", 1)[0].split(",")
    data = np.loadtxt(path, delimiter=",", skiprows=1)
    return {name: data[:, i] for i, name in enumerate(names)}


def biesel_height_to_stroke() -> float:
    return piston_height_to_stroke(wavenumber(PERIOD, DEPTH), DEPTH)


def first_harmonic_height(t: np.ndarray, eta: np.ndarray, span: tuple[float, float]) -> float:
    omega = 2.0 * math.pi / PERIOD
    whole = span[0] + PERIOD * math.floor((span[1] - span[0]) / PERIOD)
    return 2.0 * abs(harmonic_amplitudes(t, eta, omega, (span[0], whole), harmonics=3)[0])


def measured(folder: Path) -> dict:
    """Heights at the gauges against the target H, and the paddle's first-harmonic stroke
    against the target motion's, as kept in figures.json (else from the run's series), with
    the run's cost."""
    found = read_figures(folder) or figures(folder)
    _, facts = run_facts(folder)
    heights = {x: height for x, height in found["heights"]}
    return {"heights": heights, "stroke_ratio": found["stroke_ratio"], **facts}


def figures(folder: Path) -> dict:
    """What the page prints of a completed run, from its series: the heights at the gauges
    against the target H (x, H_1 / H), and the paddle's first-harmonic stroke against the
    target motion's (the displacement less the absorber's offset)."""
    gauges = _columns(folder / "gauges.csv")
    heights = [
        [x, first_harmonic_height(gauges["t"], gauges[gauge_name(x)], window(x)) / HEIGHT]
        for x in GAUGES
    ]
    if not (folder / "paddle.csv").exists():  # a paddle without absorption: on its target
        return {"heights": heights, "stroke_ratio": 1.0}
    paddle = _columns(folder / "paddle.csv")
    span = window(GAUGES[0])
    stroke = first_harmonic_height(paddle["t"], paddle["displacement_m"], span)
    offset = paddle["absorption_offset_m"]
    target = first_harmonic_height(paddle["t"], paddle["displacement_m"] - offset, span)
    return {"heights": heights, "stroke_ratio": stroke / target}


def page() -> str:
    lines = page_header(
        "The SPH piston's wave near the paddle (absorption on and off)",
        "paddle_output.py",
        __doc__,
    )
    k = wavenumber(PERIOD, DEPTH)
    lines += [
        f"kd = {k * DEPTH:.2f}, L = {2 * math.pi / k:.3f} m, c_g = {group():.3f} m/s, "
        f"Biesel H/S = {biesel_height_to_stroke():.3f}. Heights are H_1 / H, H_1 twice the "
        "first harmonic's amplitude at the gauge; the windows in s.",
        "",
        "| run | particles | wall time (s) | CPU, commit | paddle stroke against its target's | "
        + " | ".join(f"x = {x:g} m" for x in GAUGES)
        + " |",
        "|---|---:|---:|---|---:|" + "---:|" * len(GAUGES),
        "| window (s) | | | | | "
        + " | ".join(f"{a:.1f}-{b:.1f}" for a, b in map(window, GAUGES))
        + " |",
    ]
    for name in RUNS:
        folder = KEPT / name
        if not completed(folder):
            lines.append(f"| {name} | not run |" + " |" * (3 + len(GAUGES)))
            continue
        m = measured(folder)
        lines.append(
            f"| {name} | {m['particles']:,} | {m['wall_time_s']:,.0f} | {m['cpu']}, "
            f"{m['commit']} | {m['stroke_ratio']:.3f} | "
            + " | ".join(f"{m['heights'][x]:.3f}" for x in GAUGES)
            + " |"
        )
    lines.append("")
    return "\n".join(lines)


def main() -> None:
    """What `python scripts/paddle_output.py` does."""
    run_named_then_write(__doc__.splitlines()[0], RUNS, run, PAGE, page, ROOT)
