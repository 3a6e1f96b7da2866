"""Measuring motions: distance to a reference motion (SPEC section 8)."""

import numpy as np

from .errors import MotionInputError
from .quaternion import kinematic_bilinear, xyzw_to_wxyz

NEWTON_STEPS = 8
# Central-difference step (in the reference's parameter) for the foot-point iteration: its
# truncation error only perturbs the iteration's Jacobian and the tangent, whose effect on
# the foot point is second order in the (tiny) distance.
FD_STEP = 1e-4


def body_point(positions, quat_xyzw, p_hat):
    """World positions ``(M, 3)`` of body point ``p_hat (3,)`` at poses ``(M, 3), (M, 4)``."""
    q = xyzw_to_wxyz(quat_xyzw)
    rot = kinematic_bilinear(q, q) / np.einsum('md,md->m', q, q)[:, None, None]
    return positions + rot @ np.asarray(p_hat, dtype=float)


def parametric_distance(motion, reference, p_hat, samples_per_segment=64):
    """
    Distance of a body point's trajectory to the same point moved by a reference motion.

    The maximum over dense samples of the motion of the distance to the nearest point of
    the reference trajectory, foot points refined by Newton's method: a tight lower bound of
    the Lyche-Mørken parametric distance.

    Parameters
    ----------
    motion : SplineMotion
        The motion to measure.
    reference : callable
        ``reference(s) -> (positions (M, 3), quat_xyzw (M, 4))`` over the same parameter
        range as ``motion.knots``.
    p_hat : array_like, shape (3,)
        The body point, in the body frame.
    samples_per_segment : int
        Density of the samples of ``motion``.

    Returns
    -------
    float

    Raises
    ------
    MotionInputError
        If a foot-point iteration does not converge.

    """
    u, positions, quat_xyzw = motion.sample(samples_per_segment)
    x = body_point(positions, quat_xyzw, p_hat)
    lo, hi = motion.knots[0], motion.knots[-1]

    def ref(s):
        return body_point(*reference(np.clip(s, lo, hi)), p_hat)

    s = u.copy()
    for _ in range(NEWTON_STEPS):
        p = ref(s)
        dp = (ref(s + FD_STEP) - ref(s - FD_STEP)) / (2.0 * FD_STEP)
        ddp = (ref(s + FD_STEP) - 2.0 * p + ref(s - FD_STEP)) / FD_STEP ** 2
        g = np.einsum('md,md->m', p - x, dp)
        dg = np.einsum('md,md->m', dp, dp) + np.einsum('md,md->m', p - x, ddp)
        step = g / dg
        s = np.clip(s - step, lo, hi)
    if not np.all(np.abs(step) <= 1e-9 * max(1.0, hi - lo)):
        raise MotionInputError('foot-point iteration did not converge; the motions are too '
                               'far apart for this distance measure')
    return float(np.max(np.linalg.norm(ref(s) - x, axis=1)))
