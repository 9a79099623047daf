"""The run's measurements: gauges, pressure probes, the overtopping line and an absorbing
paddle's motion, each sampled on the probe schedule into its CSV series, and the overtopping
statistics for the summary."""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np

from sphflume.analysis.reflection import (
    ArrayGeometry,
    RegularSplit,
    harmonics_for,
    split_regular,
)
from sphflume.analysis.sea_overtopping import sea_overtopping_block
from sphflume.analysis.wave_analysis import wave_analysis_block
from sphflume.build.setup import Setup
from sphflume.build.waves import OFFSHORE_GAUGE, incident_array, wave_numbers
from sphflume.case.schema import BeachStructureShape
from sphflume.case.wavemakers import IRREGULAR_WAVEMAKERS
from sphflume.output.series import CsvSeries
from sphflume.probes.gauges import PressureProbes, WaveGauges
from sphflume.probes.overtopping import (
    OvertoppingLine,
    eurotop_2018,
    gauge_wave_heights,
    mean_overtopping,
    per_wave_volumes,
    wave_starts,
)
from sphflume.sph.kernels import support_radius
from sphflume.time_stepping.schedule import Every
from sphflume.wavemaker.absorption import AbsorbingPiston


class Recorder:
    """Samples every probe of a case at the probe times and keeps their CSV series (a
    :class:`~sphflume.output.writers.Writer` of the run)."""

    name = "recorder"  # a checkpoint's group of its state

    def __init__(self, setup: Setup, out_dir: Path, kernel: Any, ids, x, kind, motion=None):
        case, profile = setup.case, setup.profile
        self.schedule = Every(case.output.probe_interval)
        support = support_radius(kernel)
        self.setup = setup
        self.gauges = self.gauge_series = None
        self.probes = self.probe_series = None
        self.line = self.line_series = None
        self.paddle = self.paddle_series = None
        if isinstance(motion, AbsorbingPiston):
            self.paddle = motion
            self.paddle_series = CsvSeries(
                out_dir / "paddle.csv",
                ["t", "displacement_m", "absorption_offset_m"],
                "absorbing paddle: the face's displacement from rest (m) and the part of it "
                "the absorption added to the target motion (m)",
            )
        if case.gauges:
            beds = [profile.bed_level_at(g.x) for g in case.gauges]
            self.gauges = WaveGauges(
                [g.name for g in case.gauges],
                [g.x for g in case.gauges],
                beds,
                profile.wall_top,
                profile.still_water_level,
                setup.dx,
                kernel,
                support,
            )
            positions = ", ".join(f"{g.name} x = {g.x:g} m" for g in case.gauges)
            self.gauge_series = CsvSeries(
                out_dir / "gauges.csv",
                ["t", *self.gauges.names],
                f"free-surface elevation above still water (m) at {positions}",
            )
        if case.pressure_probes:
            probes = case.pressure_probes
            self.probes = PressureProbes(
                [p.name for p in probes], [(p.x, p.z) for p in probes], kernel, support
            )
            positions = ", ".join(f"{p.name} ({p.x:g}, {p.z:g}) m" for p in probes)
            self.probe_series = CsvSeries(
                out_dir / "pressure.csv",
                ["t", *self.probes.names],
                f"Shepard-interpolated pressure (Pa) at {positions}",
            )
        if setup.overtopping_x is not None:
            self.line = OvertoppingLine(setup.overtopping_x, ids, x, kind)
            self.line_series = CsvSeries(
                out_dir / "overtopping.csv",
                ["t", "volume_m2", "discharge_m2_s"],
                f"overtopped volume per metre of width across x = {setup.overtopping_x:g} m "
                "(cumulative) and its rate",
            )
        self._last = (0.0, 0.0)

    def seaward_again(self, ids: np.ndarray) -> None:
        """Particles given back to the flume (a returning basin) under the ids of drained
        ones: seaward of the line, and not a crossing."""
        if self.line is not None:
            self.line.landward[ids] = False

    def start(self, run: Any) -> None:
        """The first row of every series, at t = 0 (the files exist from the start)."""
        self.write(run)

    def write(self, run: Any) -> None:
        """Sample the running simulation's state (:meth:`sample`)."""
        p = run.model.particles
        self.sample(run.t, run.model.ids, p.x, p.z, p.kind, p.m, p.rho, run.pressures())

    def summary_items(self, run: Any) -> dict[str, Any]:
        """The overtopping statistics, the wave analysis and what each series holds."""
        return {
            "overtopping": self.summary(),
            "wave_analysis": wave_analysis_block(self.setup, self.gauge_series),
            "series": self.series_block(),
        }

    def sample(self, t: float, ids, x, z, kind, m, rho, pressure) -> None:
        volume = m / rho
        if self.gauges is not None:
            self.gauge_series.append([t, *self.gauges.sample(x, z, volume, kind)])
        if self.probes is not None:
            self.probe_series.append([t, *self.probes.sample(x, z, volume, kind, pressure)])
        if self.line is not None:
            total = self.line.sample(ids, x, kind, m, rho)
            t_prev, v_prev = self._last
            rate = (total - v_prev) / (t - t_prev) if t > t_prev else 0.0
            self.line_series.append([t, total, rate])
            self._last = (t, total)
        if self.paddle is not None:
            displacement = float(self.paddle.displacement(t, 0.0))
            offset = displacement - float(self.paddle.target.displacement(t, 0.0))
            self.paddle_series.append([t, displacement, offset])

    def state(self) -> dict[str, Any]:
        """What a checkpoint must hold to continue the series (the CSV rows are in their files)."""
        if self.line is None:
            return {}
        t_last, volume_last = self._last
        return {
            "landward": self.line.landward.copy(),
            "volume": self.line.volume,
            "t_last": t_last,
            "volume_last": volume_last,
        }

    def resume(self, t: float, state: dict[str, Any]) -> None:
        """Continue from a checkpoint at time t: the series read back from their files without
        the rows after t (a run killed after its checkpoint wrote some), the line's state."""
        for name in ("gauge_series", "probe_series", "line_series", "paddle_series"):
            series = getattr(self, name)
            if series is not None and series.path.exists():
                loaded = CsvSeries.load(series.path, series.description)
                loaded.truncate_after(t)
                loaded.flush()
                setattr(self, name, loaded)
        if self.line is not None:
            self.line.landward[:] = state["landward"]
            self.line.volume = float(state["volume"])
            self._last = (float(state["t_last"]), float(state["volume_last"]))

    def flush(self) -> None:
        for series in self._series():
            series.flush()

    def series_block(self) -> dict[str, Any]:
        """The ``series`` block of summary.json: what each CSV file holds and its columns'
        units (the files themselves start with their header line, for any reader)."""
        units = {
            "gauges.csv": "m",
            "pressure.csv": "Pa",
            "overtopping.csv": {"volume_m2": "m^2/m", "discharge_m2_s": "m^2/s per m"},
            "paddle.csv": "m",
        }
        block = {}
        for series in self._series():
            unit = units[series.path.name]
            columns = {"t": "s"} | {
                c: unit[c] if isinstance(unit, dict) else unit for c in series.columns[1:]
            }
            block[series.path.name] = {"description": series.description, "units": columns}
        return block

    def _series(self) -> list[CsvSeries]:
        candidates = (self.gauge_series, self.probe_series, self.line_series, self.paddle_series)
        return [series for series in candidates if series is not None]

    def summary(self) -> dict[str, Any] | None:
        """The ``overtopping`` block of summary.json (None when the case has no line)."""
        if self.line_series is None or len(self.line_series) == 0:
            return None
        return line_summary(self.setup, self.line_series.to_array(), self.gauge_series)


