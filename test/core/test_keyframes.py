"""One pass over many motions' keyframe rotations: unit, aligned quaternions, motion by motion."""

import numpy as np
from ratmotion_ros.core.keyframes import aligned_quaternions
from ratmotion_ros.core.maths.quaternion import xyzw_to_wxyz


def _motions(sizes, seed=3):
    rng = np.random.default_rng(seed)
    n = sum(sizes)
    quat_xyzw = rng.normal(size=(n, 4)) * rng.uniform(0.5, 2.0, size=(n, 1))
    starts = np.concatenate([[0], np.cumsum(sizes)[:-1]]).astype(np.int64)
    return quat_xyzw, starts


def test_every_motion_is_normalised_and_aligned_on_its_own():
    sizes = [5, 2, 9]
    quat_xyzw, starts = _motions(sizes)
    aligned = aligned_quaternions(quat_xyzw, starts)
    norms = np.linalg.norm(quat_xyzw, axis=1)
    np.testing.assert_array_equal(aligned.norms, norms)
    for start, size in zip(starts, sizes):
        rows = slice(start, start + size)
        q = xyzw_to_wxyz(quat_xyzw[rows]) / norms[rows, None]
        signs = aligned.signs[rows]
        # The first of each motion as given, the others flipped only to meet their neighbour.
        assert signs[0] == 1.0 and set(signs.tolist()) <= {-1.0, 1.0}
        np.testing.assert_array_equal(aligned.q[rows], q * signs[:, None])
        np.testing.assert_allclose(aligned.dots[start:start + size - 1],
                                   np.einsum('ij,ij->i', aligned.q[rows][:-1],
                                             aligned.q[rows][1:]), rtol=0, atol=1e-15)
        assert np.all(aligned.dots[start:start + size - 1] >= 0.0)
    # Between two motions there is no neighbour.
    assert np.isnan(aligned.dots[starts[1:] - 1]).all()
