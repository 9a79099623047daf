"""Gauges, pressure probes and the overtopping counter against closed forms and prescribed
particle motions."""

from __future__ import annotations

import math

import numpy as np
import pytest

from sphflume.geometry.lattice import RETIRED
from sphflume.probes.gauges import PressureProbes, WaveGauges, highest_crossing
from sphflume.probes.overtopping import (
    OvertoppingLine,
    eurotop_2018,
    event_starts,
    mean_overtopping,
    wave_starts,
)
from sphflume.sph.kernels import make_kernel

DX = 0.05
H_WATER = 1.0


def still_water(dx: float = DX, depth: float = H_WATER, length: float = 2.0):
    xs = (np.arange(int(round(length / dx))) + 0.5) * dx
    zs = (np.arange(int(round(depth / dx))) + 0.5) * dx
    x, z = (a.ravel() for a in np.meshgrid(xs, zs, indexing="ij"))
    return x, z, np.full(x.size, dx * dx), np.zeros(x.size, dtype=np.int8)


@pytest.mark.parametrize("kernel_name", ["quadratic", "cubic_spline", "wendland_c2"])
def test_still_water_gauge_reads_the_still_water_level(kernel_name) -> None:
    x, z, volume, kind = still_water()
    kernel = make_kernel(kernel_name, 1.3 * DX)
    gauges = WaveGauges(["g"], [1.0], [0.0], 1.5, H_WATER, DX, kernel, 2.6 * DX)
    (eta,) = gauges.sample(x, z, volume, kind)
    assert abs(eta) <= DX / 4


def test_gauge_follows_a_raised_surface_and_reads_nan_when_dry() -> None:
    x, z, volume, kind = still_water()
    kernel = make_kernel("quadratic", 1.3 * DX)
    gauges = WaveGauges(
        ["g", "dry"], [1.0, 5.0], [0.0, 0.0], 1.5, H_WATER - 0.2, DX, kernel, 2.6 * DX
    )
    eta, dry = gauges.sample(x, z, volume, kind)
    assert eta == pytest.approx(0.2, abs=DX / 4)
    assert math.isnan(dry)


def test_highest_crossing_interpolates_linearly() -> None:
    zs = np.array([0.0, 1.0, 2.0, 3.0])
    phi = np.array([1.0, 1.0, 0.75, 0.25])
    assert highest_crossing(phi, zs) == pytest.approx(2.5)


def test_pressure_probe_reads_the_hydrostatic_pressure() -> None:
    x, z, volume, kind = still_water()
    pressure = 1000.0 * 9.81 * (H_WATER - z)
    kernel = make_kernel("quadratic", 1.3 * DX)
    probes = PressureProbes(["mid", "air"], [(1.0, 0.5), (1.0, 1.3)], kernel, 2.6 * DX)
    mid, air = probes.sample(x, z, volume, kind, pressure)
    assert mid == pytest.approx(1000.0 * 9.81 * 0.5, rel=1e-3)
    assert air == 0.0


@pytest.mark.parametrize("gap", [0.0, 0.5 * DX])
def test_pressure_probe_on_the_wall_reads_the_water_pressure(gap) -> None:
    """The tank's end wall is at x = 2 (the fluid lattice ends dx/2 before it); a probe on the
    wall face, or dx/2 behind the fluid's edge as with dynamic walls, sees the hydrostatic
    pressure at its depth."""
    x, z, volume, kind = still_water()
    pressure = 1000.0 * 9.81 * (H_WATER - z)
    kernel = make_kernel("wendland_c2", 1.3 * DX)
    probes = PressureProbes(["wall"], [(2.0 + gap, 0.5)], kernel, 2.6 * DX)
    (wall,) = probes.sample(x, z, volume, kind, pressure)
    assert wall == pytest.approx(1000.0 * 9.81 * 0.5, rel=1e-3)


