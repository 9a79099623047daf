"""A standing wave in a closed tank: a cheap measure of the scheme's numerical wave damping.

The tank is a whole number of particle spacings long (a lattice that does not fit leaves a gap at
the end wall, and the strip of water next to it slumps into it). Its first symmetric mode,
eta = a cos(kx) sin(wt) with k = 2 pi / length and w^2 = g k tanh(kd) (or the mode of n whole
wavelengths, k = 2 pi n / length, which has the same two walls per n wavelengths of water),
starts at t = 0, the instant the surface is flat: the density is the hydrostatic one the model
starts with, and the velocity is linear theory's (z from still water, bed at z = -d)

    u = -a w cosh(k(z + d)) / sinh(kd) sin(kx),   w_z = a w sinh(k(z + d)) / sinh(kd) cos(kx).

The velocity field's projection on this mode, in units of a, is cos(wt) times the mode's
remaining amplitude; it ignores the acoustic noise and the lattice's settling, which carry
kinetic energy of the same order as a small wave. Physically the amplitude decays like
exp(-2 nu k^2 t), 2e-5 per second here: whatever it loses is the scheme's.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import numpy as np

from sphflume.build.model import make_model
from sphflume.build.setup import Setup
from sphflume.simulation.model import Model
from sphflume.sph.state import Particles

FLUID = 0


@dataclass(frozen=True)
class StandingWave:
    """The mode of a tank: amplitude a (m), wavenumber k (1/m), depth d (m), frequency w (1/s)
    and the still-water level (m)."""

    amplitude: float
    k: float
    depth: float
    omega: float
    still_water_level: float

    @property
    def period(self) -> float:
        return 2.0 * math.pi / self.omega

    def shape(self, x: np.ndarray, z: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """The mode's velocity per metre of amplitude at t = 0 (1/s)."""
        height = z - self.still_water_level + self.depth  # above the bed
        scale = self.omega / math.sinh(self.k * self.depth)
        return (
            -scale * np.cosh(self.k * height) * np.sin(self.k * x),
            scale * np.sinh(self.k * height) * np.cos(self.k * x),
        )

    def start(self, particles: Particles) -> None:
        """Give the fluid particles the mode's velocity at t = 0."""
        fluid = particles.kind == FLUID
        u, w = self.shape(particles.x[fluid], particles.z[fluid])
        particles.u[fluid] = self.amplitude * u
        particles.w[fluid] = self.amplitude * w

    def modal_amplitude(self, particles: Particles) -> float:
        """The fluid velocity projected on the mode, in units of a (cos(wt) without damping)."""
        fluid = particles.kind == FLUID
        u, w = self.shape(particles.x[fluid], particles.z[fluid])
        projection = float(np.sum(particles.u[fluid] * u + particles.w[fluid] * w))
        return projection / float(np.sum(u * u + w * w)) / self.amplitude


def tank_case(
    dx: float,
    depth: float,
    wavelength: float,
    amplitude: float,
    overrides: dict[str, Any],
    wavelengths: int = 1,
) -> dict[str, Any]:
    """A closed tank about ``wavelengths`` wavelengths long (a whole number of spacings), as
    case data with the default physics; ``overrides`` maps dotted keys to values
    (``numerics.kernel``...)."""
    length = round(wavelengths * wavelength / dx) * dx
    case: dict[str, Any] = {
        "case": {"name": "standing_wave", "description": "standing-wave damping in a tank"},
        "flume": {
            "water_depth": depth,
            "wall_height": depth + 4.0 * amplitude + 0.1,
            "shape": {"kind": "polyline", "points": [[0.0, 0.0], [length, 0.0]]},
        },
        "numerics": {"particle_spacing": dx},
        "run": {"duration": 1.0},  # the caller steps the model itself
    }
    for key, value in overrides.items():
        node = case
        *parents, last = key.split(".")
        for part in parents:
            node = node.setdefault(part, {})
        node[last] = value
    return case


def tank_mode(setup: Setup, amplitude: float, wavelengths: int = 1) -> StandingWave:
    """The symmetric mode of ``wavelengths`` whole wavelengths (1: the first) of the tank of
    ``setup``."""
    bed = setup.profile.bed
    wavelength = float(bed[-1, 0] - bed[0, 0]) / wavelengths
    depth = setup.profile.still_water_level - float(bed[0, 1])
    omega = mode_frequency(wavelength, depth, setup.g)
    return StandingWave(
        amplitude, 2.0 * math.pi / wavelength, depth, omega, setup.profile.still_water_level
    )


def mode_frequency(wavelength: float, depth: float, g: float) -> float:
    """Linear theory's angular frequency (1/s) of a standing wave of this wavelength in water
    of this depth (the first symmetric mode of a tank one wavelength long): w^2 = g k tanh(kd),
    k = 2 pi / wavelength."""
    k = 2.0 * math.pi / wavelength
    return math.sqrt(g * k * math.tanh(k * depth))


def peaks(times: np.ndarray, values: np.ndarray, half_period: float) -> np.ndarray:
    """(t, |value|) of the largest |value| in each window |t - n T/2| < T/4, n >= 1, refined
    by a parabola through three samples (so the noise cannot place two peaks in a window)."""
    magnitude = np.abs(values)
    step = float(np.mean(np.diff(times)))
    found = []
    for n in range(1, int(times[-1] / half_period + 0.25) + 1):
        inside = np.flatnonzero(np.abs(times - n * half_period) < 0.5 * half_period)
        if inside.size < 3:
            continue
        i = int(inside[np.argmax(magnitude[inside])])
        if not 0 < i < magnitude.size - 1:
            continue
        a0, a1, a2 = magnitude[i - 1], magnitude[i], magnitude[i + 1]
        curvature = a0 - 2.0 * a1 + a2
        shift = 0.5 * (a0 - a2) / curvature if curvature != 0.0 else 0.0
        found.append((times[i] + shift * step, a1 - 0.25 * (a0 - a2) * shift))
    return np.array(found).reshape(-1, 2)


def run_standing_wave(
    setup: Setup,
    amplitude: float,
    periods: float,
    sample_interval: float = 0.005,
    wavelengths: int = 1,
) -> tuple[StandingWave, np.ndarray, np.ndarray, Model]:
    """Start the mode in the tank of ``setup`` and step the model for ``periods`` periods.

    Returns the mode, the sample times, the modal amplitude at each and the model (for the
    final particles). Steps are shortened to land on the sample times.
    """
    model = make_model(setup)
    mode = tank_mode(setup, amplitude, wavelengths)
    mode.start(model.particles)
    duration = periods * mode.period
    times, modal = [], []
    t, next_sample = 0.0, 0.0
    while t < duration:
        if t >= next_sample - 1e-12:
            times.append(t)
            modal.append(mode.modal_amplitude(model.particles))
            next_sample += sample_interval
        dt = model.rates_and_timestep(t)
        dt = min(dt, max(next_sample - t, 1e-9))
        model.advance(t, dt)
        t += dt
    return mode, np.array(times), np.array(modal), model
