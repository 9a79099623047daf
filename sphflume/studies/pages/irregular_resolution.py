"""Where the irregular flume's sea loses its height: generation or the way, and resolution.

The wall run of scripts/irregular_flume.py (docs/validation/irregular_flume.md) has an
incident Hm0 12 % under the target 1 L from the paddle, and the deficit grows with frequency.
A paddle that makes too little gives the same deficit at every distance; a sea damped on its
way, one that grows with the distance (and shrinks with dx if it is numerical). So the same
flume (tests/data/irregular_flume_long.toml: d = 0.4 m, JONSWAP Hm0 = 0.06 m, Tp = 1.2 s,
gamma 3.3, seed 0, its 271 components, the wall at 4 m) runs 48 s with a second three-gauge
array 0.5 L from the paddle beside the 1 L one: at dx = 0.02 and 0.015 m (Hm0 / dx = 3 and
4), at 0.02 m with the water's own viscosity instead of the case's Smagorinsky eddy viscosity
("laminar"), and at 0.02 m after the sea absorber's fix (85bd763). Each array's incident sea
(least squares per frequency, Mansard & Funke) is set against the paddle's target sea
travelled to the array without loss, over the same window and Welch segments, band by band;
so is its reflected sea, against the target travelled on to the wall and back (the wall
reflects all, and the absorbing paddle is not on that way). The 130 s wall run at dx 0.02 is
analysed alike (its 1 L array only).

    python scripts/irregular_resolution.py [--jobs 2] [--runs dx0.02,dx0.015]   # into runs/
    python scripts/irregular_resolution.py --collect      # the page from the runs

writes docs/validation/irregular_resolution.md; each completed run's summary, record and the
page's analysis of its gauge series (figures.json) are kept in
docs/validation/irregular_resolution_runs (in git), and that of the 130 s runs of
docs/validation/irregular_flume_runs beside them (irregular_resolution_figures.json).
"""

from __future__ import annotations

import functools
import json
import math
from pathlib import Path

import numpy as np

from sphflume.analysis.spectral import welch_spectrum
from sphflume.analysis.spectral_split import split_spectra
from sphflume.analysis.wave_analysis import default_start
from sphflume.api import setup
from sphflume.studies.campaign import (
    completed,
    gauges_override,
    page_header,
    run_and_keep,
    run_named_then_write,
)
from sphflume.studies.pages import REPOSITORY
from sphflume.studies.records import FIGURES, read_figures
from sphflume.wavemaker.motions import ramp
from sphflume.wavemaker.sea_state import jonswap
from sphflume.wavemaker.theory import group_velocity, wavenumber

ROOT = REPOSITORY

CASE = ROOT / "tests" / "data" / "irregular_flume_long.toml"
OUT = ROOT / "runs" / "irregular_resolution"
PAGE = ROOT / "docs" / "validation" / "irregular_resolution.md"
KEPT = ROOT / "docs" / "validation" / "irregular_resolution_runs"
LONG_RUN = ROOT / "docs" / "validation" / "irregular_flume_runs" / "wall"
LONG_RUN_FINER = LONG_RUN.with_name("wall_dx0.015")
# the page prints the rest from figures.json (its analysis of the gauge series, computed when
# the run is kept; for the 130 s runs of irregular_flume_runs, LONG_RUN_FIGURES beside them);
# the series stay in runs/ (those kept before: git history at 4d30596)
KEPT_FILES = ("summary.json", "script_run.json")
LONG_RUN_FIGURES = "irregular_resolution_figures.json"
DURATION = 48.0
COMPONENTS = 271  # the 130 s case's count (the count follows run.duration): the same sea
# name: (dx, further overrides); "laminar" keeps the water's own viscosity and drops the
# case's Smagorinsky (SPS) eddy viscosity, the loss's other suspect
RUNS = {
    "dx0.02": (0.02, ()),
    "dx0.02_laminar": (0.02, ('viscosity={kind="laminar"}',)),
    "dx0.015": (0.015, ()),
    # the dx 0.02 run at 85bd763 or later, where the sea absorber's target at its gauge has
    # each component at its own delay (the others are from before it)
    "dx0.02_absorber_fix": (0.02, ()),
}
# the case's 1 L array (a1-a3) and the same array moved to 0.5 L
ARRAYS = {
    "0.5 L": (("b1", 0.97), ("b2", 1.164), ("b3", 1.494)),
    "1 L": (("a1", 1.94), ("a2", 2.134), ("a3", 2.464)),
}
WALL_X = 4.0
BANDS = ((0.5, 0.8), (0.8, 1.2), (1.2, 1.6), (1.6, 2.2), (2.2, 3.0))  # in multiples of fp
SEGMENT_SECONDS = 12.0  # 10 Tp: six half-overlapping segments in the runs' 43 s window
# the 130 s run analysed again with other segments (s), and with its summary's own
SEGMENT_CHOICES = (8.0, 12.0, 16.0, 20.0, 40.0, 60.0)


