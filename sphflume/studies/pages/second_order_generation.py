"""Second-order generation, measured: the free second harmonic along a flat flume.

The flume (tests/data/second_order_flume.toml): d = 0.4 m, T = 1.951 s (kd = 0.70, L = 3.59 m),
H = 0.08 m (H/d = 0.2, Ursell number 16), 13 m of flat bed then a 1:10 beach, dx = 0.02 m;
14 gauges every 0.5 m from x = 0.5 to 7 m (the bound and free second harmonics beat over
6.4 m). Two runs: the piston at first order (Biesel) and at second order (Madsen 1971). At each
gauge the first and second harmonics are fitted over four periods, t = 12-19.8 s, after the
slow free harmonic (group velocity 0.86 m/s) has passed the last gauge and before the beach's
reflection is back; the second harmonic along x is then split into its bound part (wavenumber
2k, k measured from the first harmonic's phase) and its free part (k_2 of linear dispersion at
2 omega), sphflume.analysis.harmonics. Asked (issue 15): the free amplitude falls by at
least 70 % at second order.

    python scripts/second_order_generation.py [--threads 1] [--jobs 2]  # into runs/second_order
    python scripts/second_order_generation.py --collect   # the page from the runs

writes docs/validation/second_order_generation.md and its figure.
"""

from __future__ import annotations

import json
import math
import sys
from pathlib import Path

import numpy as np

import sphflume
from sphflume.analysis.harmonics import SecondHarmonic, harmonic_amplitudes, second_harmonic_along
from sphflume.studies.campaign import page_header, run_recorded, run_then_write
from sphflume.studies.pages import REPOSITORY
from sphflume.studies.records import NOT_KEPT, save_figure
from sphflume.wavemaker.theory import (
    bound_second_harmonic,
    piston_height_to_stroke,
    second_order_displacement,
    wavenumber,
)

ROOT = REPOSITORY

CASE = ROOT / "tests" / "data" / "second_order_flume.toml"
OUT = ROOT / "runs" / "second_order"
PAGE = ROOT / "docs" / "validation" / "second_order_generation.md"
FIGURE = PAGE.with_suffix(".png")
WINDOW = (12.0, 12.0 + 4 * 1.951)
ORDERS = (1, 2)


def flume() -> dict:
    setup = sphflume.setup(CASE)
    depth = setup.profile.water_depth_at(setup.profile.x_start)
    wavemaker = setup.case.wavemaker
    return {
        "g": setup.g,
        "depth": depth,
        "period": wavemaker.period,
        "height": wavemaker.wave_height,
        "gauges": [(g.name, g.x) for g in setup.case.gauges],
    }


def run(order: int, threads: int) -> str:
    out = OUT / f"order{order}"
    if (out / "summary.json").exists():
        return f"order {order}: done earlier"
    command = [sys.executable, "-m", "sphflume", "run", str(CASE), "--out", str(out)]
    command += ["--threads", str(threads), "--set", f"wavemaker.order={order}", "--overwrite"]
    code = run_recorded(command, out, OUT / f"order{order}.log", ROOT)
    return f"order {order}: exit {code}"


def analyse(folder: Path, numbers: dict | None = None) -> SecondHarmonic:
    """The bound and free second harmonics of a run of the flume."""
    numbers = numbers or flume()
    data = np.genfromtxt(folder / "gauges.csv", names=True, delimiter=",")
    names, x = zip(*numbers["gauges"], strict=True)
    omega = 2.0 * math.pi / numbers["period"]
    records = [data[name] for name in names]
    return second_harmonic_along(
        data["t"], records, np.array(x), omega, WINDOW, numbers["depth"], numbers["g"]
    )


def expected(numbers: dict) -> dict:
    """Second-order theory: the bound harmonic, and the free one a first-order paddle makes
    (the wave Madsen's displacement a2 would make, of height m1(k_2 d) 2 a2)."""
    H, T, d, g = numbers["height"], numbers["period"], numbers["depth"], numbers["g"]
    k, k2 = wavenumber(T, d, g), wavenumber(T / 2, d, g)
    a2 = second_order_displacement(H, k, d)
    return {
        "k": k,
        "k2": k2,
        "a2": a2,
        "bound": bound_second_harmonic(H, k, d),
        "free": abs(a2) * piston_height_to_stroke(k2, d),
    }


