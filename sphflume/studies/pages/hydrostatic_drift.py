"""Long-term drift of water at rest: the hydrostatic tank held for 30 s (or --duration).

Runs cases/hydrostatic_tank.toml (1 m deep, 1 m long, dx = 0.05 m) with a gauge at mid-tank and
a pressure probe on the bed, then reads every snapshot and reports over time: the largest fluid
speed against sqrt(g H), the bed pressure against rho0 g H (mean of the fluid particles within
1.5 dx of the bed, each extrapolated to the bed with the hydrostatic gradient), the mid-tank
free-surface level, the largest |rho/rho0 - 1| and the fluid's kinetic + potential energy against
its start. Writes a Markdown table (and a PNG with --plot) with machine, date and commit.

    python scripts/hydrostatic_drift.py --out runs/hydrostatic_30s --markdown drift.md --plot
"""

from __future__ import annotations

import argparse
import datetime
import json
import math
import platform
import subprocess
import tomllib
from pathlib import Path
from types import SimpleNamespace

import meshio
import numpy as np
import tomli_w

import sphflume
from sphflume.output.series import CsvSeries
from sphflume.output.vtu import read_pvd
from sphflume.simulation.stability import fluid_energy
from sphflume.studies.pages import REPOSITORY
from sphflume.studies.records import save_figure

ROOT = REPOSITORY

CASE = ROOT / "cases" / "hydrostatic_tank.toml"


def tank_case(duration: float) -> dict:
    case = tomllib.loads(CASE.read_text())
    case["gauges"] = [{"name": "mid", "x": 0.5}]
    case["pressure_probes"] = [{"name": "bed", "x": 0.5, "z": 0.0}]
    case["output"] = {"snapshot_interval": 1.0, "probe_interval": 0.05}
    case["run"] = {"duration": duration}
    return case


def snapshot_rows(out: Path, case: dict) -> list[dict]:
    fluid_case = case["fluid"]
    rho0 = fluid_case.get("density", 1000.0)
    g = fluid_case.get("gravity", 9.81)
    depth = case["flume"]["water_depth"]
    dx = case["numerics"]["particle_spacing"]
    rows, energy0 = [], None
    for entry in read_pvd(out / "particles.pvd"):
        mesh = meshio.read(out / entry.file)
        x, z = mesh.points[:, 0], mesh.points[:, 2]
        u, w = mesh.point_data["velocity"][:, 0], mesh.point_data["velocity"][:, 2]
        rho, p, kind = (mesh.point_data[k] for k in ("density", "pressure", "kind"))
        fluid = kind == 0
        m = np.full(x.size, rho0 * dx * dx)
        particles = SimpleNamespace(kind=kind, m=m, u=u, w=w, z=z)
        energy = fluid_energy(particles, g)
        energy0 = energy if energy0 is None else energy0
        bed = fluid & (z < 1.5 * dx)
        rows.append(
            {
                "t": entry.time,
                "speed": float(np.hypot(u[fluid], w[fluid]).max()) / math.sqrt(g * depth),
                "bed_pressure": float(np.mean(p[bed] + rho0 * g * z[bed])) / (rho0 * g * depth),
                "density_error": float(np.abs(rho[fluid] / rho0 - 1.0).max()),
                "energy_change": (energy - energy0) / (m[fluid].sum() * g * depth),
                "x_range": (float(x[fluid].min()), float(x[fluid].max())),
            }
        )
    return rows


def markdown(rows: list[dict], gauge: np.ndarray, summary: dict, command: str) -> str:
    commit = subprocess.run(
        ["git", "rev-parse", "--short", "HEAD"], cwd=ROOT, capture_output=True, text=True
    ).stdout.strip()
    lines = [
        f"Hydrostatic tank, {summary['simulated_time_s']:g} s: dx = "
        f"{summary['particle_spacing_m']:g} m, {summary['particles']['total']} particles, "
        f"{summary['steps']:,} steps in {summary['wall_time_s']:.0f} s on "
        f"{summary['threads']} thread(s); {platform.processor() or platform.machine()}, "
        f"{datetime.date.today()}, commit {commit}; `{command}`.",
        "",
        "| t (s) | max speed / sqrt(gH) | bed pressure / rho0 g H | max abs(rho/rho0 - 1) "
        "| energy change / M g H | mid-tank level (m) |",
        "|---|---|---|---|---|---|",
    ]
    times, levels = gauge[:, 0], gauge[:, 1]
    for row in rows:
        level = levels[np.argmin(np.abs(times - row["t"]))]
        lines.append(
            f"| {row['t']:g} | {row['speed']:.2e} | {row['bed_pressure']:.4f} | "
            f"{row['density_error']:.2e} | {row['energy_change']:+.2e} | {level:+.4f} |"
        )
    return "\n".join(lines) + "\n"


def plot(rows: list[dict], gauge: np.ndarray, path: Path) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    t = [r["t"] for r in rows]
    fig, axes = plt.subplots(3, 1, figsize=(7, 7), sharex=True)
    axes[0].semilogy(t, [max(r["speed"], 1e-8) for r in rows], "o-")
    axes[0].set_ylabel("max speed / sqrt(gH)")
    axes[1].plot(t, [r["bed_pressure"] for r in rows], "o-")
    axes[1].set_ylabel("bed p / rho0 g H")
    axes[2].plot(gauge[:, 0], gauge[:, 1] * 1000.0)
    axes[2].set_ylabel("mid-tank level (mm)")
    axes[2].set_xlabel("t (s)")
    for ax in axes:
        ax.grid(True, alpha=0.3)
    fig.tight_layout()
    save_figure(fig, path)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--duration", type=float, default=30.0)
    parser.add_argument("--out", type=Path, default=Path("runs/hydrostatic_drift"))
    parser.add_argument("--threads", type=int, default=None)
    parser.add_argument("--markdown", type=Path, default=None)
    parser.add_argument("--plot", action="store_true", help="also write OUT/drift.png")
    parser.add_argument("--resume", action="store_true", help="continue an interrupted run")
    parser.add_argument("--set", action="append", default=[], metavar="KEY=VALUE")
    args = parser.parse_args()
    args.out.mkdir(parents=True, exist_ok=True)
    case = tank_case(args.duration)
    case_path = args.out / "hydrostatic_drift.toml"
    case_path.write_text(tomli_w.dumps(case))
    result = sphflume.run(
        case_path,
        args.out,
        overrides=args.set,
        threads=args.threads,
        overwrite=not args.resume,
        resume=args.resume,
    )
    rows = snapshot_rows(args.out, case)
    gauge = CsvSeries.load(args.out / "gauges.csv").to_array()
    command = " ".join(["python scripts/hydrostatic_drift.py", *(f"--set {o}" for o in args.set)])
    text = markdown(rows, gauge, result.summary, command)
    print(text)
    if args.markdown:
        args.markdown.write_text(text)
    if args.plot:
        plot(rows, gauge, args.out / "drift.png")
    print(json.dumps(result.summary["stability"]))