def overrides(name: str) -> list[str]:
    gauges = [gauge for array in ARRAYS.values() for gauge in array]
    return [
        f"numerics.particle_spacing={RUNS[name][0]}",
        f"run.duration={DURATION}",
        f"wavemaker.components={COMPONENTS}",
        "output.snapshot_interval=8.0",
        gauges_override(gauges),
        *RUNS[name][1],
    ]


def run(name: str, threads: int) -> str:
    return run_and_keep(
        CASE, name, overrides(name), threads, (OUT, KEPT), KEPT_FILES, ROOT, figures=figures
    )


def figures(folder: Path) -> dict:
    """What the page prints of a completed run, from its gauge series: the arrays' analysis
    and, for the 130 s run (LONG_RUN), its 1 L array's analysis by Welch segment."""
    found: dict = {"analysis": analyse(folder)}
    if folder.name == LONG_RUN.name:
        found["by_segment"] = by_segment(folder)
    return found


def kept_figures(folder: Path) -> dict:
    """A run's figures as kept (figures.json; LONG_RUN_FIGURES for the 130 s runs), else
    computed from its series (a run folder in runs/)."""
    name = FIGURES if folder.parent == KEPT else LONG_RUN_FIGURES
    return read_figures(folder, name) or figures(folder)


def _read_gauges(folder: Path) -> tuple[np.ndarray, dict[str, np.ndarray]]:
    data = np.genfromtxt(folder / "gauges.csv", delimiter=",", names=True)
    return data["t"], {name: data[name] for name in data.dtype.names if name != "t"}


def band_energies(frequency: np.ndarray, density: np.ndarray, fp: float) -> np.ndarray:
    """The variance in each of BANDS [m^2]."""
    df = frequency[1] - frequency[0]
    return np.array(
        [
            np.sum(density[(frequency > low * fp) & (frequency <= high * fp)]) * df
            for low, high in BANDS
        ]
    )


@functools.cache
def target_setup():
    """The case with the 130 s run's components: the sea every run of the page makes."""

    return setup(CASE, [f"wavemaker.components={COMPONENTS}"])


@functools.cache
def _speeds() -> tuple[np.ndarray, np.ndarray]:
    """Each component's wavenumber and group velocity at the flume's depth."""

    sim = target_setup()
    periods, depth = 1.0 / sim.motion.components.frequency, sim.case.flume.water_depth
    k = np.array([wavenumber(period, depth) for period in periods])
    return k, np.array([group_velocity(period, depth) for period in periods])


def lossless_sea(sim, t: np.ndarray, distance: float) -> np.ndarray:
    """The paddle's target sea after ``distance`` metres of travel without loss: each
    component delayed by its phase and its front (the paddle's ramp) by its group velocity."""

    sea = sim.motion.components
    k, speed = _speeds()
    delay = distance / speed
    front = ramp(np.subtract.outer(t, delay), sim.motion.ramp_time)
    angles = np.multiply.outer(t, sea.omega) - k * distance + sea.phase
    return (front * np.cos(angles)) @ sea.amplitude


