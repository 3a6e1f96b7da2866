"""
Translational part of a rational motion (paper, Section 7; doc/theory.md, section 8).

The origin moves on ``c = w / r`` with ``r = |q|^2``; ``w`` is the quintic that carries the
position data through the reparameterization ``phi`` found in the rotational part.
"""

import numpy as np

from ..kernels import dot4, inline, kernel
from ..maths.bezier import end_derivatives


def weight_end_derivatives(q_ctrl):
    """``r, r', r''`` of ``r = |q|^2`` at both ends, ``(S, 2, 3)``."""
    e = end_derivatives(q_ctrl)
    q, dq, ddq = e[:, :, 0], e[:, :, 1], e[:, :, 2]
    r = np.einsum('sed,sed->se', q, q)
    dr = 2.0 * np.einsum('sed,sed->se', q, dq)
    ddr = 2.0 * (np.einsum('sed,sed->se', dq, dq) + np.einsum('sed,sed->se', q, ddq))
    return np.stack([r, dr, ddr], axis=-1)


@inline
def weight_into(q, dq, ddq, p1, l1, p2, l2, out):
    """``r, r', r''`` at one end from its data and ``phi', lambda', phi'', lambda''``."""
    qu, uu, qv = dot4(q, dq), dot4(dq, dq), dot4(q, ddq)
    dq2 = l1 ** 2 + 2.0 * l1 * p1 * qu + p1 ** 2 * uu
    out[0] = 1.0
    out[1] = 2.0 * (l1 + p1 * qu)
    out[2] = 2.0 * (dq2 + l2 + (2.0 * l1 * p1 + p2) * qu + p1 ** 2 * qv)


@inline
def translation_end_into(r, dr, ddr, p1, p2, c, dc, ddc, e, ctrl):
    """
    Write the three control points ``ctrl (6, 3)`` (point by row) that end ``e`` of ``w`` fixes.

    ``c, dc, ddc (3,)``: the end's position (relative to the segment's origin) and
    derivatives.
    """
    # End e fixes the control points 0, 1, 2 (e = 0) or 5, 4, 3 (e = 1).
    at, step = (0, 1) if e == 0 else (5, -1)
    for k in range(3):
        w = r * c[k]
        dw = dr * c[k] + p1 * dc[k]
        ddw = ddr * c[k] + (2.0 * dr * p1 + p2) * dc[k] + p1 ** 2 * ddc[k]
        ctrl[at, k] = w
        ctrl[at + step, k] = w + step * dw / 5.0
        ctrl[at + 2 * step, k] = ddw / 20.0 + 2.0 * ctrl[at + step, k] - w


def numerator_planes(index, phi, lam, local):
    """
    Numerators ``w`` of the segments ``index`` of ``local``, as planes ``(3, 6, K)``.

    ``phi, lam (S, 4)``: every segment's ``(phi_0', phi_1', phi_0'', phi_1'')`` and the same
    of ``lambda``, or one row ``(1, 4)`` for all segments alike (the quintic's identity).
    Each segment is built relative to its first keyframe: translation-equivariant
    (doc/theory.md, section 8).
    """
    w_planes = np.empty((3, 6, len(index)))
    _numerator_kernel(np.asarray(index, dtype=np.int64), phi, lam, local.q0, local.dq0,
                      local.ddq0, local.q1, local.dq1, local.ddq1, local.c, local.dc, local.ddc,
                      w_planes)
    return w_planes


@kernel
def _numerator_kernel(index, phi, lam, q0, dq0, ddq0, q1, dq1, ddq1, c, dc, ddc, w_planes):
    """``numerator_planes`` into ``w_planes (3, 6, K)``."""
    w_ctrl = np.empty((6, 3))
    rd, offset = np.empty(3), np.empty(3)
    shared = phi.shape[0] == 1
    for k in range(index.shape[0]):
        s = index[k]
        row = 0 if shared else s
        # The two ends by their own calls: a view chosen per end would cost every segment.
        _end_into(q0[s], dq0[s], ddq0[s], 0, s, phi[row], lam[row], c, dc, ddc, rd, offset,
                  w_ctrl)
        _end_into(q1[s], dq1[s], ddq1[s], 1, s, phi[row], lam[row], c, dc, ddc, rd, offset,
                  w_ctrl)
        for j in range(6):
            for d in range(3):
                w_planes[d, j, k] = w_ctrl[j, d]


@inline
def _end_into(q, dq, ddq, e, s, phi, lam, c, dc, ddc, rd, offset, w_ctrl):
    """Write the control points of ``w_ctrl`` that end ``e`` of segment ``s`` fixes."""
    weight_into(q, dq, ddq, phi[e], lam[e], phi[2 + e], lam[2 + e], rd)
    for d in range(3):
        offset[d] = c[s, e, d] - c[s, 0, d]
    translation_end_into(rd[0], rd[1], rd[2], phi[e], phi[2 + e], offset, dc[s, e], ddc[s, e],
                         e, w_ctrl)
