"""PNG plots of a finished or running case: gauge and pressure series, the overtopped volume and
discharge with the averaging window, the spectra of each wave analysis beside its target sea,
and particle snapshots near the structure.

Every plot is drawn from the files a run writes (docs/reference/outputs.md), so a report can be made
while the run is going: a missing file means a missing plot and a note, never an error. Figures
are drawn on matplotlib's Agg canvas through :class:`matplotlib.figure.Figure` (no pyplot, no
display, safe in worker threads).
"""

from __future__ import annotations

import json
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import numpy as np
from matplotlib.figure import Figure

from sphflume.analysis.spectral import welch_spectrum
from sphflume.analysis.spectral_split import split_spectra
from sphflume.output.series import CsvSeries
from sphflume.output.vtu import PARTICLE_KINDS, read_pvd
from sphflume.wavemaker.sea_state import jonswap

__all__ = ["ReportError", "write_report"]

FLUID = PARTICLE_KINDS["fluid"]
RETIRED = PARTICLE_KINDS["retired"]  # fluid that left the domain, parked below it
DPI = 120


class ReportError(Exception):
    """The folder holds nothing a report can be drawn from."""


def write_report(
    run_dir: str | Path,
    plots_dir: str | Path | None = None,
    *,
    snapshots: int = 4,
    color: str = "pressure",
    x_range: tuple[float, float] | None = None,
    times: Sequence[float] | None = None,
) -> tuple[list[Path], list[str]]:
    """Draw every plot the run's files allow into ``plots_dir`` (default ``run_dir/report``).

    Parameters
    ----------
    run_dir
        Output folder of ``sphflume run`` (finished or still running).
    snapshots
        How many particle snapshots to show, evenly spread over those written.
    color
        ``"pressure"`` (kPa) or ``"speed"`` (m/s) for the fluid particles.
    x_range
        Horizontal window of the snapshots (m); default: around the overtopping line when the
        case has one, else the whole flume.
    times
        Show the snapshots nearest these times (s) instead of ``snapshots`` spread evenly, so
        that two runs can be shown at the same instants.

    Returns
    -------
    (written, notes)
        The PNG files written and a note for each plot that could not be drawn.
    """
    run_dir = Path(run_dir)
    if not run_dir.is_dir():
        raise ReportError(f"{run_dir} is not a folder")
    if color not in ("pressure", "speed"):
        raise ValueError(f"color must be 'pressure' or 'speed', got {color!r}")
    files = ("summary.json", "gauges.csv", "pressure.csv", "overtopping.csv", "particles.pvd")
    if not any((run_dir / name).exists() for name in files):
        raise ReportError(f"{run_dir} holds no run outputs (none of {', '.join(files)})")
    plots_dir = Path(plots_dir) if plots_dir is not None else run_dir / "report"
    plots_dir.mkdir(parents=True, exist_ok=True)
    summary = _read_summary(run_dir)
    notes = []
    if summary is None:
        notes.append("no summary.json (the run is going or was stopped): no averaging window")
    title = _title(run_dir, summary)
    written = []
    series_plots = (
        ("gauges.csv", "gauges.png", "surface elevation (m)", 1.0),
        ("pressure.csv", "pressure.png", "pressure (kPa)", 1e-3),
    )
    for source, target, label, scale in series_plots:
        series = _load_series(run_dir / source, notes)
        if series is not None:
            written.append(_plot_series(series, plots_dir / target, title, label, scale))
    overtopping = _load_series(run_dir / "overtopping.csv", notes)
    if overtopping is not None:
        block = (summary or {}).get("overtopping") or {}
        written.append(_plot_overtopping(overtopping, block, plots_dir / "overtopping.png", title))
    gauges = _load_series(run_dir / "gauges.csv", [])
    for entry in (summary or {}).get("wave_analysis") or ():
        if gauges is not None and "spectrum" in entry:
            path = plots_dir / f"spectrum_{entry['name']}.png"
            written.append(_plot_spectrum(gauges, entry, path, title))
    if (run_dir / "particles.pvd").exists():
        path = _plot_snapshots(run_dir, summary, plots_dir, title, snapshots, color, x_range, times)
        if path is None:
            notes.append("particles.pvd lists no readable snapshot yet")
        else:
            written.append(path)
    else:
        notes.append("no particles.pvd: no snapshots")
    return written, notes