def line_summary(
    setup: Setup,
    line: np.ndarray,
    gauges: CsvSeries | None,
    waves: tuple[int, int] | None = None,
) -> dict[str, Any]:
    """The ``overtopping`` block: an irregular sea's (a time window, the sea at the toe) or a
    regular wave's (a window of waves, ``waves`` = (first, last) instead of the case's)."""
    if isinstance(setup.case.wavemaker, IRREGULAR_WAVEMAKERS):
        if waves is not None:
            raise ValueError(
                "a window of waves is for regular waves: an irregular sea's window is the "
                "[[wave_analysis]] named toe's start and end"
            )
        return sea_overtopping_block(setup, line, gauges)
    toe, offshore = gauge_columns(gauges, incident_array(setup.case))
    return overtopping_block(setup, line, toe, offshore, waves)


def gauge_columns(
    gauges: CsvSeries | None, array: tuple[str, ...] = ()
) -> tuple[np.ndarray | None, tuple[np.ndarray, np.ndarray] | None]:
    """The ``toe`` gauge's elevation and the ``offshore`` gauge's (t, elevation), where the
    case has them; with ``array`` (:func:`~sphflume.build.waves.incident_array`, the offshore gauge
    first) the elevation is that of every gauge of the array, a row each."""
    if gauges is None:
        return None, None
    toe = gauges.column(TOE_GAUGE) if TOE_GAUGE in gauges.columns else None
    offshore = None
    if OFFSHORE_GAUGE in gauges.columns:
        t = gauges.column("t")
        if len(array) > 1 and all(name in gauges.columns for name in array):
            offshore = (t, np.array([gauges.column(name) for name in array]))
        else:  # no array, or a series written before the case named it: no split
            offshore = (t, gauges.column(OFFSHORE_GAUGE))
    return toe, offshore


TOE_GAUGE = "toe"