def synthetic_gauges(folder: Path, amplitude: float, reflection: float) -> None:
    """A gauges.csv in ``folder`` that a lossless flume would record: the target sea scaled by
    ``amplitude`` and its reflection from the wall scaled by ``reflection`` again, at every
    gauge of both arrays, over DURATION (the analysis's own check)."""
    sim = target_setup()
    t = np.arange(0.0, DURATION + 1e-9, 0.02)
    columns = {"t": t}
    for gauges in ARRAYS.values():
        for name, x in gauges:
            incident = lossless_sea(sim, t, x - sim.profile.x_start)
            reflected = lossless_sea(sim, t, x - sim.profile.x_start + 2.0 * (WALL_X - x))
            columns[name] = amplitude * (incident + reflection * reflected)
    folder.mkdir(parents=True, exist_ok=True)
    np.savetxt(
        folder / "gauges.csv",
        np.column_stack(list(columns.values())),
        delimiter=",",
        header=",".join(columns),
        comments="",
    )


def analyse(
    folder: Path,
    window: tuple[float, float] | None = None,
    segment_seconds: float = SEGMENT_SECONDS,
) -> dict:
    """Each array's incident energy by band over that of the lossless target at its first
    gauge, and its reflected energy over that of the lossless target reflected by the wall,
    over ``window`` (default: from the default start of the 1 L array to the record's end),
    from Welch segments ``segment_seconds`` long."""

    sim = target_setup()
    depth = sim.case.flume.water_depth
    fp = 1.0 / sim.case.wavemaker.peak_period
    t, records = _read_gauges(folder)
    t0, t1 = window or (default_start(sim, [x for _, x in ARRAYS["1 L"]]), float(t[-1]))
    inside = (t >= t0) & (t <= t1)
    result: dict = {"window_s": [t0, t1], "arrays": {}}
    for label, gauges in ARRAYS.items():
        if not all(name in records for name, _ in gauges):
            continue
        x = [position for _, position in gauges]
        eta = np.array([records[name][inside] for name, _ in gauges])
        split = split_spectra(t[inside], eta, x, depth, segment_seconds, (0.5 * fp, 3.0 * fp))
        travel = x[0] - sim.profile.x_start
        lossless = {
            "incident": lossless_sea(sim, t[inside], travel),
            "reflected": lossless_sea(sim, t[inside], travel + 2.0 * (WALL_X - x[0])),
        }
        target = {
            part: welch_spectrum(t[inside], series, segment_seconds)
            for part, series in lossless.items()
        }
        measured = {"incident": split.incident, "reflected": split.reflected}
        energy = {
            (source, part): band_energies(
                spectra[part].frequency, _usable(split, spectra[part]), fp
            )
            for source, spectra in (("measured", measured), ("target", target))
            for part in lossless
        }
        result["arrays"][label] = {
            "x_m": x,
            "incident_hm0_m": split.incident_statistics.hm0,
            "target_hm0_m": 4.0 * math.sqrt(float(np.sum(energy["target", "incident"]))),
            "reflection_coefficient": split.reflection_coefficient,
            "target_energy_m2": list(energy["target", "incident"]),
            "incident_over_target": list(
                energy["measured", "incident"] / energy["target", "incident"]
            ),
            "reflected_over_target": list(
                energy["measured", "reflected"] / energy["target", "reflected"]
            ),
        }
    return result


def _usable(split, spectrum) -> np.ndarray:
    """The density at the split's well-conditioned frequencies within 0.5-3 fp, else 0."""
    low, high = split.band_hz
    f = spectrum.frequency
    return np.where(split.usable & (f > low) & (f <= high), spectrum.density, 0.0)


def _band_header() -> str:
    return " | ".join(f"{low:g}-{high:g} fp" for low, high in BANDS)