def test_overtopping_counts_crossings_and_returns() -> None:
    """Particles crossing x = 1 landward add m/rho, crossing back subtract it, however many
    samples they are seen in, whatever order the arrays are in."""
    n = 6
    ids = np.arange(n)
    m = np.full(n, 2.5)
    rho = np.array([1000.0, 1001.0, 999.0, 1000.0, 1002.0, 1000.0])
    kind = np.zeros(n, dtype=np.int8)
    kind[5] = 1  # a wall particle never counts
    line = OvertoppingLine(1.0, ids, np.zeros(n), kind)
    volume = m / rho
    # step 1: particles 0 and 1 cross landward, and the wall particle sits landward
    x1 = np.array([1.5, 1.2, 0.5, 0.2, 0.1, 3.0])
    assert line.sample(ids, x1, kind, m, rho) == pytest.approx(volume[0] + volume[1])
    # step 2 (arrays reordered): particle 1 comes back, particle 2 crosses
    order = np.array([4, 2, 0, 5, 1, 3])
    x2 = np.array([1.5, 0.9, 1.3, 0.2, 0.1, 3.0])
    total = line.sample(ids[order], x2[order], kind[order], m[order], rho[order])
    assert total == pytest.approx(volume[0] + volume[2])
    # step 3: particle 3 crosses and returns between two samples: no change
    assert line.sample(ids, x2, kind, m, rho) == pytest.approx(volume[0] + volume[2])


def test_a_retired_particle_stays_counted_on_the_side_it_left_from() -> None:
    ids = np.arange(2)
    m, rho = np.full(2, 2.5), np.full(2, 1000.0)
    kind = np.zeros(2, dtype=np.int8)
    line = OvertoppingLine(1.0, ids, np.zeros(2), kind)
    assert line.sample(ids, np.array([1.5, 0.5]), kind, m, rho) == pytest.approx(2.5e-3)
    # both leave the domain and are parked on the other side of the line
    retired = np.full(2, RETIRED, dtype=np.int8)
    assert line.sample(ids, np.array([0.2, 3.0]), retired, m, rho) == pytest.approx(2.5e-3)


def test_waves_are_counted_by_up_crossings_with_a_crest() -> None:
    t = np.linspace(0.0, 20.0, 4001)
    period, height = 2.0, 1.0
    eta = 0.5 * height * np.sin(2 * np.pi * (t - 3.0) / period) * (t > 3.0)
    eta += 0.01 * np.sin(2 * np.pi * t / 0.1) * (t < 3.0)  # ripples below H/4 are not waves
    starts = wave_starts(t, eta, height, period)
    expected = [3.0 + period * k for k in range(len(starts))]
    # the running mean sees the front of the train: the first start is late by a few % of T
    assert starts[0] == pytest.approx(expected[0], abs=0.06 * period)
    assert starts[1:] == pytest.approx(expected[1:], abs=1e-2)
    assert len(starts) == 9
    # a falling mean level (water leaving over the crest) does not hide the waves
    falling = eta - 0.6 * height * np.clip((t - 3.0) / 17.0, 0.0, 1.0)
    assert wave_starts(t, falling, height, period) == pytest.approx(starts, abs=0.05)


def test_the_splash_of_a_wave_front_is_not_a_new_wave() -> None:
    # a broken wave's front at the toe gauge (Saville config 1, dx = 0.075 m): up to +0.4 m,
    # back to -0.28 m and up to +0.5 m within 0.12 s; counted twice, it halved the window
    t = np.linspace(0.0, 20.0, 1001)  # the runs' probe interval, 0.02 s
    period, height = 4.0, 1.0
    eta = 0.5 * height * np.sin(2 * np.pi * (t - 2.0) / period) * (t > 2.0)
    clean = wave_starts(t, eta, height, period)
    for start in clean[1:]:  # the first start is late (the running mean sees the train's front)
        splash = (t > start + 0.02) & (t < start + 0.1)
        eta[splash] = np.where(t[splash] < start + 0.06, 0.4, -0.28)
    assert wave_starts(t, eta, height, period) == pytest.approx(clean, abs=0.1)
    assert len(clean) == 5


def test_a_wave_reaching_a_dry_gauge_is_counted() -> None:
    # Saville config 1, dx = 0.05 m: the toe gauge went dry (NaN) for 0.1 s in a trough and the
    # next wave's broken front arrived at +0.25 m; skipping NaN samples lost that wave, and the
    # window of waves 2-6 ran over five periods instead of four
    t = np.linspace(0.0, 20.0, 1001)
    period, height = 4.0, 1.0
    eta = 0.5 * height * np.sin(2 * np.pi * (t - 2.0) / period) * (t > 2.0)
    clean = wave_starts(t, eta, height, period)
    start = clean[2]
    eta[(t > start - 0.12) & (t < start + 0.02)] = np.nan
    eta[(t >= start + 0.02) & (t < start + 0.1)] = 0.25
    assert wave_starts(t, eta, height, period) == pytest.approx(clean, abs=0.1)
    assert len(clean) == 5
    # NaN inside a crest (a hole under an overturning jet) does not make a new wave
    eta = 0.5 * height * np.sin(2 * np.pi * (t - 2.0) / period) * (t > 2.0)
    eta[(t > clean[1] + 0.9) & (t < clean[1] + 1.1)] = np.nan
    assert len(wave_starts(t, eta, height, period)) == 5


