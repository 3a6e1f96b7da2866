"""
Keyframe rotations as unit quaternions on one hemisphere, motion by motion, with their checks.

One pass over the keyframes of motions stored one after the other gives what validation
needs (``interpolate.prepare_motion`` for one motion, ``batch`` for many at once): the unit,
hemisphere-aligned quaternions and the dot products of neighbours, and per motion whether
any keyframe is unusable and whether neighbouring rotations are nearly opposite.
"""

from dataclasses import dataclass

import numpy as np

from .kernels import kernel

# Consecutive keyframes at the same position whose rotations have a dot product above this
# are the same keyframe twice.
IDENTICAL_DOT = 1 - 1e-15


@dataclass(frozen=True)
class AlignedKeyframes:
    """
    Unit quaternions of motions stored one after the other, and the checks on them.

    Attributes
    ----------
    q : ndarray, shape (M, 4)
        ``quat_wxyz / |quat|``, signs flipped so that neighbours in a motion have a
        non-negative dot product (the first of each motion as given).
    signs : ndarray, shape (M,)
        The flips, +1 or -1.
    norms : ndarray, shape (M,)
        ``|quat_xyzw|`` of every row.
    dots : ndarray, shape (M - 1,)
        Dot product of rows ``m`` and ``m + 1`` of ``q``; NaN between two motions.
    bad : ndarray of bool, shape (E,)
        Motions with a non-finite value, a quaternion shorter than the minimum norm, a knot
        not above the one before, or a keyframe repeated.
    ambiguous : ndarray of bool, shape (E,)
        Motions with neighbouring dot products at most the ambiguity limit.

    """

    q: np.ndarray
    signs: np.ndarray
    norms: np.ndarray
    dots: np.ndarray
    bad: np.ndarray
    ambiguous: np.ndarray


def aligned_keyframes(positions, quat_xyzw, knots, starts, min_norm, ambiguous_dot):
    """
    Normalise, align and check the keyframes of motions stored one after the other.

    Parameters
    ----------
    positions : ndarray, shape (M, 3)
        Positions of the keyframes.
    quat_xyzw : ndarray, shape (M, 4)
        Their orientations, any length.
    knots : ndarray, shape (M,)
        Their knots. All three float64 and C-contiguous, as the callers' validation leaves
        them.
    starts : ndarray of int, shape (E,)
        First row of every motion, increasing from 0.
    min_norm : float
        Shortest quaternion that still gives a rotation.
    ambiguous_dot : float
        Neighbouring dot products at most this make a motion ``ambiguous``.

    Returns
    -------
    AlignedKeyframes

    """
    n_rows = len(quat_xyzw)
    bounds = np.append(starts, n_rows).astype(np.int64)
    q = np.empty((n_rows, 4))
    signs = np.empty(n_rows)
    norms = np.empty(n_rows)
    dots = np.empty(max(n_rows - 1, 0))
    bad = np.empty(len(starts), dtype=bool)
    ambiguous = np.empty(len(starts), dtype=bool)
    _aligned_kernel(positions, quat_xyzw, knots, bounds, min_norm, ambiguous_dot, q, signs,
                    norms, dots, bad, ambiguous)
    return AlignedKeyframes(q=q, signs=signs, norms=norms, dots=dots, bad=bad,
                            ambiguous=ambiguous)


@kernel
def _aligned_kernel(positions, quat_xyzw, knots, bounds, min_norm, ambiguous_dot, q, signs,
                    norms, dots, bad, ambiguous):
    """``aligned_keyframes`` into its output arrays, one motion at a time."""
    for e in range(bounds.shape[0] - 1):
        bad[e] = ambiguous[e] = False
        sign = 1.0
        # The previous row's unit quaternion before its flip: the flips chain like
        # the cumulative product of the signs of the raw dot products.
        pw = px = py = pz = 0.0
        for m in range(bounds[e], bounds[e + 1]):
            x, y, z, w = quat_xyzw[m, 0], quat_xyzw[m, 1], quat_xyzw[m, 2], quat_xyzw[m, 3]
            # The summation order of np.linalg.norm, so the norms are the same to the bit.
            norm = np.sqrt(x * x + y * y + z * z + w * w)
            norms[m] = norm
            finite = np.isfinite(knots[m])
            for k in range(4):
                finite = finite and np.isfinite(quat_xyzw[m, k])
            for k in range(3):
                finite = finite and np.isfinite(positions[m, k])
            if not (finite and norm >= min_norm):
                bad[e] = True
            w, x, y, z = w / norm, x / norm, y / norm, z / norm
            if m > bounds[e]:
                raw = pw * w + px * x + py * y + pz * z
                if raw < 0.0:
                    sign = -sign
                dots[m - 1] = abs(raw)
                same = (positions[m, 0] == positions[m - 1, 0]
                        and positions[m, 1] == positions[m - 1, 1]
                        and positions[m, 2] == positions[m - 1, 2])
                if not knots[m] - knots[m - 1] > 0.0 or (same and abs(raw) > IDENTICAL_DOT):
                    bad[e] = True
                if abs(raw) <= ambiguous_dot:
                    ambiguous[e] = True
            elif m > 0:
                dots[m - 1] = np.nan
            signs[m] = sign
            q[m, 0], q[m, 1], q[m, 2], q[m, 3] = sign * w, sign * x, sign * y, sign * z
            pw, px, py, pz = w, x, y, z
