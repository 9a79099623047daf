"""Does the water keep its volume? The particles' packing over a run, from its snapshots.

Continuity-density WCSPH carries each particle's density; the volume a particle stands for is
m/rho. The water's real extent is set by where the particles are. If they spread apart while
their densities stay (nothing in a density re-initialisation that only averages rho
neighbour to neighbour, as a Shepard filter does, sees a uniform spreading), the water column
grows taller than its mass says: the still-water level rises, and with it the overtopping.
The measure here, at each snapshot, is the packing: the summation density sum_j m_j W(r_ij)
(Wendland C2, h = 2 dx) over the density each particle carries, averaged over fluid
particles in a block of deep water away from the surface and from breaking (the Saville flume:
x = 3.5-6.5 m, z = 0.7-1.8 m), relative to the first snapshot's. A packing of 0.95 means the
water there takes 5 % more room than at rest; over a depth d that lifts the surface by about
0.05 d.

    python scripts/water_swelling.py RUN_FOLDER... [--samples 9]

writes docs/validation/water_swelling.md from the run folders (their snapshots are not in git;
the page names each folder and its commit).
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path

import meshio
import numpy as np

from sphflume.studies.campaign import density_treatment
from sphflume.studies.pages import REPOSITORY
from sphflume.studies.pages.bench import machine
from sphflume.studies.records import NOT_KEPT

ROOT = REPOSITORY

PAGE = ROOT / "docs" / "validation" / "water_swelling.md"
BLOCK = ((3.5, 6.5), (0.7, 1.8))  # x and z of the deep-water block (m)
NEIGHBOURS = ((2.0, 8.0), (-1.0, 5.0))  # the particles that can be within 2h of it
OFFSHORE_DEPTH = 2.5  # m, at the Saville flume's offshore gauge (x = 7 m)
FLUID = 0


def wendland_c2(q: np.ndarray, h: float) -> np.ndarray:
    return (
        np.where(q < 2.0, (1.0 - q / 2.0) ** 4 * (2.0 * q + 1.0), 0.0) * 7.0 / (4.0 * np.pi * h * h)
    )


def packing(path: Path, dx: float) -> tuple[float, float]:
    """(time, mean summation density over carried density) of the block's fluid particles."""
    mesh = meshio.read(path)
    x, z = mesh.points[:, 0], mesh.points[:, 2]
    kind, rho = mesh.point_data["kind"], mesh.point_data["density"]
    # snapshots from before the mass array: the lattice's mass rho0 dx^2 (a constant factor
    # that the ratio to the first snapshot removes)
    mass = mesh.point_data.get("mass", np.full(x.size, 1000.0 * dx * dx))
    (x0, x1), (z0, z1) = NEIGHBOURS
    near = (x > x0) & (x < x1) & (z > z0) & (z < z1)
    (bx0, bx1), (bz0, bz1) = BLOCK
    block = np.flatnonzero((kind == FLUID) & (x > bx0) & (x < bx1) & (z > bz0) & (z < bz1))
    h = 2.0 * dx
    ratios = [
        float(np.sum(mass[near] * wendland_c2(np.hypot(x[near] - x[i], z[near] - z[i]) / h, h)))
        / float(rho[i])
        for i in block
    ]
    return float(np.ravel(mesh.field_data.get("TimeValue", [np.nan]))[0]), float(np.mean(ratios))


def measure(folder: Path, samples: int) -> dict:
    summary = json.loads((folder / "summary.json").read_text(encoding="utf-8"))
    snapshots = sorted((folder / "snapshots").glob("particles_*.vtu"))
    picks = sorted({round(k * (len(snapshots) - 1) / (samples - 1)) for k in range(samples)})
    dx = summary["particle_spacing_m"]
    series = [packing(snapshots[k], dx) for k in picks]
    first = series[0][1]
    records = [folder / name for name in ("script_run.json", "diagnosis_run.json")]
    found = [json.loads(r.read_text())["commit"] for r in records if r.exists()]
    commit = found[0] if found else "not recorded"
    return {
        "folder": str(folder.relative_to(ROOT)) if folder.is_relative_to(ROOT) else str(folder),
        "dx": dx,
        "density_treatment": density_treatment(summary, records, ROOT),
        "t_end": summary["simulated_time_s"],
        "q_star": (summary.get("overtopping") or {}).get("q_star"),
        "commit": commit,
        "series": [(t, p / first) for t, p in series],
    }


