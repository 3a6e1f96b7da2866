"""
Translational part of a rational motion (paper Section 7, SPEC section 7).

The origin moves on ``c = w / r`` with ``r = |q|^2``; ``w`` is the quintic that carries the
position data through the reparameterization ``phi`` found in the rotational part.
"""

import numpy as np

from .bezier import end_derivatives
from .kernels import dot4, inline, kernel


def weight_end_derivatives(q_ctrl):
    """``r, r', r''`` of ``r = |q|^2`` at both ends, ``(S, 2, 3)``."""
    e = end_derivatives(q_ctrl)
    q, dq, ddq = e[:, :, 0], e[:, :, 1], e[:, :, 2]
    r = np.einsum('sed,sed->se', q, q)
    dr = 2.0 * np.einsum('sed,sed->se', q, dq)
    ddr = 2.0 * (np.einsum('sed,sed->se', dq, dq) + np.einsum('sed,sed->se', q, ddq))
    return np.stack([r, dr, ddr], axis=-1)


def hermite_weight_derivatives(phi1, lam1, phi2, lam2, q0, q1, u0, u1, v0, v1):
    """
    ``r, r', r''`` of ``r = |q|^2`` at both ends, from the G2 conditions (9)-(10).

    With unit ``Q``, ``q' = lambda' Q + phi' U`` and
    ``q'' = lambda'' Q + (2 lambda' phi' + phi'') U + phi'^2 V`` at each end, so ``r`` needs
    only the dot products ``<Q, U>``, ``<U, U>``, ``<Q, V>`` of the knot data, not the control
    points.

    Parameters
    ----------
    phi1, lam1, phi2, lam2 : ndarray, shape (S, 2)
        ``phi'``, ``lambda'``, ``phi''``, ``lambda''`` at ``t = 0, 1``.
    q0, q1, u0, u1, v0, v1 : ndarray, shape (S, 4)
        Segment-local quaternion data at both ends.

    Returns
    -------
    ndarray, shape (S, 2, 3)

    """
    rd = np.empty((len(phi1), 2, 3))
    _weight_kernel(phi1, lam1, phi2, lam2, q0, q1, u0, u1, v0, v1, rd)
    return rd


@kernel
def _weight_kernel(phi1, lam1, phi2, lam2, q0, q1, u0, u1, v0, v1, rd):
    """``hermite_weight_derivatives`` into ``rd (S, 2, 3)``."""
    for s in range(phi1.shape[0]):
        weight_into(q0[s], u0[s], v0[s], phi1[s, 0], lam1[s, 0], phi2[s, 0], lam2[s, 0],
                    rd[s, 0])
        weight_into(q1[s], u1[s], v1[s], phi1[s, 1], lam1[s, 1], phi2[s, 1], lam2[s, 1],
                    rd[s, 1])


@inline
def weight_into(q, u, v, p1, l1, p2, l2, out):
    """``r, r', r''`` at one end from its data and ``phi', lambda', phi'', lambda''``."""
    qu, uu, qv = dot4(q, u), dot4(u, u), dot4(q, v)
    dq2 = l1 ** 2 + 2.0 * l1 * p1 * qu + p1 ** 2 * uu
    out[0] = 1.0
    out[1] = 2.0 * (l1 + p1 * qu)
    out[2] = 2.0 * (dq2 + l2 + (2.0 * l1 * p1 + p2) * qu + p1 ** 2 * qv)


def translation_ctrl(rd, phi1, phi2, c, t, f):
    """
    Quintic ``w`` control points ``(S, 6, 3)`` of every segment.

    Stored component-major (memory order ``(3, 6, S)``), like the quaternion control points.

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
    ctrl = np.empty((3, 6, len(rd)))
    _translation_kernel(rd, phi1, phi2, c, t, f, ctrl)
    return ctrl.transpose(2, 1, 0)


@kernel
def _translation_kernel(rd, phi1, phi2, c, t, f, ctrl):
    """``translation_ctrl`` into the planes ``ctrl (3, 6, S)``."""
    points = np.empty((6, 3))
    for s in range(rd.shape[0]):
        for e in range(2):
            translation_end_into(rd[s, e, 0], rd[s, e, 1], rd[s, e, 2], phi1[s, e], phi2[s, e],
                                 c[s, e], t[s, e], f[s, e], e, points)
        for j in range(6):
            for k in range(3):
                ctrl[k, j, s] = points[j, k]


@inline
def translation_end_into(r, dr, ddr, p1, p2, c, t, f, e, ctrl):
    """
    Write the three control points ``ctrl (6, 3)`` (point by row) that end ``e`` of ``w`` fixes.

    ``c, t, f (3,)``: the end's position (relative to the segment's origin) and derivatives.
    """
    # End e fixes the control points 0, 1, 2 (e = 0) or 5, 4, 3 (e = 1).
    at, step = (0, 1) if e == 0 else (5, -1)
    for k in range(3):
        w = r * c[k]
        dw = dr * c[k] + p1 * t[k]
        ddw = ddr * c[k] + (2.0 * dr * p1 + p2) * t[k] + p1 ** 2 * f[k]
        ctrl[at, k] = w
        ctrl[at + step, k] = w + step * dw / 5.0
        ctrl[at + 2 * step, k] = ddw / 20.0 + 2.0 * ctrl[at + step, k] - w
