"""
Translational part of a rational motion (paper Section 7, SPEC section 7).

The origin moves on ``c = w / r`` with ``r = |q|^2``; ``w`` is the quintic that carries the
position data through the reparameterization ``phi`` found in the rotational part.
"""

import numpy as np

from .bezier import end_derivatives, quintic_hermite_ctrl


def weight_end_derivatives(q_ctrl):
    """``r, r', r''`` of ``r = |q|^2`` at both ends, ``(S, 2, 3)``."""
    e = end_derivatives(q_ctrl)
    q, dq, ddq = e[:, :, 0], e[:, :, 1], e[:, :, 2]
    r = np.einsum('sed,sed->se', q, q)
    dr = 2.0 * np.einsum('sed,sed->se', q, dq)
    ddr = 2.0 * (np.einsum('sed,sed->se', dq, dq) + np.einsum('sed,sed->se', q, ddq))
    return np.stack([r, dr, ddr], axis=-1)


def translation_ctrl(q_ctrl, phi1, phi2, c, t, f):
    """
    Quintic ``w`` control points ``(S, 6, 3)`` of every segment.

    Parameters
    ----------
    q_ctrl : ndarray, shape (S, n + 1, 4)
        Control quaternions of the rotational part (standard form: unit at both ends).
    phi1, phi2 : ndarray, shape (S, 2)
        ``phi'`` and ``phi''`` at ``t = 0, 1``.
    c, t, f : ndarray, shape (S, 2, 3)
        Positions and their first and second derivatives in the segment-local parameter,
        at the start and end of each segment.

    """
    rd = weight_end_derivatives(q_ctrl)
    r, dr, ddr = rd[..., 0:1], rd[..., 1:2], rd[..., 2:3]
    p1, p2 = phi1[..., None], phi2[..., None]
    w = r * c
    dw = dr * c + p1 * t
    ddw = ddr * c + 2.0 * dr * p1 * t + p2 * t + p1 ** 2 * f
    data = np.stack([w, dw, ddw], axis=2)
    return quintic_hermite_ctrl(data[:, 0], data[:, 1])