def _plot_spectrum(gauges: CsvSeries, entry: dict[str, Any], path: Path, title: str) -> Path:
    """The first gauge's spectrum over the analysis window, the incident and reflected spectra
    of an array, and the target sea's JONSWAP spectrum, as summary.json's block made them."""

    t = gauges.column("t")
    window = entry["window"]
    inside = (t >= window["t_start_s"]) & (t <= window["t_end_s"])
    segment = entry["spectrum"]["segment_s"]
    records = np.array([gauges.column(name)[inside] for name in entry["gauges"]])
    measured = welch_spectrum(t[inside], records[0], segment)
    figure = Figure(figsize=(8, 4.5), layout="constrained")
    ax = figure.subplots()
    first = entry["gauges"][0]
    ax.plot(measured.frequency, measured.density, lw=1.2, label=f"{first} (measured)")
    split = entry.get("split")
    if split is not None:
        parts = split_spectra(t[inside], records, entry["x_m"], split["depth_m"], segment)
        ax.plot(parts.incident.frequency, parts.incident.density, lw=1.2, label="incident")
        ax.plot(parts.reflected.frequency, parts.reflected.density, lw=1.0, label="reflected")
    target = entry.get("target") or {}
    if "gamma" in target:
        f = np.linspace(1e-3, float(measured.frequency[-1]), 2000)
        s = jonswap(f, target["hm0_m"], target["tp_s"], target["gamma"])
        ax.plot(f, s, "k--", lw=1.0, label=f"target JONSWAP, Hm0 {target['hm0_m']:g} m")
    band = entry["spectrum"].get("band_hz")
    if band:
        ax.axvspan(*band, color="0.9", zorder=0, label="band of the statistics")
        ax.set_xlim(0.0, 1.5 * band[1])
    ax.set_xlabel("f (Hz)")
    ax.set_ylabel("S (m$^2$/Hz)")
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8)
    settings = entry["spectrum"]
    figure.suptitle(
        f"{title}\nwave analysis {entry['name']}: t = {window['t_start_s']:.3g}-"
        f"{window['t_end_s']:.3g} s, Welch {settings['segments']} x {settings['segment_s']:.3g} s "
        f"Hann segments, df = {settings['resolution_hz']:.3g} Hz",
        fontsize=10,
    )
    figure.savefig(path, dpi=DPI)
    return path


def _read_summary(run_dir: Path) -> dict[str, Any] | None:
    try:
        return json.loads((run_dir / "summary.json").read_text(encoding="utf-8"))
    except (OSError, ValueError):
        return None


def _title(run_dir: Path, summary: dict[str, Any] | None) -> str:
    if summary is None:
        return f"{run_dir.name} (running or stopped)"
    return (
        f"{summary.get('case', run_dir.name)}: {summary.get('status')}, "
        f"t = {summary.get('simulated_time_s', 0.0):.3g} s, dx = "
        f"{summary.get('particle_spacing_m', float('nan')):g} m"
    )


def _load_series(path: Path, notes: list[str]) -> CsvSeries | None:
    if not path.exists():
        return None
    try:
        series = CsvSeries.load(path)
    except (OSError, ValueError) as error:
        notes.append(f"{path.name} unreadable: {error}")
        return None
    if len(series) == 0:
        notes.append(f"{path.name} has no rows yet")
        return None
    return series


