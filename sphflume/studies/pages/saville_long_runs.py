"""Saville overtopping over 20 waves: the absorbing, second-order piston and a draining basin.

Each run is a shipped Saville configuration (cases/saville/configN.toml) with
``wavemaker.absorption = "active"``, ``wavemaker.order = 2``,
``flume.shape.basin_drains = true``, ``flume.shape.basin_returns = true`` (the drained water
put back in front of the paddle; a run without it is labelled), ``run.duration = 106``,
``overtopping.last_wave = 20`` (the 20th wave's start is reached by about t = 100 s) and the
predictor-corrector (the shipped cases' leapfrog is the variant ``leapfrog``). The page
lists, per run, each wave's overtopped volume and the wave height at the offshore gauge
(x = 7 m; max - min of the wave, incident and reflected together) and, where the run recorded
the offshore array (gauges at x = 3, 5, 7 and 8.5 m), the wave's incident height there (crest
to trough, and twice its first harmonic's amplitude, which is what linear wavemaker theory's H
is) and the reflection coefficient (``overtopping.incident_gauges``: least squares at the wave's
frequency over the array, sphflume.analysis.reflection), the mean and standard
deviation of the volumes of waves 2-20, Q* over waves 2-6 against waves 2-20, what the
draining basin removed and returned, and the fall of the still-water level that what was not
returned implies.

    python scripts/saville_long_runs.py --runs 1:0.1 [--threads 1] [--jobs 2]
    python scripts/saville_long_runs.py --runs 1:0.1:leapfrog   # the same with the leapfrog
    python scripts/saville_long_runs.py --collect      # the pages from the kept results

writes docs/validation/saville_long_runs.md. Each completed run's summary.json, script record,
the numbers the page prints that only its series give (figures.json: the overtopping of each
wave, from the full series), the paddle's offset series decimated for the figure (paddle.csv:
t and absorption_offset_m, every 10th sample) and the absorbing paddle's final state
(paddle.json, from the checkpoint) are kept in cases/saville/long_results (in git; the full
series of the runs before it are in git history at 4d30596), from which the page, and the
20-wave table of
cases/saville/VALIDATION.md (``window_table``, used by scripts/saville_convergence.py), are
written; the run folders stay in runs/saville_long. The runs made before b5345ed had the
Shepard filter with the wall particles in its sums, with which the water swelled
(docs/validation/water_swelling.md); their folders end in ``_shepard_walls`` and the table
says so: they are kept for comparison, not as results. The shipped cases now have delta-SPH
and the leapfrog; a run here is of the predictor-corrector unless its variant is ``leapfrog``.
Wall times are of one thread with another run beside it on the 2-core VM, whose CPU changed
between sessions: the runs record theirs since 111a0f4; every page written before, these
runs' included, was written on an "Intel(R) Xeon(R) Processor". Compare wall times of one
CPU only.
"""

from __future__ import annotations

import argparse
import functools
import json
import sys
from pathlib import Path

import numpy as np

from sphflume.analysis.reanalysis import overtopping_of
from sphflume.batch import read_summary
from sphflume.build.setup import absorption_offset_limit, build_setup
from sphflume.case.io import validate_saved_case
from sphflume.simulation.checkpoint import (
    CHECKPOINT,
    read_checkpoint,
)
from sphflume.studies.campaign import (
    array_gauge_name,
    density_treatment,
    gauges_override,
    page_header,
    resumes,
    run_recorded,
    run_then_write,
)
from sphflume.studies.pages import REPOSITORY
from sphflume.studies.records import keep_reduced, read_figures, save_figure

ROOT = REPOSITORY

