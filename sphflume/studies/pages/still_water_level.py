"""Does still water keep its level? A tank at the Saville flume's depth, one run per density
treatment.

Still water 3 m deep in a 6 m tank at dx = 0.1 m with the Saville cases' numerics (Wendland C2
at h = 2 dx, c0 = 10 sqrt(g d), laminar + SPS viscosity, dynamic walls, predictor-corrector,
CFL 0.2), for 60 s, with each density treatment. The level is the mean over the inner columns
(one dx wide, 1-5 m) of the highest fluid particle; the Saville flume's swelling
(docs/validation/water_swelling.md) is seen here without any wave.

    python scripts/still_water_level.py [--jobs 2] [--treatments shepard,mls,delta_sph,none]

runs what is missing into runs/still_water/TREATMENT (kept; rerun with --again) and writes
docs/validation/still_water_level.md and still_water_level.png.
"""

from __future__ import annotations

import argparse
import json
from concurrent.futures import ProcessPoolExecutor
from pathlib import Path

import meshio
import numpy as np

import sphflume
from sphflume.studies.pages import REPOSITORY
from sphflume.studies.pages.bench import machine
from sphflume.studies.records import NOT_KEPT, save_figure

ROOT = REPOSITORY

RUNS = ROOT / "runs" / "still_water"
PAGE = ROOT / "docs" / "validation" / "still_water_level.md"
FIGURE = PAGE.with_suffix(".png")
DX = 0.1
INNER = (1.0, 5.0)
TREATMENTS = {
    "shepard": '{kind="shepard", interval=30}',
    "mls": '{kind="mls", interval=30}',
    "delta_sph": '{kind="delta_sph", delta=0.1}',
    "none": '{kind="none"}',
}
TANK = [
    "flume.water_depth=3.0",
    "flume.wall_height=4.5",
    "flume.shape.points=[[0.0, 0.0], [6.0, 0.0]]",
    f"numerics.particle_spacing={DX}",
    "fluid.sound_speed_coefficient=10",
    'viscosity={kind="laminar_sps"}',
    "run.duration=60",
    "output.snapshot_interval=2.5",
]


def run_tank(treatment: str) -> str:
    """Run the tank with one treatment into RUNS/treatment (single-threaded)."""

    out = RUNS / treatment
    overrides = [*TANK, f"numerics.density_treatment={TREATMENTS[treatment]}"]
    commit = machine((str(PAGE.relative_to(ROOT)), str(FIGURE.relative_to(ROOT))))["commit"]
    sphflume.run(
        ROOT / "cases" / "hydrostatic_tank.toml",
        out,
        overrides=overrides,
        threads=1,
        overwrite=True,
    )
    (out / "script_run.json").write_text(json.dumps({"commit": commit, "overrides": overrides}))
    return treatment


def level(path: Path) -> tuple[float, float]:
    """(time, mean over the inner columns of the highest fluid particle's z)."""
    mesh = meshio.read(path)
    fluid = mesh.point_data["kind"] == 0
    x, z = mesh.points[fluid, 0], mesh.points[fluid, 2]
    inner = (x > INNER[0]) & (x < INNER[1])
    columns = np.floor(x[inner] / DX).astype(int)
    tops = [z[inner][columns == c].max() for c in np.unique(columns)]
    time = float(np.ravel(mesh.field_data.get("TimeValue", [np.nan]))[0])
    return time, float(np.mean(tops))


def measure(treatment: str) -> dict:
    folder = RUNS / treatment
    summary = json.loads((folder / "summary.json").read_text(encoding="utf-8"))
    snapshots = sorted((folder / "snapshots").glob("particles_*.vtu"))
    series = [level(path) for path in snapshots]
    start = series[0][1]
    return {
        "treatment": treatment,
        "commit": json.loads((folder / "script_run.json").read_text())["commit"],
        "wall_s": summary.get("wall_time_s"),
        "series": [(t, z - start) for t, z in series],
    }