def _plot_series(series: CsvSeries, path: Path, title: str, label: str, scale: float) -> Path:
    """One panel per column against time, stacked with a shared time axis."""
    names = series.columns[1:]
    data = series.to_array()
    figure = Figure(figsize=(9, 1.6 + 1.4 * len(names)), layout="constrained")
    axes = figure.subplots(len(names), 1, sharex=True, squeeze=False)[:, 0]
    for ax, name in zip(axes, names, strict=True):
        ax.plot(data[:, 0], scale * data[:, series.columns.index(name)], lw=0.9)
        ax.set_ylabel(name)
        ax.grid(alpha=0.3)
    axes[-1].set_xlabel("t (s)")
    figure.suptitle(f"{title}\n{label}", fontsize=10)
    figure.savefig(path, dpi=DPI)
    return path


def _plot_overtopping(series: CsvSeries, block: dict[str, Any], path: Path, title: str) -> Path:
    """Cumulative volume and discharge, the averaging window shaded and Q* written on it."""
    t, volume = series.column("t"), series.column("volume_m2")
    discharge = series.column("discharge_m2_s")
    figure = Figure(figsize=(9, 5), layout="constrained")
    top, bottom = figure.subplots(2, 1, sharex=True)
    top.plot(t, volume, lw=1.0)
    top.set_ylabel("overtopped volume (m$^2$/m)")
    bottom.plot(t, discharge, lw=0.7)
    bottom.set_ylabel("discharge (m$^2$/s)")
    bottom.set_xlabel("t (s)")
    window = block.get("window") or {}
    start, end = window.get("t_start_s"), window.get("t_end_s")
    if start is not None and end is not None:
        label = (
            f"waves {window.get('first_wave')}-{window.get('last_wave')}"
            if "first_wave" in window
            else "window"
        )
        for ax in (top, bottom):
            ax.axvspan(start, end, color="tab:orange", alpha=0.15, label=label)
        mean = block.get("mean_discharge_m2_s")
        if mean is not None:
            bottom.plot([start, end], [mean, mean], color="tab:red", lw=1.5, label="mean")
        top.legend(loc="upper left", fontsize=8)
    text = []
    if block.get("q_star") is not None:
        text.append(f"Q* = {block['q_star']:.3g}")
    if block.get("eurotop_2018_q_star") is not None:
        text.append(f"EurOtop 2018: {block['eurotop_2018_q_star']:.3g}")
    reference = block.get("reference") or {}
    if reference.get("value") is not None:
        text.append(f"reference: {reference['value']:.3g}")
    if block.get("message"):
        text.append(str(block["message"]))
    if text:
        top.text(0.99, 0.04, "\n".join(text), transform=top.transAxes, ha="right", fontsize=8)
    for ax in (top, bottom):
        ax.grid(alpha=0.3)
    figure.suptitle(f"{title}\novertopping at x = {block.get('line_x_m', '?')} m", fontsize=10)
    figure.savefig(path, dpi=DPI)
    return path


def _nearest(times: Sequence[float], available: Sequence[float]) -> list[int]:
    """The index of the entry nearest each time (once each, in time order)."""
    return sorted({int(np.argmin(np.abs(np.asarray(available) - t))) for t in times})


def _pick(count: int, available: int) -> list[int]:
    """``count`` indices spread evenly over ``available`` entries, the last included."""
    if available <= count:
        return list(range(available))
    return sorted({round(k) for k in np.linspace(0, available - 1, count)})


def _read_snapshot(path: Path) -> dict[str, np.ndarray] | None:
    import meshio

    try:
        mesh = meshio.read(path)
    except Exception:  # a snapshot being replaced, or truncated by a killed run
        return None
    data = mesh.point_data
    velocity = np.asarray(data["velocity"])
    return {
        "x": mesh.points[:, 0],
        "z": mesh.points[:, 2],
        "kind": np.asarray(data["kind"]).ravel(),
        "pressure": np.asarray(data["pressure"]).ravel(),
        "speed": np.hypot(velocity[:, 0], velocity[:, 2]),
    }