OUT = ROOT / "runs" / "saville_long"
KEPT = ROOT / "cases" / "saville" / "long_results"
KEPT_FILES = ("summary.json", "script_run.json")
# the series the figure plots, decimated (every 10th sample of paddle.csv: 0.2 s apart)
PADDLE_SERIES = {"paddle.csv": (("t", "absorption_offset_m"), 10)}
PAGE = ROOT / "docs" / "validation" / "saville_long_runs.md"
FIGURE = PAGE.with_suffix(".png")
SETTINGS = (
    'wavemaker.absorption="active"',
    "wavemaker.order=2",
    "flume.shape.basin_drains=true",
    "flume.shape.basin_returns=true",
    "run.duration=106",
    "overtopping.last_wave=20",
    # the integrator of the rows made before the shipped cases took the leapfrog, which is a
    # variant here (below)
    'numerics.integrator="predictor_corrector"',
)
# a run's variant (the third field of --runs, and its folder's suffix): settings on top of SETTINGS
# (cfl0.2001: the same run nudged, for the scatter of Q* between two runs that differ by
# round-off-size causes, against which an integrator's difference is judged)
VARIANTS = {
    "": (),
    "leapfrog": ('numerics.integrator="leapfrog"',),
    "cfl0.2001": ("numerics.cfl=0.2001",),
    # the walls, the paddle and the structure's face as modified dynamic walls (mDBC)
    "leapfrog_mdbc": ('numerics.integrator="leapfrog"', 'walls.kind="modified_dynamic"'),
}
TARGET_HEIGHT = 1.0
FIRST_HARMONIC = "offshore_incident_first_harmonic_height_m"
# gauges beside the offshore one (x = 7 m) for the incident/reflected split: spacings of 1.5-5.5
# m, L/15 to L/4 of the 22 m wave there, away from the split's singular spacings (L/2)
ARRAY_X = (3.0, 5.0, 8.5)
ARRAY_NAMES = tuple(array_gauge_name(x) for x in ARRAY_X)


def folder(config: int, dx: float, variant: str = "") -> Path:
    return OUT / f"config{config}_dx{dx:g}{'_' + variant if variant else ''}"


def run(spec: tuple[int, float, str], threads: int) -> str:
    config, dx, variant = spec
    out = folder(config, dx, variant)
    if _finished(out):
        return f"{out.name}: done earlier"
    case = ROOT / "cases" / "saville" / f"config{config}.toml"
    command = [sys.executable, "-m", "sphflume", "run", str(case), "--out", str(out)]
    command += ["--set", f"numerics.particle_spacing={dx}", "--threads", str(threads)]
    for setting in (*SETTINGS, *VARIANTS[variant], gauges_setting(case)):
        command += ["--set", setting]
    resumed = resumes(out)
    if resumed:
        command.append("--resume")
    log = OUT / f"{out.name}{'.resumed' if resumed else ''}.log"
    code = run_recorded(command, out, log, ROOT, keep_record=resumed)
    if _finished(out):
        keep(out)
    return f"{out.name}: exit {code}"


def gauges_setting(case: Path) -> str:
    """``gauges=[...]``: the case's own gauges and the offshore array."""
    import tomllib

    own = tomllib.loads(case.read_text(encoding="utf-8"))["gauges"]
    gauges = [(g["name"], g["x"]) for g in own]
    return gauges_override(gauges + list(zip(ARRAY_NAMES, ARRAY_X, strict=True)))


def _finished(out: Path) -> bool:
    """Whether the run ended (completed, or stopped by the stability monitor) rather than
    being interrupted: an interrupted run is resumed, not kept."""

    summary = read_summary(out)
    return summary is not None and summary.get("status") != "interrupted"


def keep(out: Path) -> None:
    """Keep what the pages need of a finished run in KEPT: its summary and record, the
    numbers the pages print (figures.json, from the full series), the paddle's offset series
    decimated for the figure, and the absorbing paddle's final state (paddle.json, from the
    checkpoint)."""

    target = KEPT / out.name
    keep_reduced(out, target, KEPT_FILES, reduced_figures(out), PADDLE_SERIES)
    state = read_checkpoint(out / CHECKPOINT).particles.get("wavemaker")
    paddle = {"offset_m": None if state is None else float(state[0])}
    (target / "paddle.json").write_text(json.dumps(paddle, indent=1), encoding="utf-8")


def reduced_figures(path: Path) -> dict:
    """What the pages print of a run that only its full series give: the overtopping blocks
    of waves 2-20 and 2-6 as this version's analysis computes them, and the absorbing
    paddle's range and when it first reached its limit (paddle.csv)."""
    summary, long, short = _analysed_from_series(path)
    figures = {
        "overtopping_waves_2_20": {key: long.get(key) for key in ("q_star", "waves", "window")},
        "overtopping_waves_2_6": {"q_star": short.get("q_star")},
    }
    if (path / "paddle.csv").exists():
        series = np.genfromtxt(path / "paddle.csv", names=True, delimiter=",")
        offsets = series["absorption_offset_m"]
        limit = offset_limit(path, summary)
        at_limit = np.flatnonzero(np.abs(offsets) >= limit * (1.0 - 1e-6))
        figures["paddle"] = {
            "offset_min_m": float(offsets.min()),
            "offset_max_m": float(offsets.max()),
            "t_first_s": float(series["t"][0]),
            "t_last_s": float(series["t"][-1]),
            "t_at_limit_s": float(series["t"][at_limit[0]]) if at_limit.size else None,
        }
    return figures