def _cells(values: list[float]) -> str:
    return " | ".join(f"{value:.2f}" for value in values)


CHECK_AMPLITUDE, CHECK_REFLECTION = 0.8, 0.6


def _target_shares() -> list[float]:
    """Each band's share of the target JONSWAP spectrum's energy over 0.5-3 fp."""

    sea = target_setup().case.wavemaker
    fp = 1.0 / sea.peak_period
    f = np.linspace(0.5 * fp, 3.0 * fp, 100_001)
    density = jonswap(f, sea.significant_wave_height, sea.peak_period, sea.gamma)
    total = np.trapezoid(density, f)
    return [
        float(np.trapezoid(np.where((f > low * fp) & (f <= high * fp), density, 0.0), f) / total)
        for low, high in BANDS
    ]


def _method_check() -> dict:
    import tempfile

    with tempfile.TemporaryDirectory() as folder:
        synthetic_gauges(Path(folder), CHECK_AMPLITUDE, CHECK_REFLECTION)
        return analyse(Path(folder))


def _runs() -> list[tuple[str, Path]]:
    """The runs the page shows, each with the folder its files are in (kept, else runs/)."""
    found = [("130 s run, dx 0.02", LONG_RUN)]
    if completed(LONG_RUN_FINER):
        found.append(("130 s run, dx 0.015", LONG_RUN_FINER))
    for name in RUNS:
        folder = KEPT / name if completed(KEPT / name) else OUT / name
        found.append((name, folder))
    return found


def _cost_row(name: str, folder: Path) -> str:
    summary = json.loads((folder / "summary.json").read_text(encoding="utf-8"))
    record = json.loads((folder / "script_run.json").read_text(encoding="utf-8"))
    dx = summary["particle_spacing_m"]
    return (
        f"| {name} | {dx:g} | {0.06 / dx:.1f} | {summary['particles']['total']:,} | "
        f"{summary['steps']:,} | {summary['simulated_time_s']:.0f} | "
        f"{summary['wall_time_s']:,.0f} | {record.get('cpu', 'CPU not recorded')}, "
        f"{record['commit']} |"
    )


def _missing_row(name: str, label: str, entry: dict) -> str:
    target = np.array(entry["target_energy_m2"])
    missing = target * (1.0 - np.array(entry["incident_over_target"]))
    return (
        f"| {name} | {label} | {np.sum(missing) / np.sum(target):.1%} | "
        + " | ".join(f"{share:.0%}" for share in missing / np.sum(missing))
        + " |"
    )


def by_segment(folder: Path) -> list[tuple[float, bool, dict]]:
    """The 1 L array's analysis of the run in ``folder`` for each Welch segment length of
    SEGMENT_CHOICES that fits its summary's window and for the summary's own: (seconds,
    whether the summary's, the result)."""
    summary = json.loads((folder / "summary.json").read_text(encoding="utf-8"))
    (entry,) = summary["wave_analysis"]
    own = entry["spectrum"]["segment_s"]
    window = entry["window"]["t_end_s"] - entry["window"]["t_start_s"]
    return [
        (seconds, seconds == own, analyse(folder, segment_seconds=seconds)["arrays"]["1 L"])
        for seconds in sorted((*SEGMENT_CHOICES, own))
        if seconds <= window
    ]


def _way_row(name: str, arrays: dict) -> str:
    """The share of its energy the incident sea keeps per metre of travel, and the paddle's own
    output over the target, both measured two ways: from the reflected sea at 1 L (it has
    travelled 2 (x_wall - x) further than the incident there, and the wall reflects all) and
    from the incident sea at the two arrays (0.97 m apart), when the run has both."""
    x_far = ARRAYS["1 L"][0][1]
    far = np.array(arrays["1 L"]["incident_over_target"])
    reflected = np.array(arrays["1 L"]["reflected_over_target"])
    kept = (reflected / far) ** (1.0 / (2.0 * (WALL_X - x_far)))
    cells = [kept, None, far / kept**x_far, None]
    if "0.5 L" in arrays:
        x_near = ARRAYS["0.5 L"][0][1]
        near = np.array(arrays["0.5 L"]["incident_over_target"])
        between = (far / near) ** (1.0 / (x_far - x_near))
        cells[1], cells[3] = between, near / between**x_near
    empty = " | ".join("" for _ in BANDS)
    return (
        f"| {name} | "
        + " | ".join(empty if values is None else _cells(list(values)) for values in cells)
        + " |"
    )


