"""
Measuring motions: distance to a reference, curvature and torsion, continuity at the knots.

Everything here is measured on point trajectories ``p(u) = c(u) + R(u) p_hat`` (paper (1)),
the curvature, torsion and jumps from exact derivatives of the rational segments.
"""

from dataclasses import dataclass

import numpy as np

from ..core.errors import MotionInputError
from ..core.maths.quaternion import kinematic_bilinear, xyzw_to_wxyz
from ..core.validation import body_points_checked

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


def curvature_torsion(motion, p_hat, segment, t):
    """
    Curvature and torsion of a body point's trajectory at local parameters of segments.

    Both are invariant under reparameterization. Choosing the segment picks the side from
    which a knot is approached: segment ``i - 1`` at ``t = 1`` or segment ``i`` at ``t = 0``.

    Parameters
    ----------
    motion : SplineMotion
        The motion.
    p_hat : array_like, shape (3,)
        The body point, in the body frame.
    segment : array_like of int, shape (M,)
        Segment of each sample.
    t : array_like, shape (M,)
        Local parameters in [0, 1].

    Returns
    -------
    kappa : ndarray, shape (M,)
        Curvature ``|p' x p''| / |p'|^3``.
    tau : ndarray, shape (M,)
        Torsion ``(p' x p'') . p''' / |p' x p''|^2``; NaN where the curvature is zero.

    """
    d1, d2, d3 = (motion.point_on_segment(p_hat, segment, t, order=k) for k in (1, 2, 3))
    cross = np.cross(d1, d2)
    cross_sq = np.einsum('md,md->m', cross, cross)
    kappa = np.sqrt(cross_sq) / np.linalg.norm(d1, axis=1) ** 3
    straight = cross_sq == 0.0
    tau = np.einsum('md,md->m', cross, d3) / np.where(straight, 1.0, cross_sq)
    return kappa, np.where(straight, np.nan, tau)


@dataclass(frozen=True)
class ContinuityReport:
    """
    Jumps of body-point trajectories at the interior knots, left limit against right.

    Each knot is evaluated exactly from both sides (segment ``k - 1`` at ``t = 1`` and
    segment ``k`` at ``t = 0``); every entry is the norm of the difference. G1 motions keep
    ``position_jump`` and ``tangent_jump`` at rounding level, G2 motions also
    ``curvature_jump``, C2 motions all five.

    Attributes
    ----------
    knots : ndarray of int, shape (K,)
        Indices ``1 .. len(motion.knots) - 2`` of the interior knots.
    points : ndarray, shape (P, 3)
        The body points, in the body frame.
    position_jump : ndarray, shape (P, K)
        Of ``p``.
    velocity_jump, acceleration_jump : ndarray, shape (P, K)
        Of ``dp/du`` and ``d^2p/du^2`` (knot parameter ``u``).
    tangent_jump : ndarray, shape (P, K)
        Of the unit tangent.
    curvature_jump : ndarray, shape (P, K)
        Of the curvature vector ``kappa N``.

    """

    knots: np.ndarray
    points: np.ndarray
    position_jump: np.ndarray
    velocity_jump: np.ndarray
    acceleration_jump: np.ndarray
    tangent_jump: np.ndarray
    curvature_jump: np.ndarray


def continuity_report(motion, points):
    """
    Measure the jumps of the given body points' trajectories at every interior knot.

    Parameters
    ----------
    motion : SplineMotion
        The motion.
    points : array_like, shape (P, 3)
        Body points, in the body frame.

    Returns
    -------
    ContinuityReport

    Raises
    ------
    MotionInputError
        If ``points`` is not a finite ``(P, 3)`` array.

    """
    points = body_points_checked(points)
    knots = np.arange(1, len(motion.knots) - 1)
    sides = ((knots - 1, np.ones(len(knots))), (knots, np.zeros(len(knots))))
    jumps = []
    for p_hat in points:
        (p_l, d1_l, d2_l), (p_r, d1_r, d2_r) = (
            [motion.point_on_segment(p_hat, seg, t, order=k) for k in (0, 1, 2)]
            for seg, t in sides)
        (t_l, k_l), (t_r, k_r) = _frenet(d1_l, d2_l), _frenet(d1_r, d2_r)
        jumps.append([np.linalg.norm(a - b, axis=1) for a, b in
                      ((p_l, p_r), (d1_l, d1_r), (d2_l, d2_r), (t_l, t_r), (k_l, k_r))])
    jumps = np.array(jumps, dtype=float).reshape(len(points), 5, len(knots))
    return ContinuityReport(knots=knots, points=points, position_jump=jumps[:, 0],
                            velocity_jump=jumps[:, 1], acceleration_jump=jumps[:, 2],
                            tangent_jump=jumps[:, 3], curvature_jump=jumps[:, 4])


def _frenet(d1, d2):
    """Return unit tangent and curvature vector ``(M, 3)`` from first and second derivatives."""
    speed = np.linalg.norm(d1, axis=1, keepdims=True)
    tangent = d1 / speed
    normal_part = d2 - np.einsum('md,md->m', d2, tangent)[:, None] * tangent
    return tangent, normal_part / speed ** 2