def with_array(summary: dict, path: Path) -> dict:
    """The summary with ``overtopping.incident_gauges`` in its inputs where the run recorded
    the offshore array, so that the analysis splits each wave. The runs are started without
    the key (SETTINGS): it did not exist when the first of them began, and a run resumed with
    a changed overtopping table would be refused."""
    data = np.genfromtxt(path / "gauges.csv", names=True, delimiter=",", max_rows=1)
    overtopping = summary["inputs"].get("overtopping") or {}
    if overtopping.get("incident_gauges") or not set(ARRAY_NAMES) <= set(data.dtype.names):
        return summary
    inputs = {**summary["inputs"], "overtopping": {**overtopping}}
    inputs["overtopping"]["incident_gauges"] = list(ARRAY_NAMES)
    return {**summary, "inputs": inputs}


@functools.cache
def analysed(path: Path) -> tuple[dict, dict, dict]:
    """(summary, overtopping over waves 2-20, over waves 2-6) of a kept run, as its
    figures.json has them (computed from its series when it was kept), or recomputed from
    the series of a run folder (once per run: the table and the run's section both use it)."""
    figures = read_figures(path)
    if figures is None:
        return _analysed_from_series(path)
    summary = json.loads((path / "summary.json").read_text(encoding="utf-8"))
    return summary, figures["overtopping_waves_2_20"], figures["overtopping_waves_2_6"]


def _analysed_from_series(path: Path) -> tuple[dict, dict, dict]:
    summary = json.loads((path / "summary.json").read_text(encoding="utf-8"))
    patched = with_array(summary, path)
    window = summary["overtopping"]["window"]
    long, _ = overtopping_of(path, patched, (window["first_wave"], window["last_wave"]))
    short, _ = overtopping_of(path, patched, (2, 6))
    return summary, long, short


def run_lines(path: Path) -> list[str]:
    summary, block, short = analysed(path)
    record = json.loads((path / "script_run.json").read_text(encoding="utf-8"))
    window = block.get("window") or {}
    balance = summary["balance"]
    waves = block.get("waves") or []
    returns = summary["inputs"]["flume"]["shape"].get("basin_returns", False)
    label = "" if returns else ", **without the return** (drained water lost)"
    lines = [
        f"## {summary['case']}, dx = {summary['particle_spacing_m']:g} m{label} "
        f"(`cases/saville/long_results/{path.name}`)",
        "",
        f"Commit {commits(record)}; {integrator(summary)}; {summary['steps']:,} steps to t = "
        f"{summary['simulated_time_s']:.1f} s in {summary['wall_time_s']:,.0f} s on "
        f"{summary['threads']} thread(s) of {cpu(record)}; status {summary['status']}; "
        f"particles lost {balance['particles_lost']}.",
        "",
        "| wave | start (s) | complete | overtopped volume (m^2/m) | height at x = 7 m (m) | "
        "against H = 1 m | incident height at x = 7 m (m) | against H | incident first "
        "harmonic, 2 a1 (m) | against H | reflection |",
        "|---|---|---|---|---|---|---|---|---|---|---|",
    ]
    for number, wave in enumerate(waves, start=1):
        reflection = wave.get("offshore_reflection")
        lines.append(
            f"| {number} | {wave['t_start_s']:.2f} | {'yes' if wave['complete'] else 'no'} | "
            f"{wave['overtopped_volume_m2']:.3f} | {_height(wave.get('offshore_height_m'))} | "
            f"{_height(wave.get('offshore_incident_height_m'))} | "
            f"{_height(wave.get(FIRST_HARMONIC))} | "
            f"{'-' if reflection is None else f'{reflection:.2f}'} |"
        )
    heights = window_values(waves, "offshore_height_m")
    incident = window_values(waves, "offshore_incident_height_m")
    first = window_values(waves, FIRST_HARMONIC)
    mean, std = window.get("wave_volume_mean_m2"), window.get("wave_volume_std_m2")
    lines += [
        "",
        f"- waves {window.get('first_wave')}-{window.get('last_wave')}: volume per wave "
        f"{_g(mean)} +- {_g(std)} m^2/m (mean +- standard deviation); Q* = {_g(block['q_star'])}"
        f" (waves 2-6: Q* = {_g(short.get('q_star'))})",
        f"- height at x = 7 m (max - min) within 10 % of H in {within_target(heights)} "
        f"waves (2-{len(heights) + 1}, {min(heights):.3f}-{max(heights):.3f} m)"
        if heights
        else "- no offshore heights",
        f"- incident height at x = 7 m within 10 % of H in {within_target(incident)} waves "
        f"(2-20, {min(incident):.3f}-{max(incident):.3f} m); reflection coefficient "
        f"{_spread(window_values(waves, 'offshore_reflection'))}"
        if incident
        else "- no offshore array: no incident/reflected split",
        f"- incident first harmonic at x = 7 m (2 a1) within 10 % of H in "
        f"{within_target(first)} waves (2-20, {min(first):.3f}-{max(first):.3f} m)"
        if first
        else "- no first-harmonic heights (run analysed before they were reported)",
        _paddle_line(path, summary),
        f"- draining basin: {balance.get('drained_particles', 0)} particles, "
        f"{balance.get('drained_volume_m2', 0.0):.3f} m^2/m removed, "
        f"{balance.get('returned_volume_m2', 0.0):.3f} m^2/m returned; the still-water level "
        f"fell by {_fall(balance):.3f} m by the end",
        "",
    ]
    return lines


