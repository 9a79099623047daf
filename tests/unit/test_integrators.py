"""The update kernels of the predictor-corrector and symplectic schemes.

What each scheme gives for one step of length dt, with F* and D* the rates at the half step
(r* = r^n + dt/2 v^n, v* = v^n + dt/2 F^n, rho* = rho^n + dt/2 D^n, from half_step):

* predictor-corrector (Monaghan 1989): v^1/2 = v^n + dt/2 F*, r^1/2 = r^n + dt/2 v^1/2, then
  phi^(n+1) = 2 phi^1/2 - phi^n, so r^(n+1) = r^n + dt v^n + dt^2/2 F*, v^(n+1) = v^n + dt F*,
  rho^(n+1) = rho^n + dt D*;
* symplectic (position Verlet): v^(n+1) = v^n + dt F*, r^(n+1) = r* + dt/2 v^(n+1)
  = r^n + dt v^n + dt^2/2 F*, rho^(n+1) = rho^n (2 - eps)/(2 + eps), eps = -D* dt / rho*.

With a constant acceleration a (F* = a) both are the exact solution r^n + v^n dt + a dt^2/2.

* leapfrog (kick-drift-kick), one evaluation per step: v^1/2 = v^n + dt/2 F^n,
  r^(n+1) = r^n + dt v^1/2, rho^1/2 = rho^n + dt/2 D^n; the rates F^(n+1), D^(n+1) are evaluated
  at r^(n+1) with the predicted v^n + dt F^n and rho^1/2 + dt/2 D^n; then v^(n+1) = v^1/2 +
  dt/2 F^(n+1), rho^(n+1) = rho^1/2 + dt/2 D^(n+1). Constant rates again give the exact solution.
"""

from __future__ import annotations

import numpy as np
import pytest

from sphflume.sph.state import Particles, Rates, allocate_rates
from sphflume.time_stepping.integrators import (
    INTEGRATORS,
    half_step,
    leapfrog_kick,
    leapfrog_kick_drift,
    predictor_corrector_finish,
    symplectic_finish,
)

RHO0 = 1000.0
SCHEMES = ["predictor_corrector", "symplectic"]


