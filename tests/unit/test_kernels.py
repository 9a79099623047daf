"""Tests of the 2D smoothing kernels against their defining properties and a NumPy reference."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from numba import njit

from sphflume.sph.kernels import (
    KERNEL_NAMES,
    CubicSplineKernel,
    QuadraticKernel,
    WendlandC2Kernel,
    kernel_gradient_factor,
    kernel_gradient_factors,
    kernel_value,
    kernel_values,
    make_kernel,
    support_radius,
)
from tests import naive

H = 0.013  # a smoothing length of a typical flume run, far from 1 so that h-scaling is exercised


@njit(cache=True)
def _value_and_factor(kernel, r):
    return kernel_value(kernel, r), kernel_gradient_factor(kernel, r)


@njit(cache=True)
def _pair_gradient(kernel, xa, za, xb, zb):
    """grad_a W_ab = F(|r_ab|) r_ab, as a pair loop computes it."""
    dx = xa - xb
    dz = za - zb
    factor = kernel_gradient_factor(kernel, math.sqrt(dx * dx + dz * dz))
    return factor * dx, factor * dz


@njit(cache=True)
def _jitted_support_radius(kernel):
    return support_radius(kernel)


@pytest.fixture(params=KERNEL_NAMES)
def name(request) -> str:
    return request.param


def test_make_kernel_builds_the_named_type() -> None:
    expected = {
        "quadratic": QuadraticKernel,
        "cubic_spline": CubicSplineKernel,
        "wendland_c2": WendlandC2Kernel,
    }
    assert set(KERNEL_NAMES) == set(expected)
    for kernel_name, kernel_class in expected.items():
        kernel = make_kernel(kernel_name, 2)
        assert type(kernel) is kernel_class
        assert all(isinstance(v, float) for v in kernel)  # one numba type per kernel class
        assert kernel.h == 2.0


def test_make_kernel_rejects_unknown_names_and_bad_h() -> None:
    with pytest.raises(ValueError, match=r"quadratic.*cubic_spline.*wendland_c2"):
        make_kernel("gaussian", 0.1)
    for bad_h in (0.0, -1.0, math.nan, math.inf):
        with pytest.raises(ValueError, match="h must be"):
            make_kernel("quadratic", bad_h)


def test_support_radius_is_2h_in_python_and_jitted_code(name: str) -> None:
    kernel = make_kernel(name, H)
    assert support_radius(kernel) == 2.0 * H
    assert _jitted_support_radius(kernel) == 2.0 * H


def test_normalisation_polar(name: str) -> None:
    """int_0^2h W(r) 2 pi r dr = 1."""
    kernel = make_kernel(name, H)
    r = np.linspace(0.0, 2.0 * H, 20_001)
    integral = np.trapezoid(kernel_values(kernel, r) * 2.0 * np.pi * r, r)
    assert abs(integral - 1.0) < 1e-3


def test_normalisation_on_a_cartesian_grid(name: str) -> None:
    """Midpoint rule over the square [-2h, 2h]^2: no polar symmetry assumed."""
    kernel = make_kernel(name, H)
    n = 400
    dx = 4.0 * H / n
    centres = -2.0 * H + dx * (np.arange(n) + 0.5)
    xg, zg = np.meshgrid(centres, centres, indexing="ij")
    w = kernel_values(kernel, np.hypot(xg, zg))
    assert w.shape == (n, n)
    assert abs(w.sum() * dx * dx - 1.0) < 1e-3


def test_value_is_non_negative_non_increasing_and_zero_from_2h(name: str) -> None:
    kernel = make_kernel(name, H)
    r = np.linspace(0.0, 3.0 * H, 3001)
    w = kernel_values(kernel, r)
    assert np.all(w >= 0.0)
    assert np.all(np.diff(w) <= 0.0)
    assert np.all(w[r >= 2.0 * H] == 0.0)
    assert kernel_value(kernel, 2.0 * H) == 0.0
    assert _value_and_factor(kernel, 2.0 * H) == (0.0, 0.0)


def test_gradient_factor_at_the_origin(name: str) -> None:
    kernel = make_kernel(name, H)
    factor = _value_and_factor(kernel, 0.0)[1]
    if name == "quadratic":
        assert factor == 0.0  # F diverges like 1/r; the origin is defined to give 0
    else:
        assert math.isfinite(factor) and factor < 0.0
        limit = kernel_gradient_factors(kernel, np.array([1e-9 * H]))[0]
        assert factor == pytest.approx(limit, rel=1e-6)


def test_gradient_factor_matches_central_difference(name: str) -> None:
    """F(r) r = dW/dr, checked against (W(r + d) - W(r - d)) / (2 d)."""
    kernel = make_kernel(name, H)
    r = np.linspace(0.02 * H, 1.98 * H, 199)
    step = 1e-6 * H
    dwdr_numeric = (kernel_values(kernel, r + step) - kernel_values(kernel, r - step)) / (2 * step)
    dwdr = kernel_gradient_factors(kernel, r) * r
    scale = np.abs(dwdr).max()
    np.testing.assert_allclose(dwdr, dwdr_numeric, rtol=1e-5, atol=1e-6 * scale)


def test_gradient_is_antisymmetric(name: str) -> None:
    """grad_a W_ab = -grad_b W_ba, exactly, and equals the reference F(r) r_ab."""
    kernel = make_kernel(name, H)
    rng = np.random.default_rng(3)
    for _ in range(50):
        xa, za, xb, zb = rng.uniform(-1.2 * H, 1.2 * H, 4)
        grad_a = np.array(_pair_gradient(kernel, xa, za, xb, zb))
        grad_b = np.array(_pair_gradient(kernel, xb, zb, xa, za))
        assert np.array_equal(grad_a, -grad_b)
        r_ab = np.array([xa - xb, za - zb])
        expected = naive.kernel_gradient_factor(name, np.hypot(*r_ab), H) * r_ab
        np.testing.assert_allclose(grad_a, expected, rtol=1e-10, atol=1e-10 * kernel.f_norm * H)


def test_jitted_values_equal_the_numpy_reference(name: str) -> None:
    kernel = make_kernel(name, H)
    r = np.linspace(1e-4 * H, 2.5 * H, 2501)
    w_ref = naive.kernel_w(name, r, H)
    f_ref = naive.kernel_gradient_factor(name, r, H)
    np.testing.assert_allclose(
        kernel_values(kernel, r), w_ref, rtol=1e-12, atol=1e-12 * kernel.w_norm
    )
    np.testing.assert_allclose(
        kernel_gradient_factors(kernel, r), f_ref, rtol=1e-10, atol=1e-12 * kernel.f_norm
    )


def test_python_role_calls_equal_jitted_ones(name: str) -> None:
    kernel = make_kernel(name, H)
    for r in (0.0, 0.3 * H, H, 1.7 * H, 2.0 * H, 2.4 * H):
        value, factor = _value_and_factor(kernel, r)
        assert kernel_value(kernel, r) == pytest.approx(value, rel=1e-14, abs=0.0)
        assert kernel_gradient_factor(kernel, r) == pytest.approx(factor, rel=1e-14, abs=0.0)


def test_roles_reject_a_term_that_is_not_a_kernel() -> None:
    with pytest.raises(TypeError, match="no implementation"):
        kernel_value((1.0, 2.0), 0.5)


@settings(max_examples=300, deadline=None)
@given(
    name=st.sampled_from(KERNEL_NAMES),
    h=st.floats(min_value=1e-3, max_value=1e2),
    q=st.floats(min_value=1e-6, max_value=3.0),
)
def test_random_r_and_h_match_the_reference(name: str, h: float, q: float) -> None:
    kernel = make_kernel(name, h)
    r = q * h
    value, factor = _value_and_factor(kernel, r)
    assert value >= 0.0 and factor <= 0.0
    if r >= 2.0 * h:
        assert value == 0.0 and factor == 0.0
    assert _value_and_factor(kernel, support_radius(kernel)) == (0.0, 0.0)
    w_ref = float(naive.kernel_w(name, r, h))
    f_ref = float(naive.kernel_gradient_factor(name, r, h))
    assert value == pytest.approx(w_ref, rel=1e-10, abs=1e-12 * kernel.w_norm)
    assert factor == pytest.approx(f_ref, rel=1e-9, abs=1e-12 * kernel.f_norm)
    # the shape depends on q only: h^2 W(q h, h) and h^4 F(q h, h) do not depend on h
    unit = make_kernel(name, 1.0)
    unit_value, unit_factor = _value_and_factor(unit, r / h)
    assert value * h**2 == pytest.approx(unit_value, rel=1e-10, abs=1e-12)
    assert factor * h**4 == pytest.approx(unit_factor, rel=1e-9, abs=1e-12)