def _paddle_line(path: Path, summary: dict) -> str:
    """Where the absorbing paddle went: its offset from the target motion at the end and,
    where the run wrote paddle.csv, its range over the run and when it first reached its
    limit."""
    offset = json.loads((path / "paddle.json").read_text(encoding="utf-8"))["offset_m"]
    if offset is None:
        return "- paddle: no absorber state in the checkpoint"
    limit = offset_limit(path, summary)
    line = f"- absorbing paddle: offset from its target motion {offset:+.3f} m at the end"
    paddle = (read_figures(path) or reduced_figures(path)).get("paddle")
    if paddle is not None:
        at_limit = paddle["t_at_limit_s"]
        reached = "never" if at_limit is None else f"first reached at t = {at_limit:.1f} s"
        line += (
            f", {paddle['offset_min_m']:+.3f} to {paddle['offset_max_m']:+.3f} m over t = "
            f"{paddle['t_first_s']:.0f}-{paddle['t_last_s']:.0f} s; its limit, one "
            f"target excursion ({limit:.3f} m), {reached}"
        )
    else:
        line += (
            f" (no paddle.csv: a run from before f85747d; held within one target excursion, "
            f"{limit:.3f} m, since 3910602)"
        )
    return line


def offset_limit(path: Path, summary: dict) -> float:
    """The absorbing paddle's largest offset from its target motion in a kept run [m]."""
    source = str(path / "summary.json")
    return absorption_offset_limit(
        build_setup(validate_saved_case(summary["inputs"], source), source)
    )


def commits(record: dict) -> str:
    """The commit a run started at, and those it was resumed at (a stopped session's run goes
    on at the commit of the next)."""
    later = [entry["commit"] for entry in record.get("resumed", [])]
    return record["commit"] + (f", resumed at {', '.join(later)}" if later else "")


def cpu(record: dict) -> str:
    """The CPU a run ran on, where its record says (runs from before 111a0f4 do not)."""
    return record.get("cpu", "CPU not recorded")


def integrator(summary: dict) -> str:
    """The run's integrator, in words (and its walls where they are not the dynamic ones)."""
    numerics = summary["inputs"]["numerics"]
    name = numerics.get("integrator", "predictor_corrector").replace("_", "-")
    cfl = numerics.get("cfl", 0.2)
    name = name if cfl == 0.2 else f"{name}, CFL {cfl:g}"
    walls = summary["inputs"].get("walls", {}).get("kind", "dynamic")
    return name if walls == "dynamic" else f"{name}, {walls.replace('_', ' ')} walls"


def _fall(balance: dict) -> float:
    """The still-water level's fall; a returned basin's round-off (under 0.5 mm) shown as 0."""
    fall = balance.get("still_water_level_fall_m", 0.0)
    return fall if abs(fall) >= 5e-4 else 0.0


