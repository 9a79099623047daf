"""Wave heights, breaking, run-up and wall gap of a flume run, on fields with known answers."""

from __future__ import annotations

import math

import numpy as np
import pytest

from sphflume.analysis.flume_analysis import (
    breaking_events,
    hunt_runup,
    overturning_x,
    period_heights,
    runup_level,
    surf_similarity,
    wall_gap,
    wave_heights,
    weggel_breaker_depth,
)

T = 4.73


def test_period_heights_are_the_range_of_each_period_window() -> None:
    t = np.arange(0.0, 8 * T, 0.01)
    amplitude = np.minimum(t / T, 1.0) * 0.5  # a one-period ramp, then H = 1
    eta = amplitude * np.sin(2.0 * np.pi * t / T)
    heights = period_heights(t, eta, T, range(1, 7))
    np.testing.assert_allclose(heights, 1.0, atol=1e-3)
    eta[t > 6 * T] = np.nan  # a dry gauge
    assert math.isnan(period_heights(t, eta, T, range(7, 8))[0])


def test_wave_heights_follow_the_waves_at_a_gauge() -> None:
    t = np.arange(0.0, 6 * T, 0.01)
    grows = 0.4 + 0.1 * np.floor(t / T)  # heights 0.8, 1.0, ... per wave
    eta = grows * np.sin(2.0 * np.pi * t / T)
    heights = wave_heights(t, eta, 1.0, T)
    assert len(heights) >= 4
    assert heights[1] == pytest.approx(1.0, abs=0.1)
    assert np.all(np.diff(heights[:4]) > 0.0)


def test_weggel_breaker_depth_solves_his_index() -> None:
    m, hb = 0.1, 1.2
    a = 43.8 * (1.0 - math.exp(-19.0 * m))
    b = 1.56 / (1.0 + math.exp(-19.5 * m))
    db = weggel_breaker_depth(hb, T, m)
    assert hb / db == pytest.approx(b - a * hb / (9.81 * T * T), rel=1e-12)
    assert 1.1 < hb / db < 1.2  # 1:10 beach, T = 4.73 s


def test_hunt_runup_is_height_times_surf_similarity() -> None:
    xi = surf_similarity(1.0, T, 1.0 / 3.0)
    assert xi == pytest.approx((1.0 / 3.0) / math.sqrt(2.0 * math.pi / (9.81 * T * T)))
    assert hunt_runup(1.0, T, 1.0 / 3.0) == pytest.approx(xi)
    assert 1.9 < xi < 2.0


def _lattice_above(line_z: float, dx: float, gap: float, x_range=(0.0, 2.0)):
    xs = np.arange(x_range[0] + dx / 2, x_range[1], dx)
    zs = line_z + dx / 2 + gap + np.arange(6) * dx
    gx, gz = np.meshgrid(xs, zs)
    return gx.ravel(), gz.ravel(), np.zeros(gx.size, dtype=np.int8)


@pytest.mark.parametrize("gap", [0.0, 0.03, 0.12])
def test_wall_gap_is_the_distance_beyond_half_a_spacing(gap: float) -> None:
    dx = 0.1
    x, z, kind = _lattice_above(1.5, dx, gap)
    walls = np.zeros(5, dtype=np.int8) + 1  # wall particles are not fluid
    x = np.concatenate([x, np.linspace(0, 2, 5)])
    z = np.concatenate([z, np.full(5, 1.45)])
    kind = np.concatenate([kind, walls])
    assert wall_gap(x, z, kind, ((0.0, 1.5), (2.0, 1.5)), dx) == pytest.approx(gap, abs=1e-12)


def test_wall_gap_on_a_slope_and_with_no_fluid() -> None:
    dx = 0.1
    x, z, kind = _lattice_above(0.0, dx, 0.05, (0.0, 3.0))
    angle = math.atan(1.0 / 3.0)
    xr = x * math.cos(angle) - z * math.sin(angle)
    zr = x * math.sin(angle) + z * math.cos(angle)
    end = (3.0 * math.cos(angle), 3.0 * math.sin(angle))
    assert wall_gap(xr, zr, kind, ((0.0, 0.0), end), dx) == pytest.approx(0.05, abs=1e-9)
    assert math.isnan(wall_gap(xr, zr + 5.0, kind, ((0.0, 0.0), end), dx))


def test_runup_level_is_the_top_of_the_film_not_a_droplet() -> None:
    dx = 0.1
    face = ((0.0, 0.0), (3.0, 1.0))  # 1:3
    s = np.arange(0.05, 2.0, dx)  # a film one particle thick, up to x ~ 1.95
    x = np.concatenate([s, s + 0.03])
    z = np.concatenate([s / 3.0 + 0.06, s / 3.0 + 0.15])
    droplet_x, droplet_z = np.array([2.8]), np.array([0.95])
    x, z = np.concatenate([x, droplet_x]), np.concatenate([z, droplet_z])
    kind = np.zeros(x.size, dtype=np.int8)
    level = runup_level(x, z, kind, face, dx)
    assert level == pytest.approx(z[:-1].max(), abs=0.05)
    assert level < 0.9
    assert math.isnan(runup_level(x, z + 3.0, kind, face, dx))


def test_overturning_is_a_jet_over_air_not_a_droplet() -> None:
    dx = 0.1
    xs = np.arange(0.05, 4.0, dx)
    gx, gz = np.meshgrid(xs, np.arange(0.05, 1.0, dx))
    x, z = gx.ravel(), gz.ravel()
    jet = (np.repeat(np.arange(2.05, 2.6, dx), 3), np.tile([1.6, 1.7, 1.8], 6))
    drop = (np.array([3.05]), np.array([2.0]))
    x = np.concatenate([x, jet[0], drop[0]])
    z = np.concatenate([z, jet[1], drop[1]])
    kind = np.zeros(x.size, dtype=np.int8)
    assert overturning_x(x, z, kind, (0.0, 4.0), dx, 1.0) == pytest.approx(2.1)
    assert math.isnan(overturning_x(x, z, kind, (2.7, 4.0), dx, 1.0))
    assert math.isnan(overturning_x(x, z, kind, (0.0, 4.0), dx, 1.9))  # a jet below still water


def test_breaking_events_group_snapshots_into_waves() -> None:
    times = [10.0, 10.1, 10.2, 11.0, 15.0, 15.1]
    xs = [21.0, 20.6, 22.0, math.nan, 20.0, 21.0]
    assert breaking_events(times, xs, T) == [(10.0, 20.6), (15.0, 20.0)]
