"""Does the absorber's gauge read the piston's evanescent modes as a wave to absorb? Linear theory.

A piston's wave field has, besides the progressive wave, evanescent modes that decay as
exp(-k_n x) from the face (k_n d between (n - 1/2) pi and n pi, from omega^2 = -g k_n tan(k_n d)).
The absorber's gauge stands 2h + dx in front of the face, and its target is the progressive
wave alone, so it reads the evanescent part as an excess and corrects the paddle by it. This
page computes, for the irregular flume of docs/validation/irregular_flume.md (d = 0.4 m,
JONSWAP Tp = 1.2 s, the absorber's gain and filters as sphflume builds them), the evanescent
elevation at the gauge against the progressive one, and the generated wave's height and
phase with the absorber's loop closed, against the target (1 = the target exactly). No SPH:
eigenfunction expansion of the piston's uniform velocity (Dean & Dalrymple, ch. 6), the
absorber as a linear filter (its gain, lag filter, slow-part tracker and drift term).

    python scripts/absorber_evanescent.py          # writes docs/validation/absorber_evanescent.md
"""

from __future__ import annotations

import math

import numpy as np

import sphflume.api as api
from sphflume.build.paddle import paddle_motion
from sphflume.studies.campaign import page_header
from sphflume.studies.pages import REPOSITORY
from sphflume.wavemaker.absorption import (
    ABSORPTION_DRIFT_PERIODS,
    AbsorbingPiston,
)
from sphflume.wavemaker.theory import G, piston_height_to_stroke, wavenumber

ROOT = REPOSITORY

CASE = ROOT / "tests" / "data" / "irregular_flume_long.toml"
PAGE = ROOT / "docs" / "validation" / "absorber_evanescent.md"
SPACINGS = (0.02, 0.015)
FREQUENCIES = (0.6, 0.8, 0.9, 1.0, 1.1, 1.2, 1.5, 2.0, 2.5)  # f / fp
EVANESCENT_MODES = 200


def _root(f, a: float, b: float) -> float:
    """Bisection for a sign change of f on (a, b)."""
    fa = f(a)
    for _ in range(100):
        m = 0.5 * (a + b)
        fm = f(m)
        if (fm > 0.0) == (fa > 0.0):
            a, fa = m, fm
        else:
            b = m
    return 0.5 * (a + b)


def evanescent_wavenumbers(omega: float, depth: float, count: int) -> np.ndarray:
    """k_n of omega^2 = -g k tan(k d), one in each ((n - 1/2) pi, n pi) / d."""
    eps = 1e-12
    return np.array(
        [
            _root(
                lambda k: omega**2 + G * k * math.tan(k * depth),
                ((n - 0.5) * math.pi + eps) / depth,
                (n * math.pi - eps) / depth,
            )
            for n in range(1, count + 1)
        ]
    )


def mode_coefficients(omega: float, depth: float) -> tuple[float, float, np.ndarray, np.ndarray]:
    """k0, B0, k_n, B_n of the piston's potential per unit half-stroke of X = (S/2) sin(omega t):
    phi = B0 cosh(k0 (d+z)) sin(k0 x - omega t) + sum B_n cos(k_n (d+z)) exp(-k_n x) cos(omega t),
    each mode's share of the uniform face velocity U = omega cos(omega t) (modes orthogonal)."""
    k0 = wavenumber(2.0 * math.pi / omega, depth)
    b0 = (
        (omega / k0)
        * (math.sinh(k0 * depth) / k0)
        / (depth / 2.0 + math.sinh(2.0 * k0 * depth) / (4.0 * k0))
    )
    kn = evanescent_wavenumbers(omega, depth, EVANESCENT_MODES)
    bn = (
        -(omega / kn)
        * (np.sin(kn * depth) / kn)
        / (depth / 2.0 + np.sin(2.0 * kn * depth) / (4.0 * kn))
    )
    return k0, b0, kn, bn


def piston_field(omega: float, depth: float, x: float) -> tuple[float, float]:
    """Per unit half-stroke: the progressive wave's amplitude H/S (in phase with the paddle
    velocity, cos(k x - omega t)) and the evanescent modes' elevation at x (in phase with the
    displacement, sin(omega t)); eta = -(1/g) d(phi)/dt at z = 0."""
    k0, b0, kn, bn = mode_coefficients(omega, depth)
    progressive = omega * b0 * math.cosh(k0 * depth) / G
    evanescent = float(np.sum(omega * bn * np.cos(kn * depth) / G * np.exp(-kn * x)))
    return progressive, evanescent