def _height(value: float | None) -> str:
    """'height | against the target' cells."""
    if value is None:
        return "- | -"
    return f"{value:.3f} | {value / TARGET_HEIGHT - 1:+.0%}"


def window_values(waves: list[dict], key: str) -> list[float]:
    """``key`` of waves 2-20, where known."""
    return [w[key] for w in waves[1:20] if w.get(key) is not None]


def _spread(values: list[float]) -> str:
    return f"{min(values):.2f}-{max(values):.2f} (median {float(np.median(values)):.2f})"


def within_target(heights: list[float]) -> str:
    """'n of m' heights within 10 % of the target."""
    within = sum(abs(h / TARGET_HEIGHT - 1) <= 0.10 for h in heights)
    return f"{within} of {len(heights)}"


def _g(value: float | None) -> str:
    return "-" if value is None else f"{value:.4g}"


def kept_runs(kept: Path = KEPT) -> list[Path]:
    """The kept runs, by configuration and then from the coarsest dx."""

    def order(path: Path) -> tuple[str, float, str]:
        config, _, rest = path.name.partition("_dx")
        dx, _, variant = rest.partition("_")
        return config, -float(dx), variant

    found = [p for p in kept.glob("config*_dx*") if (p / "summary.json").exists()]
    return sorted(found, key=order)


def window_table(kept: Path = KEPT) -> list[str]:
    """The 20-wave runs in one table (for cases/saville/VALIDATION.md): per configuration and
    dx, Q* over waves 2-20 and 2-6, the wave volumes' mean and spread, the offshore heights,
    the still-water level's fall, and what the run cost."""
    lines = [
        "| case | dx (m) | integrator | density treatment | particles | wall time (s) | CPU "
        "| commit | Q*, waves 2-20 | Q*, waves 2-6 "
        "| volume per wave, 2-20 (m^2/m) | heights at x = 7 m within 10 % of H (max - min) | "
        "incident heights at x = 7 m within 10 % of H | incident first harmonic (2 a1) within "
        "10 % of H | level fall (m) | status |",
        "|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|",
    ]
    for path in kept_runs(kept):
        summary, block, short = analysed(path)
        record = json.loads((path / "script_run.json").read_text(encoding="utf-8"))
        if not summary["inputs"]["flume"]["shape"].get("basin_returns", False):
            continue  # the page has the run without the return; the table compares like runs
        window = block.get("window") or {}
        heights = window_values(block["waves"], "offshore_height_m")
        incident = window_values(block["waves"], "offshore_incident_height_m")
        first = window_values(block["waves"], FIRST_HARMONIC)
        spread = (
            f"{_g(window.get('wave_volume_mean_m2'))} +- {_g(window.get('wave_volume_std_m2'))}"
        )
        lines.append(
            f"| {summary['case']} | {summary['particle_spacing_m']:g} | {integrator(summary)} | "
            f"{density_treatment(summary, [path / 'script_run.json'], ROOT)} | "
            f"{summary['particles']['total']:,} | {summary['wall_time_s']:,.0f} | {cpu(record)} | "
            f"{commits(record)} | {_g(block['q_star'])} | {_g(short.get('q_star'))} | "
            f"{spread} | {within_target(heights)} | "
            f"{within_target(incident) if incident else '-'} | "
            f"{within_target(first) if first else '-'} | "
            f"{_fall(summary['balance']):.3f} | "
            f"{summary['status']} |"
        )
    return lines


def variant_table(kept: Path = KEPT) -> list[str]:
    """Each variant run (VARIANTS) against the run it varies: the difference of Q* over waves
    2-20, and how well 19 waves can know it, from the per-wave volumes' differences (their
    standard deviation, the standard error of their mean, and the waves a 3 % standard error
    would take)."""
    lines = [
        "| run | against | Q*, waves 2-20 | its Q* | difference | standard deviation of the "
        "per-wave differences (m^2/m) | standard error of their mean, of the volume per wave "
        "| waves for a 3 % standard error |",
        "|---|---|---|---|---|---|---|---|",
    ]
    by_variant: dict[tuple[str, str], list[tuple[float, float, int]]] = {}
    for path in kept_runs(kept):
        base_name, _, variant = path.name.rpartition("_")
        base = kept / base_name
        if variant not in VARIANTS or not (base / "summary.json").exists():
            continue
        _, block, _ = analysed(path)
        _, base_block, _ = analysed(base)
        volumes = window_values(block["waves"], "overtopped_volume_m2")
        base_volumes = window_values(base_block["waves"], "overtopped_volume_m2")
        differences = np.subtract(volumes, base_volumes)
        spread = float(np.std(differences, ddof=1))
        error = spread / np.sqrt(differences.size) / float(np.mean(base_volumes))
        difference = block["q_star"] / base_block["q_star"] - 1
        resolution = base_name.partition("_")[2]
        found = (difference, error, differences.size)
        by_variant.setdefault((variant, resolution), []).append(found)
        lines.append(
            f"| {path.name} | {base_name} | {_g(block['q_star'])} | {_g(base_block['q_star'])} "
            f"| {difference:+.1%} | {spread:.3f} | {error:.1%} "
            f"| {differences.size * (error / 0.03) ** 2:.0f} |"
        )
    lines += [
        _pooled_row(variant, resolution, found)
        for (variant, resolution), found in by_variant.items()
        if len(found) > 1
    ]
    return lines


