"""
Shape guard: no segment may spin the body (SPEC section 4, last point).

A quaternion segment from ``Q0`` to ``Q1`` is acceptable while its normalised curve stays
near the shortest great-circle arc between them on S^3, and while ``|q(t)|`` stays within a
factor ``NORM_RANGE`` of the unit ends. Distances are reported as rotation
angles (twice the angle on S^3), so that a curve through ``-Q0`` (a full turn of the body)
counts as far away even though it is the same rotation as ``Q0``.

Most segments of smooth motions are certified from their control polygon alone (the curve is
a convex combination of its control points); only the others are sampled.
"""

from dataclasses import dataclass
import functools

import numpy as np

from .bezier import bernstein_basis, product_weights
from .chunking import by_chunks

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
        Smallest and largest ``|q(t)|`` over the samples, or for certified segments a lower
        and an upper bound of them.
    excursion : ndarray, shape (S,)
        Largest rotation angle (rad) from the shortest arc between the end rotations over the
        samples, or for certified segments an upper bound of it.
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


@by_chunks
def check_shape(ctrl_wxyz):
    """
    Measure how far each segment strays from its shortest arc and from the unit sphere.

    Parameters
    ----------
    ctrl_wxyz : ndarray, shape (S, n + 1, 4)
        Bézier control quaternions; the first and last are the unit end quaternions.

    Returns
    -------
    ShapeCheck

    """
    # Component-major (4, n + 1, S): dot products over long rows.
    planes = ctrl_wxyz.transpose(2, 1, 0)
    start, end = planes[:, 0], planes[:, -1]
    cos_arc = np.clip(np.einsum('ds,ds->s', start, end), -1.0, 1.0)
    bound = np.maximum(MIN_EXCURSION_BOUND, 2.0 * np.arccos(cos_arc))
    # Every point of the curve lies within ``dev`` of the chord Q0 Q1, whose points have
    # norms in [cos(arc / 2), 1] and directions on the arc.
    # Distances of the inner control points B to the chord, from dot products only:
    # |B - Q0 - a (Q1 - Q0)|^2 with a the clipped projection parameter.
    chord2 = 2.0 - 2.0 * cos_arc
    inner = planes[:, 1:-1]
    b_start = np.einsum('djs,ds->js', inner, start)
    along_chord = np.einsum('djs,ds->js', inner, end) - b_start - (cos_arc - 1.0)
    offset2 = np.einsum('djs,djs->js', inner, inner) - 2.0 * b_start + 1.0
    with np.errstate(divide='ignore', invalid='ignore'):
        along = np.clip(along_chord / chord2, 0.0, 1.0)
    along = np.where(chord2 > 0.0, along, 0.0)
    dev2 = offset2 - 2.0 * along * along_chord + along ** 2 * chord2
    dev = np.sqrt(np.maximum(dev2.max(axis=0), 0.0))
    nearest = np.sqrt((1.0 + cos_arc) / 2.0)
    with np.errstate(divide='ignore', invalid='ignore'):
        excursion = 2.0 * np.arcsin(np.minimum(1.0, dev / nearest))
    min_norm, max_norm = nearest - dev, 1.0 + dev
    check = ShapeCheck(min_norm=min_norm, max_norm=max_norm, excursion=excursion, bound=bound)
    sampled = np.flatnonzero(~check.passed)
    if len(sampled):
        exact = _sampled_shape(ctrl_wxyz[sampled], cos_arc[sampled])
        for name, value in zip(('min_norm', 'max_norm', 'excursion'), exact):
            getattr(check, name)[sampled] = value
    return check


def _sampled_shape(ctrl_wxyz, cos_arc):
    """Sample ``min |q|, max |q|`` and the excursion of ``(S, n + 1, 4)`` segments."""
    degree = ctrl_wxyz.shape[1] - 1
    start, end = ctrl_wxyz[:, 0], ctrl_wxyz[:, -1]
    sin_arc = np.sqrt(1.0 - cos_arc ** 2)
    ortho = end - cos_arc[:, None] * start
    # Where the arc is a point, any unit vector orthogonal to it works: the in-arc test fails.
    e2 = ortho / np.where(sin_arc > 0.0, sin_arc, 1.0)[:, None]
    # Only scalar polynomials are sampled: |q|^2 and the coordinates of q in the arc's plane,
    # from dot products of the control points, so no (S, K, 4) array is formed.
    gram = ctrl_wxyz @ ctrl_wxyz.transpose(0, 2, 1)
    norm2 = _sample_basis(2 * degree) @ np.einsum('ijm,sij->ms', product_weights(degree), gram)
    basis = _sample_basis(degree)
    a = basis @ np.einsum('sjd,sd->js', ctrl_wxyz, start)
    b = basis @ np.einsum('sjd,sd->js', ctrl_wxyz, e2)
    norm = np.sqrt(np.maximum(norm2, 0.0))
    # Cosine of the S^3 distance from q / |q| to the arc: to the arc's great circle where the
    # point projects inside the arc, else to the nearer end.
    inside = (b >= 0.0) & (a * sin_arc - b * cos_arc >= 0.0) & (sin_arc > 0.0)
    to_end = a * cos_arc + b * sin_arc
    cos_dist = np.where(inside, np.hypot(a, b), np.maximum(a, to_end))
    with np.errstate(divide='ignore', invalid='ignore'):
        cos_dist = np.where(norm > 0.0, cos_dist / norm, -1.0)
    return (norm.min(axis=0), norm.max(axis=0),
            2.0 * np.arccos(np.clip(cos_dist.min(axis=0), -1.0, 1.0)))


@functools.lru_cache(maxsize=None)
def _sample_basis(degree):
    """Bernstein basis ``(SAMPLES - 1, degree + 1)`` at the guard's interior samples."""
    basis = bernstein_basis(degree, np.linspace(0.0, 1.0, SAMPLES + 1)[1:-1])
    basis.flags.writeable = False
    return basis
