"""
The C1 cubic ``r`` of (20): the cubic through two points with given end derivatives.

With quaternion data it is the paper's ``r``; the G2 scheme takes its second derivatives as
curvature data (Remark 6), the G1 scheme its points (Remark 4) and, with position data, the
position cubic between two keyframes.
"""

from __future__ import annotations

import numpy as np

from ..kernels import inline, kernel


@inline
def _inner(p0, p1, d0, d1):
    """Inner control points ``p0 + d0 / 3`` and ``p1 - d1 / 3`` of one component."""
    return p0 + d0 / 3.0, p1 - d1 / 3.0


def c1_cubic_ctrl(p0: np.ndarray, p1: np.ndarray, d0: np.ndarray,
                  d1: np.ndarray) -> np.ndarray:
    """
    Cubic Bézier ``(S, 4, dim)`` with ``p(0) = p0, p(1) = p1, p'(0) = d0, p'(1) = d1``.

    Parameters
    ----------
    p0, p1, d0, d1 : ndarray, shape (S, dim)
        End points and end derivatives, in the local parameter ``t in [0, 1]``.

    """
    p0, p1, d0, d1 = (np.ascontiguousarray(x, dtype=float) for x in (p0, p1, d0, d1))
    ctrl = np.empty((len(p0), 4, p0.shape[1]))
    _ctrl_kernel(p0, p1, d0, d1, ctrl)
    return ctrl


@kernel
def _ctrl_kernel(p0, p1, d0, d1, ctrl):
    """``c1_cubic_ctrl`` into ``ctrl (S, 4, dim)``."""
    for s in range(p0.shape[0]):
        for k in range(p0.shape[1]):
            ctrl[s, 0, k], ctrl[s, 3, k] = p0[s, k], p1[s, k]
            ctrl[s, 1, k], ctrl[s, 2, k] = _inner(p0[s, k], p1[s, k], d0[s, k], d1[s, k])


def c1_curvatures(q: np.ndarray, dq: np.ndarray, h: np.ndarray, seg: np.ndarray,
                  end: int) -> np.ndarray:
    """
    Second derivatives of the C1 cubics (20) at one end of chosen segments.

    Parameters
    ----------
    q, dq : ndarray, shape (N + 1, 4)
        Unit quaternions and their first derivatives at the knots.
    h : ndarray, shape (N,)
        Segment lengths.
    seg : ndarray of int, shape (K,)
        Segments.
    end : int
        0 for ``r''(0)``, 1 for ``r''(1)``.

    Returns
    -------
    ndarray, shape (K, 4)
        ``V^L_i``-type replacements of Remark 6, in the knot parameter; in the local one,
        ``D_{0,4}(r''(0)) = -1/2`` and ``D_{1,4}(r''(1)) = 1/2``.

    """
    out = np.empty((len(seg), 4))
    _curvatures_kernel(q, dq, h, seg, end, out)
    return out


@kernel
def _curvatures_kernel(q, dq, h, seg, end, out):
    """``c1_curvatures`` into ``out (K, 4)``."""
    for i in range(seg.shape[0]):
        c1_curvature(q, dq, h, seg[i], end, out[i])


@inline
def c1_curvature(q: np.ndarray, dq: np.ndarray, h: np.ndarray, seg: int, end: int,
                 out: np.ndarray) -> None:
    """``r''`` at ``end`` of segment ``seg``'s C1 cubic (knot parameter) into 4-vector ``out``."""
    hs = h[seg]
    for k in range(4):
        b0, b3 = q[seg, k], q[seg + 1, k]
        b1, b2 = _inner(b0, b3, dq[seg, k] * hs, dq[seg + 1, k] * hs)
        # The second derivative of a cubic Bézier at an end: 6 times its second difference.
        r = 6.0 * (b0 - 2.0 * b1 + b2) if end == 0 else 6.0 * (b3 - 2.0 * b2 + b1)
        out[k] = r / hs ** 2
