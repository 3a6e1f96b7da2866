"""Derivatives at the knots of not-a-knot C2 cubic splines, against scipy's CubicSpline."""

import numpy as np
import pytest
from ratmotion_ros.core.spline_estimation import spline_derivatives
from scipy.interpolate import CubicSpline


def _relative_error(ours, theirs):
    return np.max(np.abs(ours - theirs)) / max(np.max(np.abs(theirs)), 1e-300)


def _irregular_knots(rng, n_knots, start=0.0):
    return start + np.cumsum(rng.uniform(0.05, 2.0, n_knots))


@pytest.mark.parametrize('n_knots', [2, 3, 4, 5, 6, 11, 300])
def test_matches_scipy_not_a_knot_on_irregular_knots(n_knots):
    rng = np.random.default_rng(n_knots)
    knots = _irregular_knots(rng, n_knots)
    values = rng.normal(size=(n_knots, 7))
    first, second = spline_derivatives(knots, values)
    spline = CubicSpline(knots, values)
    assert _relative_error(first, spline(knots, 1)) < 1e-10
    if n_knots > 2:
        assert _relative_error(second, spline(knots, 2)) < 1e-10
    else:
        assert np.array_equal(second, np.zeros_like(values))


def test_matches_scipy_with_badly_graded_knots_and_large_stamps():
    rng = np.random.default_rng(3)
    # Steps from 1 ms to 2 s next to each other, and stamps far from zero.
    steps = rng.choice([1e-3, 0.01, 0.5, 2.0], 60)
    knots = 1.7e9 + np.cumsum(steps)
    values = np.cumsum(rng.normal(size=(60, 4)), axis=0)
    first, second = spline_derivatives(knots, values)
    spline = CubicSpline(knots, values)
    # Stamps near 1.7e9 s keep only ~1e-7 s of their steps: compare with scipy on the
    # same rounded knots, relative to the size of the derivatives.
    assert _relative_error(first, spline(knots, 1)) < 1e-10
    assert _relative_error(second, spline(knots, 2)) < 1e-10


@pytest.mark.parametrize('n_knots', [4, 5, 9])
def test_reproduces_cubics_exactly(n_knots):
    rng = np.random.default_rng(10 + n_knots)
    knots = _irregular_knots(rng, n_knots, start=-3.0)
    coeffs = rng.normal(size=(4, 2))
    values = np.stack([np.polyval(coeffs[:, j], knots) for j in range(2)], axis=1)
    first, second = spline_derivatives(knots, values)
    d1 = np.stack([np.polyval(np.polyder(coeffs[:, j]), knots) for j in range(2)], axis=1)
    d2 = np.stack([np.polyval(np.polyder(coeffs[:, j], 2), knots) for j in range(2)], axis=1)
    assert np.allclose(first, d1, rtol=0.0, atol=1e-9 * np.max(np.abs(d1)))
    assert np.allclose(second, d2, rtol=0.0, atol=1e-9 * np.max(np.abs(d2)))


def test_independent_sequences_get_their_own_splines():
    rng = np.random.default_rng(5)
    sizes = [2, 3, 4, 8, 5]
    parts = [(_irregular_knots(rng, n), rng.normal(size=(n, 3))) for n in sizes]
    knots = np.concatenate([k for k, _ in parts])
    values = np.concatenate([v for _, v in parts])
    starts = np.cumsum([0] + sizes[:-1])
    first, second = spline_derivatives(knots, values, starts)
    for (k, v), lo, n in zip(parts, starts, sizes):
        f, s = spline_derivatives(k, v)
        assert np.array_equal(first[lo:lo + n], f)
        assert np.array_equal(second[lo:lo + n], s)


def test_spline_is_c2_at_interior_knots():
    rng = np.random.default_rng(8)
    knots = _irregular_knots(rng, 40)
    values = rng.normal(size=(40, 1))
    first, second = spline_derivatives(knots, values)
    # Second derivatives of each cubic Hermite piece at its right end, from the slopes.
    h = np.diff(knots)[:, None]
    s = np.diff(values, axis=0) / h
    right = (-6.0 * s + 2.0 * first[:-1] + 4.0 * first[1:]) / h
    assert np.allclose(right[:-1], second[1:-1], rtol=0.0, atol=1e-9 * np.max(np.abs(second)))