def page() -> str:
    lines = page_header(
        "Where the irregular flume's sea loses its height (issue 16)",
        "irregular_resolution.py",
        __doc__,
    )
    runs = [(name, folder) for name, folder in _runs() if completed(folder)]
    missing = [name for name, folder in _runs() if not completed(folder)]
    lines += [
        "| run | dx (m) | Hm0 / dx | particles | steps | simulated (s) | wall time (s) | "
        "CPU, commit |",
        "|---|---:|---:|---:|---:|---:|---:|---|",
    ]
    lines += [_cost_row(name, folder) for name, folder in runs]
    lines += [f"| {name} | not run | | | | | | |" for name in missing]
    analysed = [(name, kept_figures(folder)["analysis"]) for name, folder in runs]
    check = _method_check()
    shares = ", ".join(
        f"{low:g}-{high:g} fp {share:.1%}"
        for (low, high), share in zip(BANDS, _target_shares(), strict=True)
    )
    lines += [
        "",
        f"The target spectrum's energy by band: {shares}.",
        "",
        "Each array's incident sea against the paddle's target sea travelled to the array's "
        "first gauge without loss (each component's front at its group velocity), and its "
        "reflected sea against the target travelled on to the wall and back, over the "
        "window (s), energy band by band:",
        "",
        f"| run | array | window (s) | incident Hm0 (m) | target Hm0 (m) | Kr | "
        f"incident / target: {_band_header()} | reflected / target: {_band_header()} |",
        "|---|---|---|---:|---:|---:|" + "---:|" * (2 * len(BANDS)),
    ]
    for name, result in analysed:
        t0, t1 = result["window_s"]
        for label, entry in result["arrays"].items():
            lines.append(
                f"| {name} | {label} | {t0:.1f}-{t1:.1f} | {entry['incident_hm0_m']:.4f} | "
                f"{entry['target_hm0_m']:.4f} | {entry['reflection_coefficient']:.2f} | "
                f"{_cells(entry['incident_over_target'])} | "
                f"{_cells(entry['reflected_over_target'])} |"
            )
    both = (CHECK_AMPLITUDE * CHECK_REFLECTION) ** 2
    for label, entry in check["arrays"].items():
        t0, t1 = check["window_s"]
        lines.append(
            f"| the analysis on a lossless flume | {label} | {t0:.1f}-{t1:.1f} | "
            f"{entry['incident_hm0_m'] / CHECK_AMPLITUDE:.4f} | {entry['target_hm0_m']:.4f} | "
            f"{entry['reflection_coefficient'] / CHECK_REFLECTION:.2f} | "
            f"{_cells([v / CHECK_AMPLITUDE**2 for v in entry['incident_over_target']])} | "
            f"{_cells([v / both for v in entry['reflected_over_target']])} |"
        )
    lines += [
        "",
        "The last rows are the analysis's own error: it is run on the gauge records of a "
        f"lossless flume (the target sea scaled by {CHECK_AMPLITUDE:g} in amplitude, its "
        f"reflection from the wall by {CHECK_REFLECTION:g} again, over 0-{DURATION:g} s) and "
        "its results are divided by those known factors, so that 1 is exact. Read the runs' "
        "ratios to about that spread.",
        "",
        "Each band's share of the energy the incident sea lacks against its target (the "
        "target's energy in the band times one less the ratio above, over their sum; a band "
        "with more than its target counts negative):",
        "",
        f"| run | array | energy lacking, of the target's | {_band_header()} |",
        "|---|---|---:|" + "---:|" * len(BANDS),
    ]
    lines += [
        _missing_row(name, label, entry)
        for name, result in analysed
        for label, entry in result["arrays"].items()
    ]
    lines += [
        "",
        "Where the energy goes, band by band: the share of its energy the incident sea "
        "keeps per metre of travel, measured from the reflected sea at 1 L (it has come "
        f"{2 * (WALL_X - ARRAYS['1 L'][0][1]):.2f} m further than the incident there: "
        "(reflected ratio / incident ratio)^(1 / that)) and from the incident sea at the two "
        "arrays (0.97 m apart), and the paddle's own output over the target, the 1 L "
        "array's incident ratio with that loss taken back, for each measure. A loss on the "
        "way gives the same share per metre both ways and an output of 1; a paddle that "
        "makes too little, an output under 1.",
        "",
        f"| run | kept per metre, from the reflected sea: {_band_header()} | "
        f"kept per metre, between the arrays: {_band_header()} | "
        f"paddle output, from the reflected sea: {_band_header()} | "
        f"paddle output, from the arrays: {_band_header()} |",
        "|---|" + "---:|" * (4 * len(BANDS)),
    ]
    lines += [
        _way_row(name, result["arrays"]) for name, result in analysed if "1 L" in result["arrays"]
    ]
    lines += [
        "",
        f"Welch spectra of {SEGMENT_SECONDS:g} s segments, Hann window, half overlap; the "
        "split's ill-conditioned frequencies are left out of both the incident and the "
        "target's energy. The 2.2-3 fp band holds under 3 % of the sea's energy and the "
        "bound second harmonics of the peak's waves (which travel with their primaries, "
        "not at their own frequency's speed, so that the split takes them for free waves of "
        "either direction); its reflected sea is also the last to arrive (14-19 s after its "
        "front leaves the paddle). Read it as the least sure.",
        "",
    ]
    if completed(LONG_RUN):
        lines += _segment_section()
    return "\n".join(lines)


