"""
Validated keyframes: knots, positions and unit quaternions on one hemisphere (paper, Section 4).

One motion, or several stored one after the other.
"""

from __future__ import annotations

from dataclasses import dataclass
import math

import numpy as np

from .kernels import inline, kernel

# Sums of four squares safely inside the float range: no square overflowed, and none that
# underflowed mattered. Quaternions outside are scaled first.
_SQUARES = (1e-300, 1e300)


@dataclass(frozen=True)
class Keyframes:
    """
    Validated keyframes of one or more independent motions stored one after the other.

    Attributes
    ----------
    knots : ndarray, shape (M,)
        Knots, strictly increasing within each motion.
    positions : ndarray, shape (M, 3)
    q : ndarray, shape (M, 4)
        ``quat_wxyz / |quat|``, signs flipped so that neighbours in a motion have a
        non-negative dot product (the first of each motion as given).
    signs, norms : ndarray, shape (M,)
        The flips (+1 or -1) and ``|quat_xyzw|`` of every row (inf where ``|quat_xyzw|``
        exceeds the float range; ``q`` is a unit quaternion all the same).
    starts : ndarray of int, shape (E,)
        First row of every motion, increasing from 0.
    pause : ndarray of bool, shape (M - 1,)
        Segments whose two keyframes are the same pose (``pauses.same_poses``): the motion
        holds it there. False where a segment joins two motions.
    warnings : tuple of str
        Notes on the input of a single motion (``validation.ambiguity_warnings``).

    """

    knots: np.ndarray
    positions: np.ndarray
    q: np.ndarray
    signs: np.ndarray
    norms: np.ndarray
    starts: np.ndarray
    pause: np.ndarray
    warnings: tuple[str, ...]

    @property
    def active(self) -> np.ndarray:
        """Segments within one motion, ``(M - 1,)`` bool: not the ones joining two motions."""
        active = np.ones(len(self.knots) - 1, dtype=bool)
        active[self.starts[1:] - 1] = False
        return active


@dataclass(frozen=True)
class AlignedQuaternions:
    """
    Unit, hemisphere-aligned quaternions of motions stored one after the other.

    Attributes
    ----------
    q, signs, norms : ndarray
        As in ``Keyframes``.
    dots : ndarray, shape (M - 1,)
        Dot product of rows ``m`` and ``m + 1`` of ``q``; NaN between two motions.

    """

    q: np.ndarray
    signs: np.ndarray
    norms: np.ndarray
    dots: np.ndarray


def aligned_quaternions(quat_xyzw: np.ndarray, starts: np.ndarray) -> AlignedQuaternions:
    """
    Normalise and align the keyframe rotations of motions stored one after the other.

    Parameters
    ----------
    quat_xyzw : ndarray, shape (M, 4)
        Orientations, any length; float64 and C-contiguous, as validation leaves them.
    starts : ndarray of int, shape (E,)
        First row of every motion, increasing from 0.

    Returns
    -------
    AlignedQuaternions

    """
    n_rows = len(quat_xyzw)
    bounds = np.append(starts, n_rows).astype(np.int64)
    q = np.empty((n_rows, 4))
    signs = np.empty(n_rows)
    norms = np.empty(n_rows)
    dots = np.empty(max(n_rows - 1, 0))
    _aligned_kernel(quat_xyzw, bounds, q, signs, norms, dots)
    return AlignedQuaternions(q=q, signs=signs, norms=norms, dots=dots)


def quaternion_norms(quat_xyzw: np.ndarray) -> np.ndarray:
    """
    Return ``|quat_xyzw|`` of every row, without overflow or underflow.

    Parameters
    ----------
    quat_xyzw : ndarray, shape (M, 4)
        Finite quaternions, any length.

    Returns
    -------
    ndarray, shape (M,)
        The norms, as ``aligned_quaternions`` gives them (inf where one exceeds the float
        range).

    """
    norms = np.empty(len(quat_xyzw))
    _norms_kernel(np.ascontiguousarray(quat_xyzw, dtype=float), norms)
    return norms


@inline
def _scaled(x: float, y: float, z: float, w: float) -> tuple[float, float, float, float, int]:
    """
    Scale the components so that their squares neither overflow nor underflow.

    Returns the scaled components and the exponent of the power of two they were divided by
    (0: not scaled, the usual case). The scaling is exact.
    """
    squares = x * x + y * y + z * z + w * w
    if _SQUARES[0] < squares < _SQUARES[1]:
        return x, y, z, w, 0
    _, exponent = math.frexp(max(abs(x), abs(y), abs(z), abs(w)))
    return (math.ldexp(x, -exponent), math.ldexp(y, -exponent), math.ldexp(z, -exponent),
            math.ldexp(w, -exponent), exponent)


@kernel
def _norms_kernel(quat_xyzw, norms):
    """``quaternion_norms`` into ``norms``."""
    for m in range(quat_xyzw.shape[0]):
        x, y, z, w, exponent = _scaled(quat_xyzw[m, 0], quat_xyzw[m, 1], quat_xyzw[m, 2],
                                       quat_xyzw[m, 3])
        # The summation order of np.linalg.norm, so the norms are the same to the bit.
        norms[m] = math.ldexp(np.sqrt(x * x + y * y + z * z + w * w), exponent)


@kernel
def _aligned_kernel(quat_xyzw, bounds, q, signs, norms, dots):
    """``aligned_quaternions`` into its output arrays, one motion at a time."""
    for e in range(bounds.shape[0] - 1):
        sign = 1.0
        # The previous row's unit quaternion before its flip: the flips chain like
        # the cumulative product of the signs of the raw dot products.
        pw = px = py = pz = 0.0
        for m in range(bounds[e], bounds[e + 1]):
            x, y, z, w, exponent = _scaled(quat_xyzw[m, 0], quat_xyzw[m, 1], quat_xyzw[m, 2],
                                           quat_xyzw[m, 3])
            norm = np.sqrt(x * x + y * y + z * z + w * w)
            norms[m] = math.ldexp(norm, exponent)
            w, x, y, z = w / norm, x / norm, y / norm, z / norm
            if m > bounds[e]:
                raw = pw * w + px * x + py * y + pz * z
                if raw < 0.0:
                    sign = -sign
                dots[m - 1] = abs(raw)
            elif m > 0:
                dots[m - 1] = np.nan
            signs[m] = sign
            q[m, 0], q[m, 1], q[m, 2], q[m, 3] = sign * w, sign * x, sign * y, sign * z
            pw, px, py, pz = w, x, y, z
