"""Derivatives at the knots of C2 splines, against scipy's CubicSpline and RotationSpline."""

from core_checks import hemisphere_signs
import numpy as np
import pytest
from ratmotion_ros.core.estimation.spline import rotation_spline_derivatives, spline_derivatives
from ratmotion_ros.core.maths.quaternion import xyzw_to_wxyz
from scipy.interpolate import CubicSpline
from scipy.spatial.transform import Rotation, RotationSpline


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


def _rotation_keyframes(rng, n_knots, step):
    knots = np.cumsum(rng.uniform(0.2, 1.0, n_knots))
    rotations = Rotation.from_rotvec(np.cumsum(rng.normal(0.0, step, (n_knots, 3)), axis=0))
    quat = xyzw_to_wxyz(rotations.as_quat())
    return knots, quat * hemisphere_signs(quat)[:, None], rotations


def _rates(quat, first, second):
    """Body rates and accelerations from unit-curve derivatives: ``2 vec(conj(q) q^(k))``."""
    def body(d):
        return 2.0 * (quat[:, :1] * d[:, 1:] - d[:, :1] * quat[:, 1:]
                      - np.cross(quat[:, 1:], d[:, 1:]))
    return body(first), body(second)


@pytest.mark.parametrize('n_knots, step', [(3, 0.6), (4, 0.6), (10, 1.0), (200, 0.5),
                                           (30, 1e-4)])
def test_rotation_spline_matches_scipy_rotation_spline(n_knots, step):
    rng = np.random.default_rng(n_knots)
    knots, quat, rotations = _rotation_keyframes(rng, n_knots, step)
    first, second = rotation_spline_derivatives(knots, quat)
    rate, acceleration = _rates(quat, first, second)
    spline = RotationSpline(knots, rotations)
    assert _relative_error(rate, spline(knots, 1)) < 1e-9
    assert _relative_error(acceleration, spline(knots, 2)) < 1e-9


def test_rotation_spline_data_are_those_of_a_unit_curve():
    knots, quat, _ = _rotation_keyframes(np.random.default_rng(1), 20, 0.7)
    first, second = rotation_spline_derivatives(knots, quat)
    assert np.allclose(np.sum(quat * first, axis=1), 0.0, atol=1e-14)
    assert np.allclose(np.sum(quat * second, axis=1), -np.sum(first ** 2, axis=1), atol=1e-13)


def test_rotation_about_a_fixed_axis_at_constant_rate_is_exact():
    rng = np.random.default_rng(2)
    knots = np.cumsum(rng.uniform(0.1, 0.8, 12))
    omega = np.array([0.3, -1.2, 0.5])
    quat = xyzw_to_wxyz(Rotation.from_rotvec(np.outer(knots, omega)).as_quat())
    first, second = rotation_spline_derivatives(knots, quat * hemisphere_signs(quat)[:, None])
    rate, acceleration = _rates(quat * hemisphere_signs(quat)[:, None], first, second)
    assert np.allclose(rate, omega, rtol=0.0, atol=1e-12)
    assert np.allclose(acceleration, 0.0, rtol=0.0, atol=1e-11)


def test_rotation_spline_of_two_keyframes_and_given_end_rates():
    knots, quat, rotations = _rotation_keyframes(np.random.default_rng(3), 2, 0.8)
    rate, acceleration = _rates(quat, *rotation_spline_derivatives(knots, quat))
    chord = (rotations[0].inv() * rotations[1]).as_rotvec() / (knots[1] - knots[0])
    assert np.allclose(rate, chord, rtol=0.0, atol=1e-14)
    assert np.allclose(acceleration, 0.0, rtol=0.0, atol=1e-13)
    knots, quat, _ = _rotation_keyframes(np.random.default_rng(4), 8, 0.5)
    default = _rates(quat, *rotation_spline_derivatives(knots, quat))[0]
    ends = np.array([[default[0] + 0.1, default[-1] - 0.2]])
    given = _rates(quat, *rotation_spline_derivatives(knots, quat, end_rates=ends))[0]
    assert np.allclose(given[[0, -1]], ends[0], rtol=0.0, atol=1e-13)
    assert not np.allclose(given[1:-1], default[1:-1], atol=1e-6)


def test_rotation_spline_sequences_are_independent():
    rng = np.random.default_rng(6)
    parts = [_rotation_keyframes(rng, n, 0.5)[:2] for n in (2, 5, 3, 9)]
    starts = np.cumsum([0] + [len(k) for k, _ in parts[:-1]])
    joint = rotation_spline_derivatives(np.concatenate([k for k, _ in parts]),
                                        np.concatenate([q for _, q in parts]), starts)
    for (k, q), lo in zip(parts, starts):
        alone = rotation_spline_derivatives(k, q)
        for a, b in zip(joint, alone):
            assert np.allclose(a[lo:lo + len(k)], b, rtol=0.0, atol=1e-14)


@pytest.mark.filterwarnings('error')
def test_a_diverging_rate_iteration_takes_the_component_spline():
    # A gap of 2.4e-5 between gaps of about 0.9, the rotation turning over it: the
    # fixed-point iteration on the rate-squared term diverges.
    knots = np.array([0.0, 0.90586713, 0.90589092, 1.7692956, 2.35576384])
    quat = np.array([[0.81926362, -0.03085282, 0.51656669, 0.2470103],
                     [0.92459037, -0.37876859, -0.01821064, 0.03654282],
                     [0.93949231, -0.15209136, -0.14793751, -0.26895523],
                     [0.92157841, -0.02767479, -0.37810098, -0.08346846],
                     [0.85387613, -0.32708631, -0.35084363, 0.20203672]])
    quat /= np.linalg.norm(quat, axis=1, keepdims=True)
    smooth_knots, smooth, _ = _rotation_keyframes(np.random.default_rng(7), 6, 0.5)
    joint = rotation_spline_derivatives(np.concatenate([knots, smooth_knots + 3.0]),
                                        np.concatenate([quat, smooth]), np.array([0, 5]))
    component = spline_derivatives(knots, quat)
    alone = rotation_spline_derivatives(smooth_knots, smooth)
    for ours, theirs, rate_spline in zip(joint, component, alone):
        assert np.array_equal(ours[:5], theirs)
        # The other sequence keeps its rate spline.
        assert np.allclose(ours[5:], rate_spline, rtol=0.0, atol=1e-14)


@pytest.mark.filterwarnings('error')
def test_a_half_turn_end_step_has_finite_chord_rates():
    knots = np.array([0.0, 1.0, 2.0])
    quat = np.array([[1.0, 0.0, 0.0, 0.0], [0.0, -1.0, 0.0, 0.0],
                     [0.5 ** 0.5, -(0.5 ** 0.5), 0.0, 0.0]])
    first, second = rotation_spline_derivatives(knots, quat)
    assert np.all(np.isfinite(first)) and np.all(np.isfinite(second))
    rate, _ = _rates(quat, first, second)
    assert np.allclose(rate[0], [-np.pi, 0.0, 0.0], rtol=0.0, atol=1e-12)
