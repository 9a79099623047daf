"""The figures by which runs of different codes on one Saville flume are compared, computed
alike from each run's series: Q* over a fixed window and over waves 2-6 by the run's own wave
count, the wave heights offshore and at the toe, the overtopping events' volumes.

A run's full series are large; :func:`metrics` reduces them to ``crosscode.json`` so that the
comparison page regenerates from kept files alone.
"""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

import numpy as np

from sphflume.analysis.flume_analysis import period_heights
from sphflume.output.series import CsvSeries
from sphflume.studies.resolution import richardson

# The window of the earlier comparisons with DualSPHysics (cases/saville/DIAGNOSIS.md): waves
# 2-6 of sphflume's first runs at the toe. The same times for every code.
FIXED_WINDOW = (14.75, 33.83)
OFFSHORE_PERIODS = range(1, 5)  # windows [kT, (k+1)T) at x = 7 m, before reflection returns
TOE_PERIODS = range(2, 7)
GENERATED = "<!-- written by scripts/saville_crosscode.py from the kept runs; do not edit -->"
COMPARED_DURATION = 40.0  # s: the wall times compared are for this much simulated time
GRAVITY = 9.81


def _finite(values: list[float]) -> list[float | None]:
    return [v if np.isfinite(v) else None for v in values]


def crest_depth_maxima(t: np.ndarray, depth: np.ndarray, period: float, periods: range) -> list:
    """The deepest water over the crest in each window [k T, (k + 1) T)."""
    out = []
    for k in periods:
        inside = (t >= k * period) & (t < (k + 1) * period) & np.isfinite(depth)
        out.append(float(depth[inside].max()) if inside.any() else None)
    return out


def fixed_window_q_star(t: np.ndarray, volume: np.ndarray, wave_height: float) -> float | None:
    """Q* from the volume gained over FIXED_WINDOW (None if the series does not reach it)."""
    t0, t1 = FIXED_WINDOW
    if t[-1] < t1:
        return None
    gained = float(np.interp(t1, t, volume) - np.interp(t0, t, volume))
    return gained / (t1 - t0) / (wave_height * np.sqrt(GRAVITY * wave_height))


def metrics(folder: Path, overtopping: dict[str, Any], period: float, wave_height: float) -> dict:
    """The comparison figures of the run whose ``gauges.csv`` and ``overtopping.csv`` are in
    ``folder``, with its overtopping block for waves 2-6."""
    gauges = CsvSeries.load(folder / "gauges.csv")
    line = CsvSeries.load(folder / "overtopping.csv").to_array()
    t = gauges.column("t")
    window = overtopping.get("window") or {}
    inside = [
        w
        for w in overtopping.get("waves") or []
        if window.get("t_end_s") is not None
        and window["t_start_s"] <= w["t_start_s"] < window["t_end_s"]
    ]
    volumes = [w["overtopped_volume_m2"] for w in inside]
    out = {
        "q_star_waves_2_6": overtopping.get("q_star"),
        "window_waves_2_6_s": [window.get("t_start_s"), window.get("t_end_s")],
        "q_star_fixed_window": fixed_window_q_star(line[:, 0], line[:, 1], wave_height),
        "fixed_window_s": list(FIXED_WINDOW),
        "event_volumes_m2": volumes,
        "mean_event_volume_m2": float(np.mean(volumes)) if volumes else None,
        "offshore_heights_m": _finite(
            period_heights(t, gauges.column("offshore"), period, OFFSHORE_PERIODS)
        ),
        "toe_heights_m": _finite(period_heights(t, gauges.column("toe"), period, TOE_PERIODS)),
        "offshore_periods": list(OFFSHORE_PERIODS),
        "toe_periods": list(TOE_PERIODS),
    }
    crest = folder / "crest.csv"
    if crest.exists():
        series = CsvSeries.load(crest)
        out["crest_depth_max_m"] = crest_depth_maxima(
            series.column("t"), series.column("depth_m"), period, TOE_PERIODS
        )
    return out


def write_metrics(path: Path, figures: dict) -> None:
    path.write_text(json.dumps(figures, indent=1) + "\n", encoding="utf-8")


def keep_run(folder: Path, kept: Path, summary: dict, overtopping: dict) -> Path:
    """Keep what the comparison needs of a finished run: its summary (with the overtopping
    block of waves 2-6), the per-wave table and ``crosscode.json``."""
    inputs = summary.get("inputs") or {}
    maker = inputs.get("wavemaker") or {}
    figures = metrics(
        folder, overtopping, maker.get("period", 4.73), maker.get("wave_height") or 1.0
    )
    kept.mkdir(parents=True, exist_ok=True)
    reduced = {k: v for k, v in summary.items() if k not in ("overtopping", "series")}
    reduced["overtopping"] = {k: v for k, v in overtopping.items() if k != "waves"}
    (kept / "summary.json").write_text(json.dumps(reduced, indent=1) + "\n", encoding="utf-8")
    write_wave_table(overtopping, kept / "waves.csv")
    write_metrics(kept / "crosscode.json", figures)
    return kept


