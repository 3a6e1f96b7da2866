"""
Shape guard: no segment may spin the body (SPEC section 4, last point).

A quaternion segment from ``Q0`` to ``Q1`` is acceptable while its normalised curve stays
near the shortest great-circle arc between them on S^3, and while ``|q(t)|`` stays within a
factor ``NORM_RANGE`` of the unit ends. Distances are reported as rotation
angles (twice the angle on S^3), so that a curve through ``-Q0`` (a full turn of the body)
counts as far away even though it is the same rotation as ``Q0``.
"""

from dataclasses import dataclass

import numpy as np

from .bezier import bernstein_basis

# Allowed excursion from the arc: this many radians, or the arc's own angle if larger.
MIN_EXCURSION_BOUND = 0.5
# A cubic that balloons (|q| >> 1, measured up to 1e4 on rough rotation walks) keeps its
# rotations near the arc but drags the origin's trajectory w / r, r = |q|^2, far off: past
# |q| = 4 the origin strayed by more than a chord length from the C2 motion on such walks.
NORM_RANGE = 4.0
SAMPLES = 16


@dataclass(frozen=True)
class ShapeCheck:
    """
    Per-segment result of the guard.

    Attributes
    ----------
    min_norm, max_norm : ndarray, shape (S,)
        Smallest and largest ``|q(t)|`` over the samples.
    excursion : ndarray, shape (S,)
        Largest rotation angle (rad) from the shortest arc between the end rotations.
    bound : ndarray, shape (S,)
        ``max(MIN_EXCURSION_BOUND, angle between the end rotations)``.

    """

    min_norm: np.ndarray
    max_norm: np.ndarray
    excursion: np.ndarray
    bound: np.ndarray

    @property
    def passed(self):
        """Segments within the excursion bound and the norm range, ``(S,)`` bool."""
        return ((self.excursion <= self.bound) & (self.max_norm <= NORM_RANGE)
                & (self.min_norm >= 1.0 / NORM_RANGE))


def check_shape(ctrl_wxyz):
    """
    Sample each segment and measure how far it strays from its shortest arc.

    Parameters
    ----------
    ctrl_wxyz : ndarray, shape (S, n + 1, 4)
        Bézier control quaternions; the first and last are the unit end quaternions.

    Returns
    -------
    ShapeCheck

    """
    degree = ctrl_wxyz.shape[1] - 1
    t = np.linspace(0.0, 1.0, SAMPLES + 1)[1:-1]
    q = np.einsum('kj,sjd->skd', bernstein_basis(degree, t), ctrl_wxyz)
    norm = np.linalg.norm(q, axis=-1)
    x = q / np.where(norm > 0.0, norm, 1.0)[..., None]
    start, end = ctrl_wxyz[:, 0], ctrl_wxyz[:, -1]
    cos_arc = np.clip(np.einsum('sd,sd->s', start, end), -1.0, 1.0)
    arc = np.arccos(cos_arc)
    ortho = end - cos_arc[:, None] * start
    ortho_norm = np.linalg.norm(ortho, axis=-1)
    # Where the arc is a point, any unit vector orthogonal to it works: the in-arc test fails.
    e2 = ortho / np.where(ortho_norm > 0.0, ortho_norm, 1.0)[:, None]
    a = np.einsum('skd,sd->sk', x, start)
    b = np.einsum('skd,sd->sk', x, e2)
    theta = np.arctan2(b, a)
    inside = (theta >= 0.0) & (theta <= arc[:, None]) & (ortho_norm[:, None] > 0.0)
    to_plane = np.arccos(np.clip(np.hypot(a, b), -1.0, 1.0))
    to_start = np.arccos(np.clip(a, -1.0, 1.0))
    to_end = np.arccos(np.clip(np.einsum('skd,sd->sk', x, end), -1.0, 1.0))
    dist = np.where(inside, to_plane, np.minimum(to_start, to_end))
    dist = np.where(norm > 0.0, dist, np.pi)
    return ShapeCheck(min_norm=norm.min(axis=1), max_norm=norm.max(axis=1),
                      excursion=2.0 * dist.max(axis=1),
                      bound=np.maximum(MIN_EXCURSION_BOUND, 2.0 * arc))
