"""Shared checks for the core tests: geometric continuity measured from exact derivatives."""

from math import comb

import numpy as np
import pytest
from ratmotion_ros.core import MotionInputError
from ratmotion_ros.core.knot_data import LocalData
from ratmotion_ros.core.schemes.g2.scheme import solve_segments
from ratmotion_ros.core.validation import validate_entries, validate_motion
from scipy.spatial.transform import Rotation

BODY_POINTS = np.array([[0.0, 0.0, 0.0], [0.3, -0.2, 0.5], [-1.0, 0.4, 0.2], [2.0, 1.0, -1.5]])


def frenet_jumps(motion, p_hat):
    """
    Largest jumps of unit tangent and curvature vector over the interior knots.

    Both sides are evaluated exactly at the knot (segment ``k - 1`` at ``t = 1``, segment
    ``k`` at ``t = 0``); jumps are relative to the curvature's size where that is large.
    """
    n_seg = len(motion.segments)
    left = np.arange(n_seg - 1)
    sides = []
    for seg, t in ((left, np.ones(n_seg - 1)), (left + 1, np.zeros(n_seg - 1))):
        d1 = motion.point_on_segment(p_hat, seg, t, order=1)
        d2 = motion.point_on_segment(p_hat, seg, t, order=2)
        speed = np.linalg.norm(d1, axis=1, keepdims=True)
        tangent = d1 / speed
        kappa = (d2 - np.sum(d2 * tangent, axis=1, keepdims=True) * tangent) / speed ** 2
        sides.append((tangent, kappa))
    (t_l, k_l), (t_r, k_r) = sides
    scale = np.maximum(1.0, np.linalg.norm(k_l, axis=1))
    return (np.max(np.linalg.norm(t_l - t_r, axis=1), initial=0.0),
            np.max(np.linalg.norm(k_l - k_r, axis=1) / scale, initial=0.0))


def assert_g2(motion, points=BODY_POINTS, tol=1e-7):
    """Check that unit tangent and curvature vector of body points agree from both sides."""
    for p_hat in points:
        tangent_jump, kappa_jump = frenet_jumps(motion, p_hat)
        assert tangent_jump < tol, (p_hat, tangent_jump)
        assert kappa_jump < tol, (p_hat, kappa_jump)


def assert_point_bezier(motion, p_hat, degree, t, tol):
    """Check the rational Bézier form of a body point's trajectory against ``point_on_segment``."""
    basis = np.array([[comb(degree, j) * x ** j * (1 - x) ** (degree - j)
                       for j in range(degree + 1)] for x in t])
    for i, ctrl in enumerate(motion.point_bezier(p_hat)):
        assert ctrl.shape == (degree + 1, 4)
        hom = basis @ ctrl
        expected = motion.point_on_segment(p_hat, np.full(len(t), i), t)
        assert np.max(np.abs(hom[:, :3] / hom[:, 3:] - expected)) < tol


def assert_interpolates(motion, positions, quat_xyzw, tol=1e-12):
    """Check that the motion passes through every keyframe pose (rotations compared up to sign)."""
    pos, quat = motion.evaluate(motion.knots)
    assert np.max(np.abs(pos - positions)) < tol * max(1.0, np.max(np.abs(positions)))
    unit = quat_xyzw / np.linalg.norm(quat_xyzw, axis=1, keepdims=True)
    assert np.max(1.0 - np.abs(np.sum(quat * unit, axis=1))) < tol


def rotation_walk(rng, n_knots, step=0.4):
    """Rough random rotation walk: rotation-vector steps of about ``step`` rad per axis."""
    rotvec = np.cumsum(rng.normal(0.0, step, (n_knots, 3)), axis=0)
    return Rotation.from_rotvec(rotvec).as_quat(), np.cumsum(rng.normal(size=(n_knots, 3)), 0)


def hemisphere_signs(quat):
    """Signs ``(N,)``, the first +1, that put consecutive quaternions on one hemisphere."""
    flips = np.where(np.einsum('ij,ij->i', quat[:-1], quat[1:]) < 0.0, -1.0, 1.0)
    return np.concatenate(([1.0], np.cumprod(flips)))


def solved_segments(q0, q1, u0, u1, v0, v1):
    """Solve segment-local quaternion data ``(S, 4)`` each as the G2 build does, no positions."""
    zero = np.zeros((len(q0), 2, 3))
    local = LocalData(q0=q0, q1=q1, dq0=u0, dq1=u1, ddq0=v0, ddq1=v1, c=zero, dc=zero,
                      ddc=zero)
    return solve_segments(local, np.ones(len(q0), dtype=bool))


def g2_parameters(solved):
    """``phi', lambda', phi'', lambda''`` ``(S, 2)`` each."""
    return solved.phi[:, :2], solved.lam[:, :2], solved.phi[:, 2:], solved.lam[:, 2:]


def assert_only_middle_entry_fails(entries):
    """Of three entries ``(positions, quat_xyzw, times)``, only the middle one fails, as alone."""
    results = validate_entries(entries, 'g2')
    assert not isinstance(results[0], MotionInputError)
    assert not isinstance(results[2], MotionInputError)
    with pytest.raises(MotionInputError) as single:
        validate_motion(*entries[1], 'g2')
    assert isinstance(results[1], MotionInputError) and str(results[1]) == str(single.value)
