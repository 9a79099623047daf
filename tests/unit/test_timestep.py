"""The Monaghan & Kos (1999) timestep and the clock that lands steps on scheduled times."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from sphflume.time_stepping.timestep import land_on, stable_timestep
from tests import naive

H = 0.013
CFL = 0.2


def random_state(seed: int, n: int = 300):
    rng = np.random.default_rng(seed)
    kind = rng.choice(np.array([0, 1, 2], dtype=np.int8), size=n, p=[0.7, 0.2, 0.1])
    ax = rng.normal(0.0, 30.0, n)
    az = rng.normal(-9.81, 30.0, n)
    c = 20.0 * (1.0 + 0.01 * rng.normal(size=n)) ** 3
    mu = np.abs(rng.normal(0.0, 2.0, n))
    return kind, ax, az, c, mu


@pytest.mark.parametrize("dynamic", [False, True], ids=["repulsive", "dynamic"])
@pytest.mark.parametrize("seed", [0, 1, 2])
def test_stable_timestep_is_the_naive_formula(seed: int, dynamic: bool) -> None:
    kind, ax, az, c, mu = random_state(seed)
    evolves = np.ones(kind.size, dtype=np.bool_) if dynamic else kind == 0
    got = stable_timestep(H, CFL, kind, ax, az, c, mu, evolves)
    expected = naive.monaghan_kos_timestep(H, CFL, kind == 0, ax, az, c, mu, evolves)
    assert got == pytest.approx(expected, rel=1e-14)


def test_stable_timestep_ignores_walls_and_particles_without_force() -> None:
    kind, ax, az, c, mu = random_state(3)
    evolves = kind == 0
    reference = stable_timestep(H, CFL, kind, ax, az, c, mu, evolves)
    walls = kind != 0
    # a wall's acceleration and a non-evolving particle's sound speed set no limit
    ax2, az2, c2, mu2 = ax.copy(), az.copy(), c.copy(), mu.copy()
    ax2[walls] = 1e9
    c2[walls] = 1e9
    mu2[walls] = 1e9
    assert stable_timestep(H, CFL, kind, ax2, az2, c2, mu2, evolves) == reference
    # with no force anywhere only the acoustic limit is left: CFL min h / (c + mu)
    zero = np.zeros(kind.size)
    acoustic = stable_timestep(H, CFL, kind, zero, zero, c, mu, evolves)
    assert acoustic == pytest.approx(CFL * np.min(H / (c + mu)[evolves]), rel=1e-15)
    assert math.isfinite(acoustic)


def test_stable_timestep_of_water_at_rest_is_cfl_min_sqrt_h_g_h_c0() -> None:
    n = 10
    kind = np.zeros(n, dtype=np.int8)
    c0 = 20.0
    got = stable_timestep(
        H, CFL, kind, np.zeros(n), np.full(n, -9.81), np.full(n, c0), np.zeros(n), kind == 0
    )
    assert got == pytest.approx(CFL * min(math.sqrt(H / 9.81), H / c0), rel=1e-15)


# ---------------------------------------------------------------------------------------------
# land_on


def test_land_on_examples() -> None:
    assert land_on(1.0, 0.0, 10.0) == 1.0  # far from the target: the stable step
    assert land_on(1.0, 0.0, 1.5) == 0.75  # under two steps left: two equal halves
    assert land_on(1.0, 0.0, 1.0) == 1.0
    assert land_on(1.0, 0.0, 0.3) == 0.3  # less than one step left: exactly what is left
    assert land_on(1.0, 0.0, 2.0) == 1.0


@settings(max_examples=300, deadline=None)
@given(
    dt=st.floats(1e-6, 1e-1),
    t0=st.floats(0.0, 100.0),
    steps=st.floats(0.5, 60.0),
)
def test_land_on_hits_the_target_exactly_with_steps_of_at_least_half_dt(
    dt: float, t0: float, steps: float
) -> None:
    t_next = t0 + steps * dt
    if not t_next > t0:
        return
    t = t0
    taken = []
    while t < t_next:
        step = land_on(dt, t, t_next)
        assert 0.0 < step <= dt
        taken.append(step)
        t += step
        assert len(taken) <= math.ceil((t_next - t0) / dt) + 1
    assert t == t_next  # exactly, in floating point
    # no step below dt/2 (unless less than that was left), up to the rounding of t
    assert min(taken) >= min(0.5 * dt, t_next - t0) - 4.0 * math.ulp(t_next)


@settings(max_examples=200, deadline=None)
@given(dt=st.floats(1e-6, 1.0), remaining=st.floats(1e-9, 10.0))
def test_land_on_single_step_bounds(dt: float, remaining: float) -> None:
    step = land_on(dt, 0.0, remaining)
    assert step <= dt
    assert step >= min(remaining, 0.5 * dt)
    if remaining <= dt:
        assert step == remaining


def test_a_schedule_reaches_times_that_round_off_puts_just_beyond() -> None:
    """3 * 0.1 = 0.30000000000000004: a 0.3 s run still has its snapshot at 0.3 s."""
    from sphflume.time_stepping.schedule import Every

    schedule = Every(0.1)
    assert [schedule.due(t) for t in (0.05, 0.1, 0.15, 0.2, 0.3)] == [
        False, True, False, True, True
    ]  # fmt: skip
    assert schedule.count == 4 and not schedule.due(0.3)