def figure(splits: dict[int, SecondHarmonic], numbers: dict) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    omega = 2.0 * math.pi / numbers["period"]
    names, x = zip(*numbers["gauges"], strict=True)
    fine = np.linspace(min(x), max(x), 200)
    fig, ax = plt.subplots(figsize=(7, 3.6))
    for order, colour in zip(ORDERS, ("tab:red", "tab:blue"), strict=True):
        data = np.genfromtxt(OUT / f"order{order}" / "gauges.csv", names=True, delimiter=",")
        measured = [abs(harmonic_amplitudes(data["t"], data[n], omega, WINDOW)[1]) for n in names]
        s = splits[order]
        fit = np.abs(s.bound * np.exp(-2j * s.k * fine) + s.free * np.exp(-1j * s.k_free * fine))
        ax.plot(
            np.array(x), 1e3 * np.array(measured), "o", color=colour, label=f"order {order}: gauges"
        )
        ax.plot(
            fine,
            1e3 * fit,
            "-",
            color=colour,
            label=f"order {order}: bound {1e3 * abs(s.bound):.1f} mm + free "
            f"{1e3 * abs(s.free):.1f} mm",
        )
    ax.axhline(
        1e3 * expected(numbers)["bound"], color="grey", ls=":", label="bound harmonic, Stokes"
    )
    ax.set_xlabel("x from the paddle (m)")
    ax.set_ylabel("second-harmonic amplitude (mm)")
    ax.legend(fontsize=7, loc="upper right")
    ax.set_title("Second harmonic along the flume, t = 12-19.8 s", fontsize=9)
    fig.tight_layout()
    save_figure(fig, FIGURE)
    plt.close(fig)


def page() -> str:
    numbers = flume()
    theory = expected(numbers)
    splits = {order: analyse(OUT / f"order{order}", numbers) for order in ORDERS}
    title = "Second-order generation at the piston (issue 15)"
    lines = [
        *page_header(title, "second_order_generation.py", __doc__),
        NOT_KEPT,
        "",
        "| run | commit | steps | wall time (s) | threads | status |",
        "|---|---|---|---|---|---|",
    ]
    for order in ORDERS:
        folder = OUT / f"order{order}"
        s = json.loads((folder / "summary.json").read_text())
        commit = json.loads((folder / "script_run.json").read_text())["commit"]
        lines.append(
            f"| order {order} | {commit} | {s['steps']:,} | {s['wall_time_s']:.0f} | "
            f"{s['threads']} | {s['status']} |"
        )
    lines += [
        "",
        "| | first harmonic mean amplitude (m) | k measured (1/m) | bound harmonic (m) | "
        "free harmonic (m) | rms misfit (m) |",
        "|---|---|---|---|---|---|",
        f"| theory (Stokes; the free wave of a first-order paddle) | {numbers['height'] / 2:.4f}"
        f" | {theory['k']:.4f} (linear) | {theory['bound']:.5f} | {theory['free']:.5f} "
        "(order 1), 0 (order 2) | |",
    ]
    for order in ORDERS:
        s = splits[order]
        lines.append(
            f"| order {order} | {s.first_amplitude:.4f} | {s.k:.4f} | {abs(s.bound):.5f} | "
            f"{abs(s.free):.5f} | {s.residual:.5f} |"
        )
    fall = 1.0 - abs(splits[2].free) / abs(splits[1].free)
    lines += [
        "",
        f"The free second harmonic falls by {fall:.0%} at second order; asked: at least 70 %: "
        f"{'met' if fall >= 0.7 else 'NOT met'}. The free wave's wavenumber k_2 = "
        f"{theory['k2']:.4f} 1/m; Madsen's displacement a2 = {theory['a2'] * 1e3:.2f} mm.",
        "",
        f"![second harmonic along the flume]({FIGURE.name})",
        "",
    ]
    figure(splits, numbers)
    return "\n".join(lines)


def main() -> None:
    run_then_write(__doc__.split("\n\n")[0], ORDERS, run, PAGE, page, ROOT)