def rise_at(series: list[tuple[float, float]], time: float) -> float:
    return min(series, key=lambda point: abs(point[0] - time))[1]


READING_TEXT = """
Reading (2026-12-17, the filters' sums over the fluid alone): with the Shepard filter the
surface of water at rest rises steadily, about 1 mm/s here, 0.06 m by 60 s, while the SPH
volume sum m/rho stays: the filter gives each surface particle the mean density of its
neighbours, all of them below it, so a density (and a pressure) of some depth below the
surface (tests/unit/test_rates.py, test_shepard_filter_raises_the_density_of_the_surface);
that pressure lifts the top row a little, and each filtering, every 30 steps, lifts it
again. The first-order MLS filter reproduces the hydrostatic density exactly up to the
surface, but with the walls out of its sums lowers the level by 0.025 m over the first 40 s
before it levels off; delta-SPH with its hydrostatic correction settles by about a
centimetre and stays. Without any treatment the level holds for 20 s, then the pressure
noise of plain continuity disorders the particles, and the stability monitor stops the run at
51 s (energy growth in a closed tank).
"""
READING = " ".join(READING_TEXT.split())


def page(rows: list[dict]) -> str:
    info = machine((str(PAGE.relative_to(ROOT)), str(FIGURE.relative_to(ROOT))))
    lines = [
        "# Does still water keep its level? (one run per density treatment)",
        "",
        f"Written by `python scripts/still_water_level.py` at commit {info['commit']} on "
        f"{info['cpu']}. " + " ".join(__doc__.split("\n\n")[1].split()),
        "",
        NOT_KEPT,
        "",
        "| density treatment | rise by 20 s (m) | by 40 s (m) | by 60 s (m) | wall time (s) "
        "| commit of the run |",
        "|---|---:|---:|---:|---:|---|",
    ]
    for row in rows:
        rises = " | ".join(f"{rise_at(row['series'], t):+.4f}" for t in (20.0, 40.0, 60.0))
        wall = "-" if row["wall_s"] is None else f"{row['wall_s']:.0f}"
        lines.append(f"| {row['treatment']} | {rises} | {wall} | {row['commit']} |")
    lines += ["", READING, "", f"![level over time]({FIGURE.name})", ""]
    return "\n".join(lines)


def figure(rows: list[dict]) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(7, 3.5))
    for row in rows:
        t, rise = zip(*row["series"], strict=True)
        ax.plot(t, np.array(rise) * 100.0, marker=".", label=row["treatment"])
    ax.set_xlabel("t (s)")
    ax.set_ylabel("rise of the still-water level (cm)")
    ax.set_title(f"Still water, d = 3 m, dx = {DX} m, h = 2 dx, c0 = 10 sqrt(g d)")
    ax.grid(alpha=0.3)
    ax.legend()
    fig.tight_layout()
    save_figure(fig, FIGURE, dpi=110)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--jobs", type=int, default=1)
    parser.add_argument("--treatments", default=",".join(TREATMENTS))
    parser.add_argument("--again", action="store_true", help="rerun the kept runs too")
    args = parser.parse_args()
    treatments = [t.strip() for t in args.treatments.split(",") if t.strip()]
    unknown = sorted(set(treatments) - set(TREATMENTS))
    if unknown:
        parser.error(f"unknown treatments {unknown}; allowed: {', '.join(TREATMENTS)}")
    missing = [t for t in treatments if args.again or not (RUNS / t / "script_run.json").exists()]
    with ProcessPoolExecutor(max_workers=max(1, args.jobs)) as pool:
        for done in pool.map(run_tank, missing):
            print(f"{done}: run", flush=True)
    rows = [measure(t) for t in treatments]
    figure(rows)
    PAGE.write_text(page(rows), encoding="utf-8")
    print(f"wrote {PAGE.relative_to(ROOT)}")
