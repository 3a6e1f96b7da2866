"""
Translational part of a rational motion (paper Section 7, SPEC section 7).

The origin moves on ``c = w / r`` with ``r = |q|^2``; ``w`` is the quintic that carries the
position data through the reparameterization ``phi`` found in the rotational part.
"""

import numpy as np

from .bezier import end_derivatives
from .chunking import by_chunks


def weight_end_derivatives(q_ctrl):
    """``r, r', r''`` of ``r = |q|^2`` at both ends, ``(S, 2, 3)``."""
    e = end_derivatives(q_ctrl)
    q, dq, ddq = e[:, :, 0], e[:, :, 1], e[:, :, 2]
    r = np.einsum('sed,sed->se', q, q)
    dr = 2.0 * np.einsum('sed,sed->se', q, dq)
    ddr = 2.0 * (np.einsum('sed,sed->se', dq, dq) + np.einsum('sed,sed->se', q, ddq))
    return np.stack([r, dr, ddr], axis=-1)


@by_chunks
def hermite_weight_derivatives(phi1, lam1, phi2, lam2, qu, uu, qv):
    """
    ``r, r', r''`` of ``r = |q|^2`` at both ends, from the G2 conditions (9)-(10).

    With unit ``Q``, ``q' = lambda' Q + phi' U`` and
    ``q'' = lambda'' Q + (2 lambda' phi' + phi'') U + phi'^2 V`` at each end, so ``r`` needs
    only three dot products of the knot data, not the control points.

    Parameters
    ----------
    phi1, lam1, phi2, lam2 : ndarray, shape (S, 2)
        ``phi'``, ``lambda'``, ``phi''``, ``lambda''`` at ``t = 0, 1``.
    qu, uu, qv : ndarray, shape (S, 2)
        ``<Q, U>``, ``<U, U>``, ``<Q, V>`` of the segment-local data at both ends.

    Returns
    -------
    ndarray, shape (S, 2, 3)

    """
    dq2 = lam1 ** 2 + 2.0 * lam1 * phi1 * qu + phi1 ** 2 * uu
    dr = 2.0 * (lam1 + phi1 * qu)
    ddr = 2.0 * (dq2 + lam2 + (2.0 * lam1 * phi1 + phi2) * qu + phi1 ** 2 * qv)
    return np.stack([np.ones_like(dr), dr, ddr], axis=-1)


@by_chunks
def translation_ctrl(rd, phi1, phi2, c, t, f):
    """
    Quintic ``w`` control points ``(S, 6, 3)`` of every segment.

    Parameters
    ----------
    rd : ndarray, shape (S, 2, 3)
        ``r, r', r''`` at ``t = 0, 1`` (``weight_end_derivatives``).
    phi1, phi2 : ndarray, shape (S, 2)
        ``phi'`` and ``phi''`` at ``t = 0, 1``.
    c, t, f : ndarray, shape (S, 2, 3)
        Positions and their first and second derivatives in the segment-local parameter,
        at the start and end of each segment.

    """
    n_seg = len(rd)
    # Component-major (3, 2S) views: the scalar factors then broadcast along whole rows,
    # which numpy does several times faster than along a trailing axis of length 3.
    r, dr, ddr = (rd[..., i].reshape(-1) for i in range(3))
    p1, p2 = phi1.reshape(-1), phi2.reshape(-1)
    c, t, f = (x.reshape(-1, 3).T for x in (c, t, f))
    w = r * c
    dw = dr * c + p1 * t
    ddw = ddr * c + (2.0 * dr * p1 + p2) * t + p1 ** 2 * f
    # Stored component-major (memory order (3, 6, S)), like the quaternion control points.
    ctrl = np.empty((3, 6, n_seg))
    ctrl[:, 0], ctrl[:, 5] = w[:, 0::2], w[:, 1::2]
    ctrl[:, 1] = ctrl[:, 0] + dw[:, 0::2] / 5.0
    ctrl[:, 4] = ctrl[:, 5] - dw[:, 1::2] / 5.0
    ctrl[:, 2] = ddw[:, 0::2] / 20.0 + 2.0 * ctrl[:, 1] - ctrl[:, 0]
    ctrl[:, 3] = ddw[:, 1::2] / 20.0 + 2.0 * ctrl[:, 4] - ctrl[:, 5]
    return ctrl.transpose(2, 1, 0)
