"""
Shape guard: no segment may spin the body (doc/theory.md, section 6).

A quaternion segment from ``Q0`` to ``Q1`` is acceptable while its normalised curve stays
near the shortest great-circle arc between them on S^3, and while ``|q(t)|`` stays within a
factor ``NORM_RANGE`` of the unit ends. Distances are reported as rotation
angles (twice the angle on S^3), so that a curve through ``-Q0`` (a full turn of the body)
counts as far away even though it is the same rotation as ``Q0``.

Most segments of smooth motions are certified from their control polygon alone (the curve is
a convex combination of its control points); only the others are sampled.
"""

from __future__ import annotations

from dataclasses import dataclass
import functools

import numpy as np

from ..kernels import dot4, inline, kernel, nan_max, nan_min
from ..maths.bezier import bernstein_basis, bezier_point, planes

# Allowed excursion from the arc: this many radians, or the arc's own angle if larger.
MIN_EXCURSION_BOUND = 0.5
# A cubic that balloons (|q| >> 1) keeps its rotations near the arc but drags the origin's
# trajectory w / r, r = |q|^2, far off; |q| within this factor of 1 keeps it near (design
# notes).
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
    passed : ndarray of bool, shape (S,)
        Segments within the excursion bound and the norm range (``passes``).

    """

    min_norm: np.ndarray
    max_norm: np.ndarray
    excursion: np.ndarray
    bound: np.ndarray
    passed: np.ndarray


def check_shape(ctrl_wxyz: np.ndarray) -> ShapeCheck:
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
    out = np.empty((4, len(ctrl_wxyz)))
    passed = np.empty(len(ctrl_wxyz), dtype=bool)
    _shape_kernel(planes(ctrl_wxyz), sample_basis(ctrl_wxyz.shape[1] - 1), out, passed)
    min_norm, max_norm, excursion, bound = out
    return ShapeCheck(min_norm=min_norm, max_norm=max_norm, excursion=excursion, bound=bound,
                      passed=passed)


@kernel
def _shape_kernel(ctrl_planes, basis, out, passed):
    """``check_shape`` into the rows ``min_norm, max_norm, excursion, bound`` of ``out``."""
    last = ctrl_planes.shape[1] - 1
    # One segment's control points, gathered from the planes ``(4, n + 1, S)``.
    ctrl = np.empty((last + 1, 4))
    result = np.empty(4)
    for s in range(ctrl_planes.shape[2]):
        for j in range(last + 1):
            for d in range(4):
                ctrl[j, d] = ctrl_planes[d, j, s]
        shape_into(ctrl, basis, result)
        for r in range(4):
            out[r, s] = result[r]
        passed[s] = passes(result)


@inline
def shape_into(ctrl: np.ndarray, basis: np.ndarray, out: np.ndarray) -> float:
    """
    One segment's ``min_norm, max_norm, excursion, bound`` into ``out (4,)``.

    ``ctrl (n + 1, 4)``: its control points; ``basis``: ``sample_basis(n)``. Return the
    rotation angle between the end rotations (NaN for NaN control points).
    """
    last = ctrl.shape[0] - 1
    start, end = ctrl[0], ctrl[last]
    cos_arc = nan_min(nan_max(dot4(start, end), -1.0), 1.0)
    arc = 2.0 * np.arccos(cos_arc)
    out[3] = nan_max(MIN_EXCURSION_BOUND, arc)
    # Every point of the curve lies within ``dev`` of the chord Q0 Q1, whose points have
    # norms in [cos(arc / 2), 1] and directions on the arc.
    # Distances of the inner control points B to the chord, from dot products only:
    # |B - Q0 - a (Q1 - Q0)|^2 with a the clipped projection parameter.
    chord2 = 2.0 - 2.0 * cos_arc
    dev2 = 0.0
    for j in range(1, last):
        inner = ctrl[j]
        b_start = dot4(inner, start)
        along_chord = dot4(inner, end) - b_start - (cos_arc - 1.0)
        offset2 = dot4(inner, inner) - 2.0 * b_start + 1.0
        along = nan_min(nan_max(along_chord / chord2, 0.0), 1.0) if chord2 > 0.0 else 0.0
        dev2 = nan_max(dev2, offset2 - 2.0 * along * along_chord + along ** 2 * chord2)
    dev = np.sqrt(dev2)
    nearest = np.sqrt((1.0 + cos_arc) / 2.0)
    out[0] = nearest - dev
    out[1] = 1.0 + dev
    out[2] = 2.0 * np.arcsin(nan_min(1.0, dev / nearest))
    if not passes(out):
        _sample_segment(ctrl, cos_arc, basis, out)
    return arc


@inline
def passes(out: np.ndarray) -> bool:
    """Whether one segment's ``min_norm, max_norm, excursion, bound`` pass the guard."""
    return out[2] <= out[3] and out[1] <= NORM_RANGE and out[0] >= 1.0 / NORM_RANGE


@inline
def _sample_segment(ctrl: np.ndarray, cos_arc: float, basis: np.ndarray,
                    out: np.ndarray) -> None:
    """Sample ``min |q|, max |q|`` and the excursion of one segment ``ctrl (n + 1, 4)``."""
    start, end = ctrl[0], ctrl[-1]
    sin_arc = np.sqrt(1.0 - cos_arc ** 2)
    # Where the arc is a point, any unit vector orthogonal to it works: the in-arc test fails.
    e2 = (end - cos_arc * start) / (sin_arc if sin_arc > 0.0 else 1.0)
    lo, hi, worst = np.inf, -np.inf, np.inf
    q = np.empty(4)
    for m in range(basis.shape[0]):
        bezier_point(ctrl, basis[m], q)
        norm = np.sqrt(dot4(q, q))
        # Cosine of the S^3 distance from q / |q| to the arc: to the arc's great circle where
        # the point projects inside the arc, else to the nearer end.
        a, b = dot4(q, start), dot4(q, e2)
        if b >= 0.0 and a * sin_arc - b * cos_arc >= 0.0 and sin_arc > 0.0:
            cos_dist = np.hypot(a, b)
        else:
            cos_dist = nan_max(a, a * cos_arc + b * sin_arc)
        cos_dist = cos_dist / norm if norm > 0.0 else -1.0
        lo, hi, worst = nan_min(lo, norm), nan_max(hi, norm), nan_min(worst, cos_dist)
    out[0], out[1] = lo, hi
    out[2] = 2.0 * np.arccos(nan_min(nan_max(worst, -1.0), 1.0))


@functools.lru_cache(maxsize=None)
def sample_basis(degree: int) -> np.ndarray:
    """Bernstein basis ``(SAMPLES - 1, degree + 1)`` at the guard's interior samples."""
    # Shared by every caller, and only read by the kernels; writeable, the one layout of
    # ``kernels.Kernel`` (a read-only array would be copied at every call).
    return bernstein_basis(degree, np.linspace(0.0, 1.0, SAMPLES + 1)[1:-1])
