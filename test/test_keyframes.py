"""One pass over many motions' keyframes: unit aligned quaternions and the checks on them."""

import numpy as np
import pytest
from ratmotion_ros.core.interpolate import AMBIGUOUS_DOT, MIN_QUAT_NORM
from ratmotion_ros.core.keyframes import aligned_keyframes, IDENTICAL_DOT
from ratmotion_ros.core.quaternion import hemisphere_signs, xyzw_to_wxyz


def _motions(sizes, seed=3):
    rng = np.random.default_rng(seed)
    n = sum(sizes)
    positions = rng.normal(size=(n, 3))
    quat_xyzw = rng.normal(size=(n, 4)) * rng.uniform(0.5, 2.0, size=(n, 1))
    knots = np.concatenate([np.arange(size, dtype=float) for size in sizes])
    starts = np.concatenate([[0], np.cumsum(sizes)[:-1]]).astype(np.int64)
    return positions, quat_xyzw, knots, starts


def _aligned(positions, quat_xyzw, knots, starts):
    return aligned_keyframes(positions, quat_xyzw, knots, starts, MIN_QUAT_NORM, AMBIGUOUS_DOT)


def test_every_motion_is_normalised_and_aligned_on_its_own():
    sizes = [5, 2, 9]
    positions, quat_xyzw, knots, starts = _motions(sizes)
    aligned = _aligned(positions, quat_xyzw, knots, starts)
    norms = np.linalg.norm(quat_xyzw, axis=1)
    np.testing.assert_array_equal(aligned.norms, norms)
    for start, size in zip(starts, sizes):
        rows = slice(start, start + size)
        q = xyzw_to_wxyz(quat_xyzw[rows]) / norms[rows, None]
        signs = hemisphere_signs(q)
        np.testing.assert_array_equal(aligned.signs[rows], signs)
        np.testing.assert_array_equal(aligned.q[rows], q * signs[:, None])
        np.testing.assert_allclose(aligned.dots[start:start + size - 1],
                                   np.einsum('ij,ij->i', aligned.q[rows][:-1],
                                             aligned.q[rows][1:]), rtol=0, atol=1e-15)
        assert np.all(aligned.dots[start:start + size - 1] >= 0.0)
    # Between two motions there is no neighbour.
    assert np.isnan(aligned.dots[starts[1:] - 1]).all()
    assert not aligned.bad.any()


@pytest.mark.parametrize('spoil', [
    lambda p, q, k: p.__setitem__((6, 1), np.nan),
    lambda p, q, k: q.__setitem__((6, 3), np.inf),
    lambda p, q, k: k.__setitem__(6, np.nan),
    lambda p, q, k: q.__setitem__(6, 0.1 * MIN_QUAT_NORM),
    lambda p, q, k: k.__setitem__(6, k[5]),
    lambda p, q, k: (p.__setitem__(6, p[5]), q.__setitem__(6, 3.0 * q[5])),
])
def test_each_check_marks_only_its_motion(spoil):
    positions, quat_xyzw, knots, starts = _motions([5, 4, 3])
    spoil(positions, quat_xyzw, knots)
    np.testing.assert_array_equal(_aligned(positions, quat_xyzw, knots, starts).bad,
                                  [False, True, False])


def test_same_position_with_a_different_rotation_is_not_a_repeat():
    positions, quat_xyzw, knots, starts = _motions([4])
    positions[2] = positions[1]
    assert not _aligned(positions, quat_xyzw, knots, starts).bad.any()
    # The same rotation up to rounding is a repeat.
    quat_xyzw[2] = quat_xyzw[1] * (1.0 + 1e-16)
    assert _aligned(positions, quat_xyzw, knots, starts).dots[1] > IDENTICAL_DOT
    assert _aligned(positions, quat_xyzw, knots, starts).bad.all()


def test_nearly_opposite_neighbours_make_a_motion_ambiguous():
    positions, quat_xyzw, knots, starts = _motions([3, 3])
    angle = np.deg2rad(178.0)
    quat_xyzw[3:] = [[0, 0, 0, 1], [0, 0, np.sin(angle / 2), np.cos(angle / 2)], [0, 0, 0, 1]]
    aligned = _aligned(positions, quat_xyzw, knots, starts)
    np.testing.assert_array_equal(aligned.ambiguous, [False, True])
    assert not aligned.bad.any()