def _pooled_row(variant: str, resolution: str, found: list[tuple[float, float, int]]) -> str:
    """The mean of a variant's relative differences of Q* over the configurations that have it
    at one resolution (``found``: difference, its standard error, waves), each configuration
    weighted alike; its standard error from theirs (the configurations' flows are
    independent), and the waves of all of them together that a 3 % one would take."""
    differences, errors, waves = np.array(found).T
    error = float(np.sqrt(np.sum(errors**2))) / differences.size
    waves = float(np.sum(waves)) * (error / 0.03) ** 2
    return (
        f"| {variant}, {resolution}: the mean of {differences.size} configurations | "
        f"the same configurations | | | {float(np.mean(differences)):+.1%} | | {error:.1%} "
        f"| {waves:.0f} in all |"
    )


def paddle_figure(runs: list[Path]) -> list[str]:
    """The absorbing paddle's offset from its target motion over each run that wrote
    paddle.csv, in FIGURE; the page's lines that show it (none without such a run)."""
    with_series = [path for path in runs if (path / "paddle.csv").exists()]
    if not with_series:
        return []
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(7, 3.4))
    for path in with_series:
        series = np.genfromtxt(path / "paddle.csv", names=True, delimiter=",")
        summary = json.loads((path / "summary.json").read_text(encoding="utf-8"))
        record = json.loads((path / "script_run.json").read_text(encoding="utf-8"))
        (line,) = ax.plot(
            series["t"],
            series["absorption_offset_m"],
            lw=0.8,
            label=f"{path.name} ({record['commit']})",
        )
        limit = offset_limit(path, summary)
        for sign in (-1, 1):
            ax.axhline(sign * limit, color=line.get_color(), ls="--", lw=0.6)
    ax.set_xlabel("t (s)")
    ax.set_ylabel("absorption offset (m)")
    ax.set_title(
        "Absorbing paddle: offset from the target motion (dashed: stroke limit)", fontsize=9
    )
    ax.legend(fontsize=7, loc="lower right")
    fig.tight_layout()
    save_figure(fig, FIGURE)
    plt.close(fig)
    return [f"![absorbing paddle's offset]({FIGURE.name})", ""]


def page() -> str:
    title = "Saville overtopping over 20 waves (issue 15)"
    lines = page_header(title, "saville_long_runs.py", __doc__)
    lines += ["## All runs", "", *window_table(), ""]
    lines += ["## Variants against the run they vary", "", *variant_table(), ""]
    lines += paddle_figure(kept_runs())
    for path in kept_runs():
        lines += run_lines(path)
    return "\n".join(lines)


def run_spec(text: str) -> list[tuple[int, float, str]]:
    specs = []
    for item in text.split(","):
        config, dx, *variant = item.split(":")
        if variant and variant[0] not in VARIANTS:
            raise argparse.ArgumentTypeError(f"variant {variant[0]!r}: one of {list(VARIANTS)[1:]}")
        specs.append((int(config), float(dx), variant[0] if variant else ""))
    return specs


def main() -> None:
    def runs_option(parser: argparse.ArgumentParser) -> None:
        parser.add_argument(
            "--runs", type=run_spec, default=[(1, 0.1, "")], help="CONFIG:DX[:VARIANT],..."
        )

    description = __doc__.split("\n\n")[0]
    run_then_write(description, lambda a: a.runs, run, PAGE, page, ROOT, runs_option)
