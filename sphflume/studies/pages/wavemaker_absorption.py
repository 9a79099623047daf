"""Active absorption at the piston, measured: the two tests of issue 15 in a flat flume.

The flume (tests/data/absorption_flume.toml): d = 0.4 m, T = 1.2 s (L = 1.94 m, kd = 1.30),
H = 0.04 m, 4 m long (2.06 L) with a vertical end wall, dx = 0.02 m (5,108 particles).

1. Energy left: 5 waves (ramped up and down over a period each), then the target is still
   water. The wave energy in the flume over the last period (snapshots every 0.2 s), at the
   time the last reflection has reached the paddle plus 3 L/c_g (18.6 s), with active
   absorption against the paddle held still (absorption "none": after the train its target
   is zero), measured from the free surface (the waves alone) and as twice the fluid's
   kinetic energy (which counts any motion). Asked: at most 10 %.
2. Continuous generation over 20 periods: the wave height per period at x = 1.0 m (half a
   wavelength from the paddle), with and without absorption. Asked: with absorption within
   10 % of the target for every period after the ramp.

    python scripts/wavemaker_absorption.py [--threads 1] [--jobs 2]   # runs into runs/absorption
    python scripts/wavemaker_absorption.py --collect                  # the page from the runs

writes docs/validation/wavemaker_absorption.md.
"""

from __future__ import annotations

import json
import sys
from pathlib import Path

import meshio
import numpy as np

import sphflume
from sphflume.analysis.reflection import (
    ArrayGeometry,
    RegularSplit,
    harmonics_for,
    split_regular,
)
from sphflume.studies.campaign import (
    array_gauge_name,
    gauges_override,
    run_recorded,
    run_then_write,
)
from sphflume.studies.pages import REPOSITORY
from sphflume.studies.pages.bench import machine
from sphflume.studies.records import NOT_KEPT
from sphflume.wavemaker.theory import wavenumber

ROOT = REPOSITORY

CASE = ROOT / "tests" / "data" / "absorption_flume.toml"
OUT = ROOT / "runs" / "absorption"
PAGE = ROOT / "docs" / "validation" / "wavemaker_absorption.md"
# the flume's numbers, from its case file
_SETUP = sphflume.setup(CASE)
G, T, H = _SETUP.g, _SETUP.case.wavemaker.period, _SETUP.case.wavemaker.wave_height
DEPTH = _SETUP.profile.water_depth_at(_SETUP.profile.x_start)
FLUME_LENGTH = _SETUP.profile.x_end - _SETUP.profile.x_start
GAUGE_X = next(g.x for g in _SETUP.case.gauges if g.name == "offshore")
SURFACE_START = 0.3  # m from the paddle's rest position: its travel is under 0.1 m
TRAIN = ("--set", "wavemaker.periods=5", "--set", "run.duration=18.6")
# the continuous runs' gauge array for the incident/reflected split around the offshore gauge
# (x = 1 m): spacings of 0.2-0.5 m, L/10 to L/4, the widest pair short of L/2
ARRAY_X = (0.5, 0.75, 1.2, 1.4)
ARRAY = ("offshore", *(array_gauge_name(x) for x in ARRAY_X))
CONTINUOUS = ("--set", gauges_override(list(zip(ARRAY, (GAUGE_X, *ARRAY_X), strict=True))))
RUNS = {
    "train_none": ('"none"', TRAIN),
    "train_active": ('"active"', TRAIN),
    "continuous_none": ('"none"', CONTINUOUS),
    "continuous_active": ('"active"', CONTINUOUS),
}


def run(name: str, threads: int) -> str:
    absorption, extra = RUNS[name]
    out = OUT / name
    if (out / "summary.json").exists():
        return f"{name}: done earlier"
    command = [sys.executable, "-m", "sphflume", "run", str(CASE), "--out", str(out)]
    command += ["--threads", str(threads), "--set", f"wavemaker.absorption={absorption}"]
    command += [*extra, "--overwrite"]
    code = run_recorded(command, out, OUT / f"{name}.log", ROOT)
    return f"{name}: exit {code}"