def write_wave_table(overtopping: dict, path: Path) -> None:
    """One row per wave of the overtopping block: its times, volume and offshore height."""
    columns = ["wave", "t_start_s", "t_end_s", "overtopped_volume_m2", "offshore_height_m"]
    lines = [",".join(columns)]
    for wave in overtopping.get("waves") or []:
        lines.append(",".join("" if wave.get(c) is None else f"{wave[c]:.6g}" for c in columns))
    path.write_text("\n".join(lines) + "\n", encoding="utf-8")


def load_kept(root: Path) -> dict[str, dict]:
    """Every kept run under ``root``: its name -> {"summary", "crosscode"}."""
    out = {}
    for path in sorted(root.glob("*/crosscode.json")):
        out[path.parent.name] = {
            "summary": json.loads((path.parent / "summary.json").read_text(encoding="utf-8")),
            "crosscode": json.loads(path.read_text(encoding="utf-8")),
        }
    return out


def wall_time_for(summary: dict, duration: float) -> float | None:
    """The run's wall time scaled to ``duration`` simulated seconds (runs of other lengths)."""
    wall, simulated = summary.get("wall_time_s"), summary.get("simulated_time_s")
    if not wall or not simulated:
        return None
    return wall * duration / simulated


def _machine(summary: dict) -> str:
    machine, threads = summary.get("machine") or "-", summary.get("threads")
    return machine if not threads else f"{machine}, {threads} thread{'s' * (threads > 1)}"


def _mean(values) -> float | None:
    finite = [v for v in values or [] if v is not None and np.isfinite(v)]
    return float(np.mean(finite)) if finite else None


def _cell(value, digits: str = ".4f") -> str:
    return "-" if value is None else format(value, digits)


def table_rows(config: int, runs: list[tuple[str, str, dict]]) -> list[str]:
    """Markdown rows of one configuration: (code, resolution, kept run) each."""
    rows = []
    for code, resolution, run in runs:
        figures, summary = run["crosscode"], run["summary"]
        wall = wall_time_for(summary, COMPARED_DURATION)
        rows.append(
            f"| {config} | {code} | {resolution} | {_cell(figures.get('q_star_fixed_window'))} | "
            f"{_cell(figures.get('q_star_waves_2_6'))} | "
            f"{_cell(_mean(figures.get('offshore_heights_m')), '.2f')} | "
            f"{_cell(_mean(figures.get('toe_heights_m')), '.2f')} | "
            f"{_cell(figures.get('mean_event_volume_m2'), '.2f')} | "
            f"{'-' if wall is None else f'{wall:,.0f}'} | {_machine(summary)} |"
        )
    return rows


TABLE_HEADER = [
    "| configuration | code | resolution | Q* over t = 14.75-33.83 s | Q* over waves 2-6 "
    "(own count) | H at x = 7 m, periods 1-4 (m) | H at the toe, periods 2-6 (m) | "
    "mean overtopping event, waves 2-5 (m^2/m) | wall time for 40 s simulated (s) | machine |",
    "|---|---|---|---:|---:|---:|---:|---:|---:|---|",
]


def _by_config(kept: dict[str, dict]) -> dict[int, list[tuple[float, dict]]]:
    """Kept runs named ``config{N}_dx{DX}`` (or ``..._dp{DP}``) by configuration, finest last."""
    out: dict[int, list[tuple[float, dict]]] = {}
    for name, run in kept.items():
        head, _, size = name.rpartition("_d")
        config = int(head.split("config")[1].split("_")[0])
        out.setdefault(config, []).append((float(size[1:]), run))
    for runs in out.values():
        runs.sort(key=lambda item: -item[0])
    return out


def _label(run: dict, size: float, symbol: str) -> str:
    solver = run["summary"].get("solver")
    return f"{symbol} {size:g} m" + (f" ({solver})" if solver else "")