def closed_loop(absorber: AbsorbingPiston, omega: float, depth: float) -> tuple[float, complex]:
    """The evanescent share at the gauge, and the generated wave over the target, with the
    loop closed: U = U_t (1 + A T_p) / (1 + A (T_p + T_e)), A the absorber's filter chain."""
    s = absorber.gauge_offset
    period = absorber.target.period
    omega0 = 2.0 * math.pi / period
    k = wavenumber(2.0 * math.pi / omega, depth)
    height_to_stroke, evanescent = piston_field(omega, depth, s)
    share = evanescent / height_to_stroke
    iw = 1j * omega
    lag = math.hypot(1.0, omega0 * absorber.lag_time) / (1.0 + iw * absorber.lag_time)
    tracker_rate = 1.0 / (AbsorbingPiston.MEAN_PERIODS * period)
    fast_part = iw**2 / (iw + tracker_rate) ** 2
    drift = iw / (iw + 1.0 / absorber.drift_time)
    loop = absorber.gain * lag * fast_part * drift
    to_gauge = height_to_stroke / omega * np.exp(-1j * k * s)  # velocity -> progressive eta
    evanescent_to_gauge = -1j * share * height_to_stroke / omega  # in phase with displacement
    ratio = (1.0 + loop * to_gauge) / (1.0 + loop * (to_gauge + evanescent_to_gauge))
    return share, complex(ratio)


def check_biesel(depth: float, period: float) -> None:
    omega = 2.0 * math.pi / period
    expansion, _ = piston_field(omega, depth, 0.0)
    biesel = piston_height_to_stroke(wavenumber(period, depth), depth)
    assert abs(expansion - biesel) < 1e-9 * biesel, (expansion, biesel)


def page() -> str:
    lines = page_header(
        "The absorber's gauge and the piston's evanescent modes (linear theory)",
        "absorber_evanescent.py",
        __doc__,
    ).copy()
    lines[2] = lines[2].replace(" --collect", "")
    for dx in SPACINGS:
        setup = api.setup(CASE, [f"numerics.particle_spacing={dx}"])
        absorber = paddle_motion(setup)
        depth = setup.profile.still_water_level - setup.profile.bed_level_at(setup.profile.x_start)
        fp = 1.0 / absorber.target.period
        check_biesel(depth, absorber.target.period)
        lines += [
            f"## dx = {dx} m: gauge {absorber.gauge_offset:.3f} m from the face, gain "
            f"{absorber.gain:.3f} 1/s, lag filter {absorber.lag_time:.4f} s, drift "
            f"{ABSORPTION_DRIFT_PERIODS} periods",
            "",
            "| f / fp | period (s) | kd | evanescent / progressive at the gauge | "
            "generated / target height | generated phase (deg) |",
            "|---:|---:|---:|---:|---:|---:|",
        ]
        for f in FREQUENCIES:
            period = 1.0 / (f * fp)
            omega = 2.0 * math.pi / period
            share, ratio = closed_loop(absorber, omega, depth)
            kd = wavenumber(period, depth) * depth
            lines.append(
                f"| {f:g} | {period:.3f} | {kd:.2f} | {share:+.3f} | {abs(ratio):.4f} | "
                f"{math.degrees(np.angle(ratio)):+.1f} |"
            )
        lines.append("")
    lines += [
        "The evanescent elevation is a quarter period out of phase with the progressive wave at "
        "the gauge, so over the sea's peak the correction it drives turns the wave's phase by a "
        "degree or two and leaves its height: within 0.1 % of the target over 0.6-1.2 fp and "
        "0.3 % at 1.5 fp. Only above 2 fp, where the sea has little energy, does it raise the "
        "height (+0.3 to +13 %), the other way from the loss those components show at 1 L. So "
        "the piston's evanescent modes are not why the peak band arrives short at 1 L.",
        "",
    ]
    return "\n".join(lines)


def main() -> None:
    """What `python scripts/absorber_evanescent.py` does."""
    PAGE.write_text(page(), encoding="utf-8")
    print(f"wrote {PAGE.relative_to(ROOT)}")
