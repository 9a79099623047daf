"""What a finished run reports: the summary.json data of a simulation and the lines printed
from it."""

from __future__ import annotations

from typing import Any

import numpy as np
from rich.console import Console

from sphflume.analysis.wave_analysis import wave_analysis_line
from sphflume.build.setup import (
    Setup,
)
from sphflume.geometry.lattice import FLUID, RETIRED
from sphflume.simulation.model import Model, outside


def lost_particles(model: Model, box: tuple[float, float, float, float]) -> np.ndarray:
    """Ids of the fluid outside the domain: retired, or gone since the last re-sort."""
    p = model.particles
    return model.ids[((p.kind == FLUID) & outside(p, box)) | (p.kind == RETIRED)]


def drained_block(setup: Setup, model: Model) -> dict[str, Any]:
    """What a draining basin removed, and the fall of the still-water level it implies (the
    volume spread over the still-water surface seaward of the structure)."""
    if setup.drain_zone is None:
        return {}
    x_lo, x_hi = setup.profile.water_x_range
    block = {
        "drained_particles": model.drained_particles,
        "drained_volume_m2": model.drained_volume,
        "still_water_level_fall_m": (model.drained_volume - model.returned_volume) / (x_hi - x_lo),
    }
    if setup.return_zone is not None:
        block["returned_particles"] = model.returned_particles
        block["returned_volume_m2"] = model.returned_volume
    return block


def fluid_extent(model: Model) -> dict[str, float | None]:
    """Where the fluid in the domain reaches at the end of the run: a dam break's surge
    front is x_max_m (the quantity of a resolution study, `sphflume study`)."""
    p = model.particles
    fluid = p.kind == FLUID
    if not fluid.any():
        return {"x_min_m": None, "x_max_m": None, "z_max_m": None}
    x, z = p.x[fluid], p.z[fluid]
    return {"x_min_m": float(x.min()), "x_max_m": float(x.max()), "z_max_m": float(z.max())}


def print_summary(console: Console, data: dict[str, Any]) -> None:
    style = "green" if data["status"] == "completed" else "bold red"
    headline = f"[{style}]{data['status']}[/]"
    console.print(f"{headline}: {data['message']}" if data["message"] else headline)
    rate = data["particle_steps_per_s"] or 0.0
    console.print(
        f"{data['steps']:,} steps to t = {data['simulated_time_s']:.4g} s in "
        f"{data['wall_time_s']:.1f} s (+{data['compile_time_s']:.1f} s compile), "
        f"{rate / 1e6:.2f} M particle-steps/s; particles lost: "
        f"{data['balance']['particles_lost']}",
        highlight=False,
    )
    overtopping = data.get("overtopping")
    if overtopping:
        console.print(overtopping_line(overtopping), highlight=False)
    for entry in data.get("wave_analysis") or ():
        console.print(wave_analysis_line(entry), highlight=False)


def overtopping_line(block: dict[str, Any]) -> str:
    text = f"overtopped volume {block['volume_m2']:.4g} m^2/m"
    window = block.get("window")
    if block.get("q_star") is not None and window:
        span = f"t = {window['t_start_s']:.2f}-{window['t_end_s']:.2f} s"
        if "first_wave" in window:
            span = f"waves {window['first_wave']}-{window['last_wave']} ({span})"
        text += f"; Q* = {block['q_star']:.4g} over {span}"
        if block.get("pov") is not None:
            text += f", Pov = {block['pov']:.2f}"
    elif block.get("message"):
        text += f"; {block['message']}"
    if block.get("eurotop_2018_q_star") is not None:
        text += f"; EurOtop 2018: {block['eurotop_2018_q_star']:.3g}"
    if block.get("relative_error") is not None:
        text += f"; error against the reference: {block['relative_error']:+.1%}"
    return text
