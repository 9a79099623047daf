"""Numerical damping of a standing wave in a closed tank: a cheap stand-in for the flat flume.

The tank is one wavelength of the flat flume's wave long (d = 0.4 m, T = 1.2 s, L = 1.94 m,
kd = 1.30; ``--wave-period`` makes it another's, ``--wavelengths`` several) and starts with the
linear-theory velocity of its standing mode (see :mod:`sphflume.studies.standing_wave`).
Reports the mode's amplitude at each half period (from the velocity field's projection on the
mode), the decay per period of a log-linear fit and the period against linear theory. A run at
dx = 0.02 m takes half a minute on one thread.

It also reports where the fluid has settled against the dynamic walls at the end (the lattice
starts it 0.5 dx from each wall's surface and from the bed) and the period linear theory gives
for the fluid's settled length and depth: how much of the period's error a fluid standing off
the walls explains.

    python scripts/sloshing_decay.py --set numerics.kernel=quadratic --periods 3
"""

from __future__ import annotations

import argparse
import json
import math
import time

import numba
import numpy as np

from sphflume.build.setup import build_setup
from sphflume.case.io import validate_case
from sphflume.studies.standing_wave import (
    FLUID,
    mode_frequency,
    peaks,
    run_standing_wave,
    tank_case,
)
from sphflume.wavemaker.theory import wavenumber

DEPTH, PERIOD = 0.4, 1.2


def parse_value(text: str):
    try:
        return json.loads(text)
    except json.JSONDecodeError:
        return text


def settled_gaps(particles, dx: float, mode, length: float) -> tuple[float, float]:
    """Mean gap (in dx) between the fluid's end particles and the end walls' surfaces (over the
    rows below the surface's reach), and between the bed and the lowest particles (over the
    columns away from the walls)."""
    fluid = particles.kind == FLUID
    x, z = particles.x[fluid], particles.z[fluid]
    bed = mode.still_water_level - mode.depth
    rows = np.floor((z - bed) / dx).astype(int)
    below_reach = int((mode.depth - 3.0 * mode.amplitude) / dx) - 1  # whole rows only
    submerged = [r for r in np.unique(rows) if r < below_reach]
    ends = [(x[rows == r].min(), length - x[rows == r].max()) for r in submerged]
    columns = np.floor(x / dx).astype(int)
    inner = (columns >= int(0.15 * length / dx)) & (columns < int(0.85 * length / dx))
    lowest = [z[columns == c].min() for c in np.unique(columns[inner])]
    return float(np.mean(ends)) / dx, (float(np.mean(lowest)) - bed) / dx


def measure(
    dx: float,
    depth: float,
    amplitude: float,
    periods: float,
    overrides: dict,
    wave_period: float = PERIOD,
    wavelengths: int = 1,
) -> dict:
    wavelength = 2.0 * math.pi / wavenumber(wave_period, depth)
    case = tank_case(dx, depth, wavelength, amplitude, overrides, wavelengths)
    setup = build_setup(validate_case(case))
    started = time.perf_counter()
    mode, times, modal, model = run_standing_wave(
        setup, amplitude, periods, wavelengths=wavelengths
    )
    wall = time.perf_counter() - started
    found = peaks(times, modal, 0.5 * mode.period)
    result = {
        "dx": dx,
        "depth": depth,
        "amplitude": amplitude,
        "overrides": overrides,
        "particles": int(model.particles.x.size),
        "steps": model.steps,
        "wall_s": round(wall, 1),
        "period_theory": round(mode.period, 4),
        "amplitude_at_half_periods": [round(float(a), 4) for a in found[:, 1]],
    }
    length = wavelengths * 2.0 * math.pi / mode.k
    result.update(tank_length=round(length, 4), wavelengths=wavelengths)
    end_gap, bed_gap = settled_gaps(model.particles, dx, mode, length)
    settled_length = length - 2.0 * (end_gap - 0.5) * dx
    settled_depth = mode.depth - (bed_gap - 0.5) * dx
    settled = mode_frequency(settled_length / wavelengths, settled_depth, setup.g)
    result.update(
        end_gap_dx=round(end_gap, 2),
        bed_gap_dx=round(bed_gap, 2),
        period_error_from_settled_fluid=round(mode.omega / settled - 1.0, 4),
    )
    if found.shape[0] >= 2:
        period = 2.0 * float(np.mean(np.diff(found[:, 0])))
        rate = np.polyfit(found[:, 0], np.log(found[:, 1]), 1)[0]
        result.update(
            period=round(period, 4),
            period_error=round(period / mode.period - 1.0, 4),
            decay_per_period=round(1.0 - math.exp(rate * period), 4),
        )
    return result


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--dx", type=float, default=0.02)
    parser.add_argument("--depth", type=float, default=DEPTH)
    parser.add_argument("--amplitude", type=float, default=0.03)
    parser.add_argument(
        "--wave-period", type=float, default=PERIOD, help="the tank is one wavelength of it long"
    )
    parser.add_argument(
        "--wavelengths", type=int, default=1, help="whole wavelengths of the mode in the tank"
    )
    parser.add_argument("--periods", type=float, default=3.0)
    parser.add_argument("--set", action="append", default=[], metavar="KEY=VALUE")
    parser.add_argument("--threads", type=int, default=1)
    args = parser.parse_args()
    numba.set_num_threads(args.threads)
    overrides = {}
    for item in args.set:
        key, _, value = item.partition("=")
        overrides[key] = parse_value(value)
    print(
        json.dumps(
            measure(
                args.dx,
                args.depth,
                args.amplitude,
                args.periods,
                overrides,
                args.wave_period,
                args.wavelengths,
            )
        )
    )