def overtopping_block(
    setup: Setup,
    line: np.ndarray,
    toe: np.ndarray | None,
    offshore: tuple[np.ndarray, np.ndarray] | None = None,
    waves: tuple[int, int] | None = None,
) -> dict[str, Any]:
    """The ``overtopping`` block of summary.json from the overtopping line's series (rows of
    t, volume, ...), the ``toe`` gauge's elevation at the same times (None without one) and
    the ``offshore`` gauge's (t, elevation) for the height of each wave; ``waves`` =
    (first, last) replaces the case's window."""
    case = setup.case
    wave_height, period = wave_parameters(setup)
    first_wave, last_wave = waves or (case.overtopping.first_wave, case.overtopping.last_wave)
    t, volume = line[:, 0], line[:, 1]
    block: dict[str, Any] = {
        "line_x_m": setup.overtopping_x,
        "volume_m2": float(volume[-1]),
        "wave_height_m": wave_height,
        "period_s": period,
    }
    if wave_height is None:
        block["message"] = "no wavemaker: no mean discharge"
        return block
    result = mean_overtopping(
        t,
        volume,
        toe_eta=toe,
        wave_height=wave_height,
        period=period,
        first_wave=first_wave,
        last_wave=last_wave,
        g=setup.g,
    )
    block.update(
        window={
            "first_wave": first_wave,
            "last_wave": last_wave,
            "t_start_s": result.window_start_s,
            "t_end_s": result.window_end_s,
            "convention": result.convention,
        },
        waves_detected=result.waves_detected,
        mean_discharge_m2_s=result.mean_discharge_m2_s,
        q_star=result.q_star,
        event_volumes_m2=result.event_volumes_m2,
        message=result.message,
        waves=_per_wave(setup, t, volume, result.wave_starts_s, offshore, wave_height, period),
    )
    if result.q_star is not None:
        # the window holds waves first_wave .. last_wave - 1, whole
        inside = [w["overtopped_volume_m2"] for w in block["waves"][first_wave - 1 : last_wave - 1]]
        block["window"]["wave_volume_mean_m2"] = float(np.mean(inside))
        block["window"]["wave_volume_std_m2"] = (
            float(np.std(inside, ddof=1)) if len(inside) > 1 else None
        )
    shape = case.flume.shape
    if isinstance(shape, BeachStructureShape):
        block["eurotop_2018_q_star"] = eurotop_2018(
            wave_height, period, shape.structure_slope, shape.crest_freeboard, setup.g
        )
    if case.reference is not None and case.reference.is_q_star:
        block["reference"] = {"value": case.reference.value, "source": case.reference.source}
        if result.q_star is not None:
            block["relative_error"] = (result.q_star - case.reference.value) / (
                case.reference.value
            )
    return block


def _per_wave(setup, t, volume, starts, offshore, wave_height, period) -> list[dict[str, Any]]:
    """Each wave counted at the structure: its times, its overtopped volume, and the height of
    the wave of the same number at the offshore gauge (max - min: incident and reflected waves
    together); with an incident array, that wave's incident height (crest to trough, and twice
    its first harmonic's amplitude) and reflection there."""
    heights, splits = [], []
    if offshore:
        t_gauge, eta = offshore
        eta_offshore = eta if eta.ndim == 1 else eta[0]
        starts_offshore = wave_starts(t_gauge, eta_offshore, wave_height, period)
        heights = gauge_wave_heights(
            t_gauge, eta_offshore, wave_height, period, starts=starts_offshore
        )
        if eta.ndim == 2:
            splits = _offshore_splits(setup, t_gauge, eta, wave_height, period, starts_offshore)
    rows = []
    for n, (start, end, overtopped, complete) in enumerate(
        per_wave_volumes(t, volume, starts), start=1
    ):
        rows.append(
            {
                "wave": n,
                "t_start_s": start,
                "t_end_s": end,
                "complete": complete,
                "overtopped_volume_m2": overtopped,
                "offshore_height_m": heights[n - 1] if n <= len(heights) else None,
            }
        )
        if splits:
            split = splits[n - 1] if n <= len(splits) else None
            rows[-1]["offshore_incident_height_m"] = split and split.incident_height
            rows[-1]["offshore_incident_first_harmonic_height_m"] = (
                split and split.incident_first_harmonic_height
            )
            rows[-1]["offshore_reflection"] = split and split.reflection
    return rows


def _offshore_splits(
    setup: Setup,
    t: np.ndarray,
    eta: np.ndarray,
    wave_height: float,
    period: float,
    starts: list[float],
) -> list[RegularSplit | None]:
    """Wave n at the offshore gauge (from its n-th start, ``starts``) split over the incident
    array."""
    x = {gauge.name: gauge.x for gauge in setup.case.gauges}
    names = incident_array(setup.case)
    geometry = ArrayGeometry.along(
        [x[name] for name in names],
        x[OFFSHORE_GAUGE],
        setup.profile.water_depth_at,
        period,
        setup.g,
    )
    depth = setup.profile.water_depth_at(x[OFFSHORE_GAUGE])
    harmonics = harmonics_for(wave_height, period, depth, setup.g)
    splits = split_regular(t, eta, geometry, period, starts, harmonics)
    found = {s.t_start: s for s in splits}
    return [found.get(start) for start in starts]


def wave_parameters(setup: Setup) -> tuple[float | None, float | None]:
    """Target wave height H (from the case, or from the stroke by Biesel) and period T."""
    waves = wave_numbers(setup.case, setup.profile)
    return (None, None) if waves is None else (waves.height, waves.period)