READING_TEXT = """
Reading (2026-12-17, the rows above): with the Shepard filter every 30 steps (the shipped
cases' density treatment until then) and its sums over fluid *and wall* particles, the water
swells: 3-6 % by t = 40 s at dx 0.05-0.1 m, 5-14 % by t = 106 s in the 20-wave runs, faster
at the coarser dx; the implied lift of the surface at the offshore depth is 0.09-0.16 m by
40 s and 0.13-0.40 m by 106 s, against a freeboard Rc of 0.5 m (the surface's own rise, from
the particles, is 0.06-0.13 m along the flume between t = 15-35 s and t = 80-104 s in
configuration 1 at dx 0.05, while its SPH volume sum m/rho seaward of the line stays
48.2-48.5 m^2). The first-order MLS filter with the same sums swells as much. With the fluid
alone in the filter's sums (the code since b5345ed) the packing stays within 1.3 % by 40 s,
slightly compacted, as with delta-SPH (within 2 % by 40 s) or no treatment: the walls were
the cause of the swelling. Under waves the dynamic bed's particles are about 1 kg/m^3 denser
than the fluid beside them (1010.0-1010.7 kg/m^3 at x = 3-7 m with the filter against
1009.4-1009.6 with delta-SPH), and the filter averaged that excess into the fluid at each
filtering. The seed paper's set-up (repulsive walls, which never entered the sums) swells
0.3-1.5 % by 40 s. The Q* of the swelling runs are the higher ones (configuration 1, dx 0.1,
waves 2-6: 0.039 with the fluid-only Shepard filter against 0.059 with the walls). The lift
is an estimate (the block is at mid-depth; a uniform swelling over the depth is assumed).
A second defect showed in the 20-wave runs with delta-SPH: the water compacted (packing
1.05 at 64 s, 1.10 at 105 s, the mean surface at x = 3.5-6.5 m 0.17 m lower), and the row
without the drained water's return did not (1.006 at 64 s): each returned particle was put
dx above the top of its own column only and could land closer than dx to a higher neighbour.
Placed dx above the highest particle within dx (since 7f6d79e), the packing with the return
is that without it (the row "return_fixed"). The Shepard rows with the return had both
defects, the swelling partly offset by the compaction.
"""
READING = " ".join(READING_TEXT.split())


def page(rows: list[dict]) -> str:
    info = machine((str(PAGE.relative_to(ROOT)),))
    lines = [
        "# Does the water keep its volume? (the particles' packing over a run)",
        "",
        f"Written by `python scripts/water_swelling.py` at commit {info['commit']} on "
        f"{info['cpu']}. " + " ".join(__doc__.split("\n\n")[1].split()),
        "",
        NOT_KEPT,
        "",
        "| run | dx (m) | density treatment | simulated (s) "
        "| packing at mid-run | at the end | surface lift at d = 2.5 m implied (m) | Q* "
        "| commit |",
        "|---|---:|---|---:|---:|---:|---:|---:|---|",
    ]
    for row in rows:
        series = row["series"]
        mid, end = series[len(series) // 2][1], series[-1][1]
        lift = (1.0 / end - 1.0) * OFFSHORE_DEPTH
        q = "-" if row["q_star"] is None else f"{row['q_star']:.4f}"
        lines.append(
            f"| `{row['folder']}` | {row['dx']:g} | {row['density_treatment']} | "
            f"{row['t_end']:.1f} | {mid:.4f} | {end:.4f} | "
            f"{lift:+.3f} | {q} | {row['commit']} |"
        )
    lines += ["", READING, "", "Packing over time (t s: packing):", ""]
    for row in rows:
        points = ", ".join(f"{t:.0f}: {p:.4f}" for t, p in row["series"])
        lines.append(f"- `{row['folder']}`: {points}")
    lines.append("")
    return "\n".join(lines)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("folders", nargs="+", type=Path)
    parser.add_argument("--samples", type=int, default=9)
    args = parser.parse_args()
    rows = []
    for folder in args.folders:
        if not (folder / "summary.json").exists() or not (folder / "snapshots").is_dir():
            print(f"{folder}: no summary.json or snapshots, skipped", flush=True)
            continue
        rows.append(measure(folder.resolve(), args.samples))
        print(f"{folder}: end packing {rows[-1]['series'][-1][1]:.4f}", flush=True)
    PAGE.write_text(page(rows), encoding="utf-8")
    print(f"wrote {PAGE.relative_to(ROOT)}")
