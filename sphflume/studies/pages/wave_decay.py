"""Wave-height decay along a flat flume, per wavelength, at several resolutions H/dx.

Runs a piston-made regular wave (d = 0.4 m, T = 1.2 s, L = 1.94 m, H = 0.08 m) along a flat flume
6 L long with gauges every wavelength from 1 L to 4 L, for each particle spacing given, with the
case's default physics (or a --set override). The height at each gauge is the mean zero-crossing
height of the waves that pass it after the ramp and before the wave reflected at the end wall
returns; the decay per wavelength is the slope of a straight-line fit of H/H_target against x/L.
Writes a Markdown table (and a PNG plot with --plot) with the machine and commit.

    python scripts/wave_decay.py --dx 0.04 0.02 0.0133 --out runs/wave_decay
"""

from __future__ import annotations

import argparse
import json
import math
import platform
import subprocess
from pathlib import Path

import numpy as np

import sphflume
from sphflume.analysis.harmonics import harmonic_amplitudes
from sphflume.analysis.waves import zero_crossing_statistics
from sphflume.case.io import validate_case
from sphflume.wavemaker.theory import wavenumber

DEPTH, PERIOD, HEIGHT = 0.4, 1.2, 0.08
WAVELENGTHS = 6
PRESSURE_AT = (1, 2, 3)  # wavelengths from the paddle


def flume_case(dx: float, extra: dict) -> dict:
    k = wavenumber(PERIOD, DEPTH)
    L = 2 * math.pi / k
    length = WAVELENGTHS * L
    case = {
        "case": {"name": f"wave_decay_dx{dx:g}", "description": "flat-flume wave decay study"},
        "flume": {
            "water_depth": DEPTH,
            "wall_height": 0.7,
            "shape": {"kind": "polyline", "points": [[0.0, 0.0], [length, 0.0]]},
        },
        "numerics": {"particle_spacing": dx},
        "wavemaker": {
            "kind": "piston",
            "wave_height": HEIGHT,
            "period": PERIOD,
            "ramp_periods": 1.0,
        },
        "gauges": [{"name": f"L{n}", "x": n * L} for n in range(1, 5)],
        # at mid-depth under the gauges at 1-3 L: the wave's height from its pressure, which
        # does not go through the free surface a gauge reads (the particles' volumes)
        "pressure_probes": [
            {"name": f"p{n}", "x": round(n * L, 4), "z": DEPTH / 2} for n in PRESSURE_AT
        ],
        "output": {"snapshot_interval": 2.0, "probe_interval": 0.01},
        "run": {"duration": 0.0},
    }
    group = _group_velocity(k)
    # the reflection from the end wall returns to the 4 L gauge at (length + 2 L) / c_g
    case["run"]["duration"] = round((length + 2 * L) / group, 2)
    for key, value in extra.items():
        node = case
        *parents, last = key.split(".")
        for part in parents:
            node = node.setdefault(part, {})
        node[last] = value
    return case


def _group_velocity(k: float) -> float:
    omega = 2 * math.pi / PERIOD
    return 0.5 * (omega / k) * (1 + 2 * k * DEPTH / math.sinh(2 * k * DEPTH))


def measure(out: Path, case: dict) -> dict:
    data = np.loadtxt(out / "gauges.csv", delimiter=",", skiprows=1)
    pressure = _pressure(out)
    k = wavenumber(PERIOD, DEPTH)
    L = 2 * math.pi / k
    group = _group_velocity(k)
    length = case["flume"]["shape"]["points"][1][0]
    omega = 2 * math.pi / PERIOD
    # linear theory: the first harmonic of the pressure at mid-depth over that of the surface
    pressure_per_eta = 1000.0 * 9.81 * math.cosh(k * DEPTH / 2) / math.cosh(k * DEPTH)
    rows = []
    for n, column in enumerate(range(1, data.shape[1]), start=1):
        x = n * L
        start = x / group + 2.0 * PERIOD  # the wave train's front and the ramp have passed
        end = (2 * length - x) / group  # the reflection arrives
        stats = zero_crossing_statistics(data[:, 0], data[:, column], start, end)
        span = (start, start + PERIOD * math.floor((end - start) / PERIOD))
        first = 2 * abs(harmonic_amplitudes(data[:, 0], data[:, column], omega, span, 3)[0])
        row = {"x_over_L": n, "H": stats.height, "T": stats.period, "waves": stats.waves}
        row["H1_gauge"] = first
        if pressure is not None and n in PRESSURE_AT:
            p = harmonic_amplitudes(pressure[:, 0], pressure[:, PRESSURE_AT.index(n) + 1],
                                    omega, span, 3)  # fmt: skip
            row["H1_pressure"] = 2 * abs(p[0]) / pressure_per_eta
        rows.append(row)
    ratio = np.array([r["H"] / HEIGHT for r in rows])
    xs = np.array([r["x_over_L"] for r in rows])
    good = np.isfinite(ratio)
    slope = float(np.polyfit(xs[good], ratio[good], 1)[0]) if good.sum() >= 2 else math.nan
    return {"gauges": rows, "decay_per_wavelength": slope}