def page(sphflume: dict, openfoam: dict, dualsphysics: dict) -> str:
    """The cross-code page: one table row per run, per configuration; sphflume's Q* against
    the finest OpenFOAM mesh's, and that mesh's change from the next coarser one."""
    codes = (
        ("sphflume", _by_config(sphflume), "dx"),
        ("OpenFOAM interFoam", _by_config(openfoam), "dx"),
        ("DualSPHysics 5.4", _by_config(dualsphysics), "dp"),
    )
    lines = [
        GENERATED,
        "",
        *TABLE_HEADER,
    ]
    against = [
        "",
        "| configuration | sphflume dx (m) | Q* / finest OpenFOAM Q* (fixed window) | "
        "OpenFOAM: finest / next mesh |",
        "|---|---|---:|---:|",
    ]
    for config in (1, 2, 3, 4):
        for code, runs, symbol in codes:
            rows = [(code, _label(run, size, symbol), run) for size, run in runs.get(config, [])]
            lines += table_rows(config, rows)
        foam = codes[1][1].get(config, [])
        if not foam:
            continue
        finest = foam[-1][1]["crosscode"]["q_star_fixed_window"]
        change = "-"
        if len(foam) > 1 and finest:
            coarser = foam[-2][1]["crosscode"]["q_star_fixed_window"]
            change = f"{finest / coarser:.3f} ({foam[-1][0]:g} / {foam[-2][0]:g} m)"
        for size, run in codes[0][1].get(config, []):
            q = run["crosscode"]["q_star_fixed_window"]
            ratio = "-" if not (q and finest) else f"{q / finest:.2f}"
            against.append(f"| {config} | {size:g} | {ratio} | {change} |")
    return "\n".join(lines + against) + "\n"


def resolution_rows(sphflume: dict, openfoam: dict) -> list[str]:
    """The resolution table of sphflume's Q* (waves 2-6) per configuration: each spacing's Q*
    and wall time, the Richardson extrapolation, and each spacing's error against the finest
    OpenFOAM mesh (the reference) and against the extrapolation."""
    lines = [
        "| configuration | Q* at dx 0.1 / 0.075 / 0.05 m | extrapolated (dx -> 0) | "
        "reference: finest OpenFOAM mesh | error against the reference, dx 0.1 / 0.075 / "
        "0.05 m | error against the extrapolation | wall time for 40 s (s) |",
        "|---|---|---|---|---|---|---|",
    ]
    foam = _by_config(openfoam)
    for config, runs in sorted(_by_config(sphflume).items()):
        dx = [size for size, _ in runs]
        q = [run["crosscode"]["q_star_waves_2_6"] for _, run in runs]
        walls = [wall_time_for(run["summary"], COMPARED_DURATION) for _, run in runs]
        extrapolation = richardson(dx, q)
        reference, label = None, "-"
        if foam.get(config):
            size, run = foam[config][-1]
            reference = run["crosscode"]["q_star_waves_2_6"]
            label = f"{_cell(reference)} (dx {size:g} m)"
        lines.append(
            f"| {config} | {' / '.join(_cell(v) for v in q)} | "
            f"{_cell(extrapolation.value)} ({extrapolation.note}) | {label} | "
            f"{_errors(q, reference)} | {_errors(q, extrapolation.value)} | "
            f"{' / '.join('-' if w is None else f'{w:,.0f}' for w in walls)} |"
        )
    return lines


def resolution_page(sphflume: dict, openfoam: dict) -> str:
    """The generated resolution table, as the Saville page includes it."""
    return "\n".join([GENERATED, "", *resolution_rows(sphflume, openfoam)]) + "\n"


def _errors(values: list, reference: float | None) -> str:
    if not reference:
        return "-"
    return " / ".join(
        "-" if v is None else f"{100.0 * (v / reference - 1.0):+.0f} %" for v in values
    )


def error_plot(path: Path, sphflume: dict, openfoam: dict) -> None:
    """Each configuration's |Q* - reference| / reference against the wall time, sphflume's
    spacings and OpenFOAM's coarser meshes, the reference the finest OpenFOAM mesh."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    figure, axes = plt.subplots(figsize=(7.0, 4.5))
    foam = _by_config(openfoam)
    for config, runs in sorted(_by_config(sphflume).items()):
        if not foam.get(config):
            continue
        reference = foam[config][-1][1]["crosscode"]["q_star_waves_2_6"]
        for code, marker, series in (("sphflume", "o", runs), ("OpenFOAM", "s", foam[config][:-1])):
            points = [
                (
                    wall_time_for(run["summary"], COMPARED_DURATION),
                    abs(run["crosscode"]["q_star_waves_2_6"] / reference - 1.0),
                )
                for _, run in series
                if run["crosscode"].get("q_star_waves_2_6") is not None
            ]
            points = [(w, e) for w, e in points if w]
            if points:
                axes.plot(
                    *zip(*points, strict=True),
                    marker=marker,
                    linestyle="-",
                    label=f"configuration {config}, {code}",
                )
    axes.set_xscale("log")
    axes.set_yscale("log")
    axes.set_xlabel("wall time for 40 s simulated (s)")
    axes.set_ylabel("|Q* / Q*(finest OpenFOAM mesh) - 1|")
    axes.set_title("Saville: error against the VOF flume's finest mesh")
    axes.grid(True, which="both", alpha=0.3)
    axes.legend(fontsize=7)
    figure.tight_layout()
    figure.savefig(path, dpi=100)
    plt.close(figure)