def _frames(folder: Path):
    """(t, mesh) of each snapshot of a run, in time order."""
    for path in sorted((folder / "snapshots").glob("particles_*.vtu")):
        mesh = meshio.read(path)
        yield float(np.asarray(mesh.field_data["TimeValue"]).ravel()[0]), mesh


def _last_period(times: list[float], values: list) -> np.ndarray:
    times = np.array(times)
    return np.array(values)[times > times[-1] - T - 1e-9]


def wave_energy(folder: Path, x_max: float = np.inf) -> tuple[float, float]:
    """(t, wave energy) at the end of a run, J per metre of width: twice the fluid's mean
    kinetic energy over the last period (linear waves share their energy equally between
    kinetic and potential), of the fluid at x < ``x_max``. It counts a current and the
    particles' noise as well; see surface_wave_energy."""
    times, kinetic = [], []
    for t, mesh in _frames(folder):
        inside = (mesh.point_data["kind"] == 0) & (mesh.points[:, 0] < x_max)
        u = mesh.point_data["velocity"][inside]
        m = mesh.point_data["mass"][inside]
        times.append(t)
        kinetic.append(float(np.sum(0.5 * m * (u[:, 0] ** 2 + u[:, 2] ** 2))))
    return times[-1], 2.0 * float(_last_period(times, kinetic).mean())


def surface_wave_energy(folder: Path) -> float:
    """The wave energy at the end of a run from the free surface alone, J per metre of width:
    rho g times the integral along the flume of the variance of eta over the last period
    (potential and kinetic energy together, for linear waves). Each column's own mean over
    the period is removed, so a level raised or lowered by the paddle's offset does not count,
    and nor does a current or the particles' noise, which the kinetic energy includes. The
    columns (2 dx wide; eta = the highest fluid particle + dx/2) run from SURFACE_START, past
    the paddle's travel and its near field (the evanescent modes fall off over d/pi), to a
    column short of the end wall."""
    dx = _SETUP.dx
    start = _SETUP.profile.x_start + SURFACE_START
    edges = np.arange(start, _SETUP.profile.x_end - dx, 2.0 * dx)
    times, surfaces = [], []
    for t, mesh in _frames(folder):
        fluid = mesh.point_data["kind"] == 0
        column = np.digitize(mesh.points[fluid, 0], edges) - 1
        z = mesh.points[fluid, 2]
        top = np.full(len(edges) - 1, -np.inf)
        inside = (column >= 0) & (column < len(top))
        np.maximum.at(top, column[inside], z[inside])
        times.append(t)
        surfaces.append(top + 0.5 * dx)
    last = _last_period(times, surfaces)
    variance = ((last - last.mean(axis=0)) ** 2).mean(axis=0)
    return float(_SETUP.case.fluid.density * G * variance.sum() * 2.0 * dx)