def _window(
    x_all: np.ndarray, summary: dict[str, Any] | None, x_range: Sequence[float] | None
) -> tuple[float, float]:
    x_min, x_max = float(np.nanmin(x_all)), float(np.nanmax(x_all))
    if x_range is not None:
        return float(x_range[0]), float(x_range[1])
    line = ((summary or {}).get("overtopping") or {}).get("line_x_m")
    if line is None:
        return x_min, x_max
    span = x_max - x_min
    return max(x_min, line - 0.3 * span), min(x_max, line + 0.15 * span)


def _plot_snapshots(
    run_dir: Path,
    summary: dict[str, Any] | None,
    plots_dir: Path,
    title: str,
    count: int,
    color: str,
    x_range: Sequence[float] | None,
    times: Sequence[float] | None = None,
) -> Path | None:
    """A few particle snapshots, fluid coloured by pressure or speed, walls in grey."""
    try:
        entries = read_pvd(run_dir / "particles.pvd")
    except (OSError, ValueError):
        return None
    shown = []
    if times and entries:
        picked = _nearest(times, [e.time for e in entries])
    else:
        picked = _pick(count, len(entries))
    for index in picked:
        snapshot = _read_snapshot(run_dir / entries[index].file)
        if snapshot is not None:
            shown.append((entries[index].time, snapshot))
    if not shown:
        return None
    x0, x1 = _window(shown[0][1]["x"], summary, x_range)
    scale, unit = (1e-3, "pressure (kPa)") if color == "pressure" else (1.0, "speed (m/s)")
    inside = [(s["x"] >= x0) & (s["x"] <= x1) for _, s in shown]
    values = np.concatenate(
        [
            scale * s[color][keep & (s["kind"] == FLUID)]
            for (_, s), keep in zip(shown, inside, strict=True)
        ]
    )
    values = values[np.isfinite(values)]
    low, high = np.percentile(values, [1, 99]) if values.size else (0.0, 1.0)
    z_all = np.concatenate([s["z"][keep] for (_, s), keep in zip(shown, inside, strict=True)])
    z0, z1 = float(np.nanmin(z_all)), float(np.nanmax(z_all))
    aspect = (z1 - z0) / max(x1 - x0, 1e-9)
    height = float(np.clip(9 * aspect, 1.2, 4.0))
    figure = Figure(figsize=(10, 0.8 + (height + 0.4) * len(shown)), layout="constrained")
    axes = figure.subplots(len(shown), 1, sharex=True, squeeze=False)[:, 0]
    mappable = None
    for ax, (time, snapshot), keep in zip(axes, shown, inside, strict=True):
        fluid = keep & (snapshot["kind"] == FLUID)
        solid = keep & (snapshot["kind"] != FLUID) & (snapshot["kind"] != RETIRED)
        size = float(np.clip(3000.0 / max(np.count_nonzero(keep), 1), 0.3, 12.0))
        ax.scatter(snapshot["x"][solid], snapshot["z"][solid], s=size, c="0.45", lw=0)
        mappable = ax.scatter(
            snapshot["x"][fluid],
            snapshot["z"][fluid],
            s=size,
            c=scale * snapshot[color][fluid],
            cmap="viridis",
            vmin=low,
            vmax=high,
            lw=0,
        )
        ax.set_xlim(x0, x1)
        ax.set_ylim(z0, z1)
        ax.set_aspect("equal", adjustable="box")
        ax.set_ylabel("z (m)")
        ax.set_title(f"t = {time:.3g} s", fontsize=9, loc="left")
    axes[-1].set_xlabel("x (m)")
    if mappable is not None:
        figure.colorbar(mappable, ax=list(axes), label=unit, shrink=0.8)
    figure.suptitle(title, fontsize=10)
    path = plots_dir / f"snapshots_{color}.png"
    figure.savefig(path, dpi=DPI)
    return path