def _pressure(out: Path) -> np.ndarray | None:
    """The mid-depth probes' series (runs from before they were added have none)."""
    path = out / "pressure.csv"
    return np.loadtxt(path, delimiter=",", skiprows=1) if path.exists() else None


def _ratios(rows: list[dict], key: str) -> str:
    return ", ".join(f"{r[key] / HEIGHT:.3f}" for r in rows if key in r)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--dx", type=float, nargs="+", default=[0.04, 0.02, 0.0133])
    parser.add_argument("--out", type=Path, default=Path("runs/wave_decay"))
    parser.add_argument("--set", action="append", default=[], metavar="KEY=VALUE")
    parser.add_argument("--threads", type=int, default=None)
    parser.add_argument("--plot", action="store_true")
    parser.add_argument(
        "--measure", action="store_true", help="measure the runs in --out again, run nothing"
    )
    args = parser.parse_args()
    extra = {}
    for item in args.set:
        key, _, value = item.partition("=")
        extra[key] = json.loads(value) if value[:1] in "[{0123456789-.tf" else value
    results = []
    # the code the runs use: HEAD when they start (later commits would be misattributed;
    # with --measure, the runs' own commit is the one their table was written at)
    commit = subprocess.run(
        ["git", "rev-parse", "--short", "HEAD"], capture_output=True, text=True
    ).stdout.strip()
    for dx in args.dx:
        case = flume_case(dx, extra)
        out = args.out / f"dx{dx:g}"
        if args.measure:
            summary = json.loads((out / "summary.json").read_text(encoding="utf-8"))
        else:
            summary = sphflume.run(
                validate_case(case), out, threads=args.threads, overwrite=True
            ).summary
        result = measure(out, case)
        result.update(
            dx=dx,
            H_over_dx=HEIGHT / dx,
            wall_s=summary["wall_time_s"],
            particles=summary["particles"]["total"],
            status=summary["status"],
        )
        results.append(result)
        print(json.dumps(result))
    lines = [
        f"Wave-height decay, flat flume d = {DEPTH} m, T = {PERIOD} s, H = {HEIGHT} m "
        f"(machine: {platform.processor() or platform.machine()}, commit {commit}"
        + (", measured again there from runs made earlier" if args.measure else "")
        + "):",
        "",
        "| dx (m) | H/dx | particles | H/H_target at 1L, 2L, 3L, 4L | decay per L | "
        "first harmonic 2 a1 / H at 1-4 L | 2 a1 / H from the pressure at mid-depth, 1-3 L "
        "| wall (s) |",
        "|---|---|---|---|---|---|---|---|",
    ]
    for r in results:
        lines.append(
            f"| {r['dx']:g} | {r['H_over_dx']:.1f} | {r['particles']} | "
            f"{_ratios(r['gauges'], 'H')} | {r['decay_per_wavelength']:+.3f} | "
            f"{_ratios(r['gauges'], 'H1_gauge')} | {_ratios(r['gauges'], 'H1_pressure')} | "
            f"{r['wall_s']:.0f} |"
        )
    table = "\n".join(lines)
    print(table)
    args.out.mkdir(parents=True, exist_ok=True)
    (args.out / "wave_decay.md").write_text(table + "\n")
    if args.plot:
        import matplotlib

        matplotlib.use("Agg")
        import matplotlib.pyplot as plt

        fig, ax = plt.subplots(figsize=(6, 4))
        for r in results:
            xs = [g["x_over_L"] for g in r["gauges"]]
            ax.plot(
                xs,
                [g["H"] / HEIGHT for g in r["gauges"]],
                "o-",
                label=f"H/dx = {r['H_over_dx']:.1f}",
            )
        ax.axhline(1.0, color="k", lw=0.8)
        ax.set_xlabel("distance from the paddle x/L")
        ax.set_ylabel("H / H_target (Biesel)")
        ax.legend()
        fig.tight_layout()
        fig.savefig(args.out / "wave_decay.png", dpi=120)