def test_a_series_shorter_than_a_period_has_no_waves() -> None:
    # a run stopped before one period (a short batch or test run) still gets its summary
    t = np.linspace(0.0, 0.3, 31)
    assert wave_starts(t, 0.01 * t, 1.0, 4.73) == []


def test_mean_discharge_over_the_window() -> None:
    period, height, q = 2.0, 1.0, 0.05
    t = np.linspace(0.0, 20.0, 2001)
    eta = 0.5 * height * np.sin(2 * np.pi * (t - 1.0) / period) * (t > 1.0)
    # each wave brings a pulse of volume q T in its second quarter
    phase = np.clip(((t - 1.0) % period) / period - 0.25, 0.0, 0.25) / 0.25
    volume = q * period * (np.floor(np.maximum(t - 1.0, 0.0) / period) + phase) * (t > 1.0)
    result = mean_overtopping(
        t, volume, toe_eta=eta, wave_height=height, period=period, first_wave=2, last_wave=6, g=9.81
    )
    assert result.window_start_s == pytest.approx(3.0, abs=0.02)
    assert result.window_end_s == pytest.approx(11.0, abs=0.02)
    assert result.mean_discharge_m2_s == pytest.approx(q, rel=0.02)
    assert result.q_star == pytest.approx(q / math.sqrt(9.81), rel=0.02)
    events = event_starts(t, volume, period)
    assert events == pytest.approx([1.5 + period * k for k in range(10)], abs=0.02)
    short = mean_overtopping(
        t[:400],
        volume[:400],
        toe_eta=eta[:400],
        wave_height=height,
        period=period,
        first_wave=2,
        last_wave=6,
        g=9.81,
    )
    assert short.q_star is None and "too short" in short.message


@pytest.mark.parametrize(("freeboard", "expected"), [(0.5, 0.043), (1.0, 0.017)])
def test_eurotop_2018_for_the_saville_waves(freeboard, expected) -> None:
    """The values of reference/overtopping_formulas.md (H = 1 m, T = 4.73 s, 1:3 slope)."""
    assert eurotop_2018(1.0, 4.73, 1.0 / 3.0, freeboard) == pytest.approx(expected, abs=5e-4)


def test_zero_crossing_statistics_of_a_sine() -> None:
    from sphflume.analysis.waves import zero_crossing_statistics

    t = np.linspace(0.0, 30.0, 30001)
    eta = 0.04 * np.sin(2 * np.pi * t / 1.2) + 0.003
    stats = zero_crossing_statistics(t, eta, 5.0, 25.0)
    assert stats.height == pytest.approx(0.08, rel=1e-3)
    assert stats.period == pytest.approx(1.2, rel=1e-4)
    assert stats.waves == 15


def test_per_wave_volumes_of_no_waves_is_empty() -> None:
    from sphflume.probes.overtopping import per_wave_volumes

    t = np.linspace(0.0, 1.0, 11)
    assert per_wave_volumes(t, 0.0 * t, []) == []


@pytest.mark.parametrize("kernel_name", ["quadratic", "wendland_c2"])
def test_fluid_fraction_column_is_the_sum_over_every_particle_to_the_bit(kernel_name) -> None:
    """The column sums only the heights within each particle's support: the same numbers as
    the plain double sum, in the same order, as the absorbing paddle and gauges read them."""
    from sphflume.probes.gauges import fluid_fraction_column
    from sphflume.sph.kernels import kernel_value

    rng = np.random.default_rng(7)
    kernel = make_kernel(kernel_name, 1.3 * DX)
    support = 2.6 * DX
    x = 1.0 + rng.uniform(-support, support, 300)
    z = rng.uniform(-0.3, 1.8, 300)  # some below and above the column
    volume = rng.uniform(0.5, 1.5, 300) * DX * DX
    zs = np.arange(0.0, 1.5 + 0.25 * DX, 0.25 * DX)
    expected = np.zeros(zs.size)
    for k in range(zs.size):
        for b in range(x.size):
            r = math.sqrt((1.0 - x[b]) ** 2 + (zs[k] - z[b]) ** 2)
            expected[k] += volume[b] * kernel_value(kernel, r)
    phi = fluid_fraction_column(kernel, 1.0, zs, x, z, volume, support)
    assert np.array_equal(phi, expected)
    assert phi.max() > 0.5 and phi[-1] >= 0.0