def _segment_label(seconds: float, own: bool) -> str:
    return f"{seconds:.2f} (the summary's)" if own else f"{seconds:g}"


def _segment_section() -> list[str]:
    results = kept_figures(LONG_RUN)["by_segment"]
    ratios = [entry["incident_hm0_m"] / entry["target_hm0_m"] for _, _, entry in results]
    rows = [
        f"| {_segment_label(seconds, own)} | "
        f"{entry['incident_hm0_m']:.4f} | {entry['target_hm0_m']:.4f} | {ratio:.3f} | "
        f"{entry['reflection_coefficient']:.2f} |"
        for (seconds, own, entry), ratio in zip(results, ratios, strict=True)
    ]
    return [
        "## The Welch segment's length",
        "",
        "The 130 s run's incident Hm0 at 1 L moves with the Welch segment's length by a "
        "few per cent (the summary's own segments against the 12 s of the table above). "
        "Is that the split's bias, or the sea's? The lossless target at the same gauge, "
        "analysed with the same segments and frequencies (0.5-3 fp, the split's usable "
        "ones), moves with it: a finite window of a random sea has its own Hm0, and which "
        "seconds the segments cover (the end left over is not used) changes it. Their "
        "ratio hardly moves:",
        "",
        "| segment (s) | incident Hm0 (m) | lossless target Hm0 (m) | incident / target | Kr |",
        "|---|---:|---:|---:|---:|",
        *rows,
        "",
        f"So the run's deficit at 1 L is its own, {1 - max(ratios):.1%} to "
        f"{1 - min(ratios):.1%} of the target's height whatever the segments; a figure "
        "against the nominal Hm0 adds the window's own sampling of the sea.",
        "",
    ]


def main() -> None:
    """What `python scripts/irregular_resolution.py` does."""
    run_named_then_write(__doc__.split("\n")[0], RUNS, run, PAGE, page, ROOT)