def period_heights(folder: Path, gauge: str = "offshore") -> list[float]:
    data = np.genfromtxt(folder / "gauges.csv", names=True, delimiter=",")
    t, eta = data["t"], data[gauge]
    heights = []
    for k in range(int(t[-1] // T)):
        inside = (t >= k * T) & (t < (k + 1) * T) & np.isfinite(eta)
        heights.append(float(eta[inside].max() - eta[inside].min()))
    return heights


def page() -> str:
    summaries = {n: json.loads((OUT / n / "summary.json").read_text()) for n in RUNS}
    info = machine((str(PAGE.relative_to(ROOT)),))
    lines = [
        "# Active absorption at the piston (issue 15)",
        "",
        f"Written by `python scripts/wavemaker_absorption.py --collect` at commit "
        f"{info['commit']} on {info['cpu']}; the runs' commits, wall times and threads are in "
        "the table (two runs at a time on the 2 cores). "
        + __doc__.split("\n\n")[1].replace("\n", " "),
        "",
        NOT_KEPT,
        "",
        "| run | commit | steps | wall time (s) | threads | status |",
        "|---|---|---|---|---|---|",
    ]
    for name, s in summaries.items():
        commit = json.loads((OUT / name / "script_run.json").read_text())["commit"]
        lines.append(
            f"| {name} | {commit} | {s['steps']:,} | {s['wall_time_s']:.0f} | {s['threads']} | "
            f"{s['status']} |"
        )
    t_none, e_none = wave_energy(OUT / "train_none")
    t_active, e_active = wave_energy(OUT / "train_active")
    s_none, s_active = (surface_wave_energy(OUT / n) for n in ("train_none", "train_active"))
    near_none, near_active = (
        wave_energy(OUT / n, GAUGE_X)[1] for n in ("train_none", "train_active")
    )
    lines += [
        "",
        "## 1. Wave energy left after a train of 5 waves",
        "",
        f"At t = {t_active:.1f} s, J/m, over the last period. Two measures: twice the fluid's "
        "kinetic energy (all of the fluid's motion: the waves, a current, the particles' noise) "
        "and rho g times the variance of the free surface integrated along the flume "
        f"(x = {SURFACE_START:g} m to the end wall; the waves alone). The kinetic energy of the "
        f"fluid within {GAUGE_X:g} m of the paddle is shown apart.",
        "",
        "| paddle after the train | wave energy from the surface | fraction | twice the "
        f"kinetic energy | fraction | of which within {GAUGE_X:g} m of the paddle |",
        "|---|---|---|---|---|---|",
        f"| held still (no absorption) | {s_none:.3f} | 100 % | {e_none:.3f} | 100 % | "
        f"{near_none:.3f} |",
        f"| active absorption | {s_active:.3f} | {s_active / s_none:.1%} | {e_active:.3f} | "
        f"{e_active / e_none:.1%} | {near_active:.3f} |",
        "",
        f"Asked: at most 10 % of the wave energy. From the surface: {s_active / s_none:.1%}, "
        f"{verdict(s_active <= 0.1 * s_none)}. From the kinetic energy: "
        f"{e_active / e_none:.1%}, {verdict(e_active <= 0.1 * e_none)}; with absorption "
        f"{near_active / e_active:.0%} of it lies within {GAUGE_X:g} m of the paddle, where "
        f"the gauge at x = {GAUGE_X:g} m reads a standard deviation of "
        f"{gauge_std(OUT / 'train_active') * 1e3:.1f} mm over the last period (the still "
        f"paddle's flume: {gauge_std(OUT / 'train_none') * 1e3:.1f} mm): motion that is not "
        "waves, about half of it at the particles' scale (noise) and half in 0.1 m cells' mean "
        "velocities (measured once, at the last seven snapshots; what drives that flow I did "
        "not establish). The kinetic measure is kept as it was first reported; the surface "
        "measure is the one that counts waves only.",
        "",
        "The gauge 2h + dx in front of the face meets an incoming wave k s = 0.32 rad early, "
        "which linear theory says leaves a reflection of tan(k s / 2) = 0.16 in amplitude; the "
        "absorber's lag filter (a first-order low pass on the excess with that lag at the "
        "wave's frequency) takes it out. Without the filter (runs at 5393087 and, for the "
        "continuous run, fe4fb76) the surface measure was 0.157 J/m (2.5 %) and the incident "
        "wave of section 2 ranged -8 % to +11 % of H; with it, but with the slow part of the "
        "excess taken as its mean over five periods and the drift over four (e30e6c0), 0.158 "
        "J/m (2.5 %) and -3 % to +9 %; with the slow part's tracker over 2.5 periods, the "
        "drift over two and their lead taken back by the filter (4ad4dc5), as here. The "
        "earlier runs' folders are not kept.",
        "",
        "## 2. Continuous generation: wave height per period at x = 1.0 m",
        "",
        "The end wall reflects everything, so even a paddle that absorbs perfectly has a "
        "standing wave in front of it: incident and reflected waves of the target height, "
        f"whose height at x is 2 H |cos k (L_f - x)| = {standing_height():.4f} m at x = "
        f"{GAUGE_X:g} m (L_f = {FLUME_LENGTH:g} m, k = {wavenumber(T, DEPTH, G):.4f} 1/m). A "
        "paddle that does not "
        "absorb re-reflects the wave and the flume resonates.",
        "",
        "| run | periods 1-20 (m) | periods 8-20 against the perfectly absorbing paddle's "
        f"{standing_height():.4f} m |",
        "|---|---|---|",
    ]
    settled = {}
    for name in ("continuous_none", "continuous_active"):
        heights = period_heights(OUT / name)
        settled[name] = [h / standing_height() - 1.0 for h in heights[7:20]]
        shown = " ".join(f"{h:.3f}" for h in heights[:20])
        low, high = min(settled[name]), max(settled[name])
        lines.append(f"| {name} | {shown} | {low:+.0%} to {high:+.0%} |")
    within = max(abs(e) for e in settled["continuous_active"]) <= 0.10
    lines += [
        "",
        "Read as the standing wave of a perfectly absorbing paddle: "
        f"{verdict(within)} within 10 % (with absorption the height settles near it; without, "
        "it grows). A height at one point of a standing wave also moves with the reflected "
        "wave's losses along the flume and back; the split below measures the incident wave "
        "itself.",
        "",
        *incident_lines(),
    ]
    return "\n".join(lines)


SETTLED_FROM = 3  # periods before the ramped front has passed x = 1 m (c_g = 1.12 m/s)


def period_splits(folder: Path, periods: int = 20) -> list[RegularSplit]:
    """Periods 1 to ``periods`` of a continuous run split into incident and reflected waves at
    the offshore gauge, over the gauge array."""
    geometry = ArrayGeometry.along(
        [GAUGE_X, *ARRAY_X], GAUGE_X, _SETUP.profile.water_depth_at, T, G
    )
    data = np.genfromtxt(folder / "gauges.csv", names=True, delimiter=",")
    eta = np.array([data[gauge] for gauge in ARRAY])
    starts = [k * T for k in range(periods)]
    return split_regular(data["t"], eta, geometry, T, starts, harmonics_for(H, T, DEPTH, G))


def incident_lines() -> list[str]:
    """Section 2's split: the incident and reflected heights at x = 1 m per period from the
    gauge array, and the criterion on the incident wave."""
    lines = [
        f"### The incident wave at x = {GAUGE_X:g} m",
        "",
        f"Each period split into incident and reflected waves over the gauges at x = "
        f"{', '.join(f'{x:g}' for x in sorted([GAUGE_X, *ARRAY_X]))} m (least squares at the "
        "wave's frequency, `sphflume.analysis.reflection`): the paddle makes the incident "
        "wave, and what it does not absorb of the returning wave it sends back in it. Heights "
        f"in m, periods 1-20; from period {SETTLED_FROM + 1} on the ramped front has passed.",
        "",
        f"| run | wave | periods 1-20 (m) | periods {SETTLED_FROM + 1}-20 against H = {H:g} m |",
        "|---|---|---|---|",
    ]
    incident = {}
    for name in ("continuous_none", "continuous_active"):
        splits = period_splits(OUT / name)
        for label, heights in (
            ("incident", [s.incident_height for s in splits]),
            ("reflected", [s.reflected_height for s in splits]),
        ):
            settled = [h / H - 1.0 for h in heights[SETTLED_FROM:20]]
            shown = " ".join(f"{h:.3f}" for h in heights[:20])
            lines.append(
                f"| {name} | {label} | {shown} | {min(settled):+.0%} to {max(settled):+.0%} |"
            )
            if label == "incident":
                incident[name] = settled
    within = max(abs(e) for e in incident["continuous_active"]) <= 0.10
    lines += [
        "",
        f"Asked: the incident wave within 10 % of the target height for periods "
        f"{SETTLED_FROM + 1}-20: {verdict(within)} with absorption; without, it grows (the "
        "paddle re-reflects every returning wave into it).",
        "",
    ]
    return lines


def gauge_std(folder: Path) -> float:
    """Standard deviation of the offshore gauge over the last period of a run [m]."""
    data = np.genfromtxt(folder / "gauges.csv", names=True, delimiter=",")
    last = data["t"] > data["t"][-1] - T - 1e-9
    return float(np.nanstd(data["offshore"][last]))


def verdict(met: bool) -> str:
    return "met" if met else "NOT met"


def standing_height() -> float:
    return float(2.0 * H * abs(np.cos(wavenumber(T, DEPTH, G) * (FLUME_LENGTH - GAUGE_X))))


def main() -> None:
    run_then_write(__doc__.split("\n\n")[0], RUNS, run, PAGE, page, ROOT)