def make_state(n: int, seed: int, *, walls: bool = True) -> tuple[Particles, Rates]:
    rng = np.random.default_rng(seed)
    kind = np.zeros(n, dtype=np.int8)
    if walls:
        kind[rng.permutation(n)[: n // 3]] = rng.choice(np.array([1, 2], dtype=np.int8), n // 3)
    particles = Particles(
        x=rng.uniform(0.0, 1.0, n),
        z=rng.uniform(0.0, 0.5, n),
        u=rng.normal(0.0, 1.0, n),  # walls too: a paddle moves
        w=rng.normal(0.0, 1.0, n),
        rho=RHO0 * (1.0 + 0.01 * rng.normal(size=n)),
        m=np.full(n, 0.1),
        kind=kind,
        nx=rng.normal(size=n),
        nz=rng.normal(size=n),
    )
    rates = allocate_rates(n)
    rates.ax[:] = rng.normal(0.0, 50.0, n)  # nonzero on walls too: they must not use them
    rates.az[:] = rng.normal(-9.81, 50.0, n)
    rates.drho[:] = rng.normal(0.0, 2e4, n)
    return particles, rates


def copy_of(particles: Particles) -> Particles:
    return Particles(*(a.copy() for a in particles))


def evolves_of(particles: Particles, dynamic: bool) -> np.ndarray:
    if dynamic:
        return np.ones(particles.x.size, dtype=np.bool_)
    return particles.kind == 0


def one_step(scheme: str, state: Particles, rates_n: Rates, rates_half, dt: float, evolves):
    """half_step with the rates at n, then the scheme's finish with ``rates_half(half)``."""
    half = copy_of(state)
    half_step(state, rates_n, 0.5 * dt, evolves, RHO0, half)
    INTEGRATORS[scheme].finish(state, rates_half(half), dt, evolves, RHO0, half)
    return half


def stepped_density(scheme: str, rho_n, drho_half, rho_half, dt):
    """rho^(n+1) of each scheme (module docstring)."""
    if scheme == "symplectic":
        eps = -drho_half / rho_half * dt
        return rho_n * (2.0 - eps) / (2.0 + eps)
    return rho_n + dt * drho_half


def assert_close(actual, expected, scale=1.0):
    np.testing.assert_allclose(actual, expected, rtol=1e-14, atol=1e-14 * scale)


def test_the_registry_names_every_scheme() -> None:
    finishes = {name: scheme.finish for name, scheme in INTEGRATORS.items()}
    assert finishes == {
        "predictor_corrector": predictor_corrector_finish,
        "symplectic": symplectic_finish,
        "leapfrog": leapfrog_kick,
    }
    assert {name: s.evaluations for name, s in INTEGRATORS.items()} == {
        "predictor_corrector": 2,
        "symplectic": 2,
        "leapfrog": 1,
    }
    assert INTEGRATORS["leapfrog"].predict is leapfrog_kick_drift
    assert INTEGRATORS["leapfrog"].evaluated_at == 1.0
    assert INTEGRATORS["symplectic"].evaluated_at == 0.5


@pytest.mark.parametrize("dynamic", [False, True], ids=["repulsive", "dynamic"])
def test_leapfrog_kicks_drifts_and_predicts_the_state_it_evaluates_at(dynamic: bool) -> None:
    state, rates_n = make_state(300, seed=11)
    start = copy_of(state)
    evolves = evolves_of(state, dynamic)
    fluid, walls = state.kind == 0, state.kind != 0
    predicted = copy_of(state)
    predicted.x[:] = -7.0  # walls' entries must be left alone
    before = copy_of(predicted)
    dt = 1e-3
    leapfrog_kick_drift(state, rates_n, dt, evolves, RHO0, predicted)
    u_half = start.u + 0.5 * dt * rates_n.ax
    w_half = start.w + 0.5 * dt * rates_n.az
    assert_close(state.u[fluid], u_half[fluid], 50.0)
    assert_close(state.x[fluid], (start.x + dt * u_half)[fluid])
    assert_close(state.z[fluid], (start.z + dt * w_half)[fluid])
    assert_close(predicted.x[fluid], state.x[fluid])
    assert_close(predicted.u[fluid], (start.u + dt * rates_n.ax)[fluid], 50.0)
    assert_close(predicted.w[fluid], (start.w + dt * rates_n.az)[fluid], 50.0)
    rho_half = start.rho + 0.5 * dt * rates_n.drho
    assert_close(state.rho[fluid], rho_half[fluid], RHO0)
    assert_close(predicted.rho[fluid], (rho_half + 0.5 * dt * rates_n.drho)[fluid], RHO0)
    for name in ("x", "z", "u", "w"):
        np.testing.assert_array_equal(getattr(state, name)[walls], getattr(start, name)[walls])
        np.testing.assert_array_equal(getattr(predicted, name)[walls], getattr(before, name)[walls])
    if dynamic:
        np.testing.assert_allclose(state.rho[walls], np.maximum(rho_half[walls], RHO0))
    else:
        np.testing.assert_array_equal(state.rho[walls], start.rho[walls])

    _, rates_end = make_state(300, seed=12)
    after_drift = copy_of(state)
    leapfrog_kick(state, rates_end, dt, evolves, RHO0, predicted)
    assert_close(state.u[fluid], (after_drift.u + 0.5 * dt * rates_end.ax)[fluid], 50.0)
    assert_close(state.rho[fluid], (after_drift.rho + 0.5 * dt * rates_end.drho)[fluid], RHO0)
    np.testing.assert_array_equal(state.x, after_drift.x)  # the second kick moves nothing
    np.testing.assert_array_equal(state.u[walls], start.u[walls])


def test_leapfrog_with_constant_rates_is_the_exact_constant_acceleration_solution() -> None:
    state, rates = make_state(257, seed=13, walls=False)
    start = copy_of(state)
    evolves = evolves_of(state, False)
    dt = 1e-3
    predicted = copy_of(state)
    leapfrog_kick_drift(state, rates, dt, evolves, RHO0, predicted)
    leapfrog_kick(state, rates, dt, evolves, RHO0, predicted)
    assert_close(state.x, start.x + start.u * dt + 0.5 * rates.ax * dt * dt)
    assert_close(state.z, start.z + start.w * dt + 0.5 * rates.az * dt * dt)
    assert_close(state.u, start.u + dt * rates.ax, 50.0)
    assert_close(state.rho, start.rho + dt * rates.drho, RHO0)


@pytest.mark.parametrize("scheme", SCHEMES)
def test_constant_rates_give_the_exact_constant_acceleration_solution(scheme: str) -> None:
    state, rates = make_state(257, seed=1, walls=False)
    x0 = copy_of(state)
    dt = 1e-3
    half = one_step(scheme, state, rates, lambda _: rates, dt, evolves_of(state, False))
    # the predictor
    assert_close(half.x, x0.x + 0.5 * dt * x0.u)
    assert_close(half.z, x0.z + 0.5 * dt * x0.w)
    assert_close(half.u, x0.u + 0.5 * dt * rates.ax, 50.0)
    assert_close(half.w, x0.w + 0.5 * dt * rates.az, 50.0)
    assert_close(half.rho, x0.rho + 0.5 * dt * rates.drho, RHO0)
    # the step: x0 + v0 dt + a dt^2/2, v0 + a dt, rho0 + D dt
    assert_close(state.x, x0.x + x0.u * dt + 0.5 * rates.ax * dt * dt)
    assert_close(state.z, x0.z + x0.w * dt + 0.5 * rates.az * dt * dt)
    assert_close(state.u, x0.u + rates.ax * dt, 50.0)
    assert_close(state.w, x0.w + rates.az * dt, 50.0)
    assert_close(state.rho, stepped_density(scheme, x0.rho, rates.drho, half.rho, dt), RHO0)


@pytest.mark.parametrize("scheme", SCHEMES)
def test_a_state_dependent_force_gives_the_documented_step(scheme: str) -> None:
    """A spring F = -k (r - r_c) - b v evaluated at the half state, D = -rho div-like term:
    r^(n+1) = r^n + dt v^n + dt^2/2 F*, v^(n+1) = v^n + dt F*, rho^(n+1) = rho^n + dt D*."""
    state, rates_n = make_state(300, seed=2, walls=False)
    k, b, centre = 400.0, 3.0, 0.5

    def rates_at(p: Particles) -> Rates:
        rates = allocate_rates(p.x.size)
        rates.ax[:] = -k * (p.x - centre) - b * p.u
        rates.az[:] = -k * (p.z - centre) - b * p.w - 9.81
        rates.drho[:] = -50.0 * (p.rho - RHO0) + 1e3 * p.u
        return rates

    rates_n = rates_at(state)
    start = copy_of(state)
    dt = 2e-3
    half = one_step(scheme, state, rates_n, rates_at, dt, evolves_of(state, False))
    star = rates_at(half)
    assert_close(state.x, start.x + dt * start.u + 0.5 * dt * dt * star.ax)
    assert_close(state.z, start.z + dt * start.w + 0.5 * dt * dt * star.az)
    assert_close(state.u, start.u + dt * star.ax, 400.0)
    assert_close(state.w, start.w + dt * star.az, 400.0)
    assert_close(state.rho, stepped_density(scheme, start.rho, star.drho, half.rho, dt), RHO0)


@pytest.mark.parametrize("scheme", SCHEMES)
def test_the_schemes_are_second_order(scheme: str) -> None:
    """Undamped oscillator over one period: halving dt divides the error by about 4."""
    omega = 2.0 * np.pi

    def run(steps: int) -> float:
        state, _ = make_state(1, seed=3, walls=False)
        state.x[0], state.u[0], state.z[0], state.w[0] = 1.0, 0.0, 0.0, omega
        evolves = evolves_of(state, False)

        def rates_at(p: Particles) -> Rates:
            rates = allocate_rates(1)
            rates.ax[:] = -omega * omega * p.x
            rates.az[:] = -omega * omega * p.z
            return rates

        dt = 1.0 / steps
        for _ in range(steps):
            one_step(scheme, state, rates_at(state), rates_at, dt, evolves)
        return float(np.hypot(state.x[0] - 1.0, state.z[0]))

    errors = [run(n) for n in (50, 100, 200)]
    for coarse, fine in zip(errors, errors[1:], strict=False):
        assert 3.6 < coarse / fine < 4.4


@pytest.mark.parametrize("dynamic", [False, True], ids=["repulsive", "dynamic"])
@pytest.mark.parametrize("scheme", SCHEMES)
def test_walls_never_move_and_their_density_never_drops_below_rho0(
    scheme: str, dynamic: bool
) -> None:
    state, rates = make_state(400, seed=4)
    walls = state.kind != 0
    assert 0 < np.count_nonzero(walls) < walls.size
    start = copy_of(state)
    evolves = evolves_of(state, dynamic)
    half_before = copy_of(state)
    half_before.x[:] = -7.0  # what half_step must leave alone for walls
    half = copy_of(half_before)
    half_step(state, rates, 0.5e-3, evolves, RHO0, half)
    INTEGRATORS[scheme].finish(state, rates, 1e-3, evolves, RHO0, half)
    for name in ("x", "z", "u", "w"):
        np.testing.assert_array_equal(getattr(state, name)[walls], getattr(start, name)[walls])
        np.testing.assert_array_equal(getattr(half, name)[walls], getattr(half_before, name)[walls])
    fluid = ~walls
    if dynamic:
        # the walls integrate continuity, floored at rho0
        steps = (
            (half.rho, start.rho + 0.5e-3 * rates.drho),
            (state.rho, stepped_density(scheme, start.rho, rates.drho, half.rho, 1e-3)),
        )
        for rho, target in steps:
            np.testing.assert_allclose(rho[walls], np.maximum(target[walls], RHO0), rtol=1e-15)
            assert np.any(target[walls] < RHO0) and np.any(target[walls] > RHO0)
    else:
        np.testing.assert_array_equal(state.rho[walls], start.rho[walls])
        np.testing.assert_array_equal(half.rho[walls], half_before.rho[walls])
    # fluid density is never clamped: it may go below rho0
    assert np.any(state.rho[fluid] < RHO0)
    expected = stepped_density(scheme, start.rho, rates.drho, half.rho, 1e-3)
    assert_close(state.rho[fluid], expected[fluid], RHO0)
    for name in ("m", "kind", "nx", "nz"):
        np.testing.assert_array_equal(getattr(state, name), getattr(start, name))


@pytest.mark.parametrize("n", [1, 7, 1001])
def test_every_write_of_the_parallel_loops_lands(n: int) -> None:
    """numba drops writes made in a prange body through a tuple attribute or through names bound
    by tuple unpacking; the integrators take the arrays out one assignment each. Every element
    of every array they write must change here (all particles fluid, all rates nonzero)."""
    state, rates = make_state(n, seed=5, walls=False)
    start = copy_of(state)
    evolves = evolves_of(state, True)
    dt = 1e-3
    half = Particles(*(np.full(n, np.nan) if a.dtype.kind == "f" else a.copy() for a in state))
    half_step(state, rates, 0.5 * dt, evolves, RHO0, half)
    for name, before, rate in (
        ("x", start.x, start.u),
        ("z", start.z, start.w),
        ("u", start.u, rates.ax),
        ("w", start.w, rates.az),
        ("rho", start.rho, rates.drho),
    ):
        np.testing.assert_array_equal(getattr(half, name), before + 0.5 * dt * rate, err_msg=name)
    for scheme in SCHEMES:
        state = copy_of(start)
        INTEGRATORS[scheme].finish(state, rates, dt, evolves, RHO0, half)
        for name in ("x", "z", "u", "w", "rho"):
            changed = getattr(state, name) != getattr(start, name)
            assert np.all(changed), f"{scheme}: {np.count_nonzero(~changed)} writes to {name} lost"
        assert_close(state.u, start.u + dt * rates.ax, 50.0)
