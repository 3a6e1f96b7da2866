"""
Translational part of a rational motion (paper, Section 7; doc/theory.md, section 8).

The origin moves on ``c = w / r`` with ``r = |q|^2``; ``w`` is the quintic that carries the
position data through the reparameterization ``phi`` found in the rotational part.
"""

from __future__ import annotations

import numpy as np

from ..kernels import dot4, inline, kernel
from ..knot_data import LocalData
from ..maths.bezier import end_derivatives


def weight_end_derivatives(q_ctrl: np.ndarray) -> np.ndarray:
    """``r, r', r''`` of ``r = |q|^2`` at both ends, ``(S, 2, 3)``."""
    e = end_derivatives(q_ctrl)
    q, dq, ddq = e[:, :, 0], e[:, :, 1], e[:, :, 2]
    r = np.einsum('sed,sed->se', q, q)
    dr = 2.0 * np.einsum('sed,sed->se', q, dq)
    ddr = 2.0 * (np.einsum('sed,sed->se', dq, dq) + np.einsum('sed,sed->se', q, ddq))
    return np.stack([r, dr, ddr], axis=-1)


@inline
def _weight_into(q: np.ndarray, dq: np.ndarray, ddq: np.ndarray, p1: float, l1: float,
                 p2: float, l2: float, out: np.ndarray) -> None:
    """``r, r', r''`` at one end from its data and ``phi', lambda', phi'', lambda''``."""
    qu, uu, qv = dot4(q, dq), dot4(dq, dq), dot4(q, ddq)
    dq2 = l1 ** 2 + 2.0 * l1 * p1 * qu + p1 ** 2 * uu
    out[0] = 1.0
    out[1] = 2.0 * (l1 + p1 * qu)
    out[2] = 2.0 * (dq2 + l2 + (2.0 * l1 * p1 + p2) * qu + p1 ** 2 * qv)


def numerator_planes(index: np.ndarray, phi: np.ndarray, lam: np.ndarray,
                     local: LocalData) -> np.ndarray:
    """
    Numerators ``w`` of the segments ``index`` of ``local``, as planes ``(3, 6, K)``.

    ``phi, lam (S, 4)``: every segment's ``(phi_0', phi_1', phi_0'', phi_1'')`` and the same
    of ``lambda``, or one row ``(1, 4)`` for all segments alike (the quintic's identity).
    Each segment is built relative to its first keyframe: translation-equivariant
    (doc/theory.md, section 8).
    """
    w_planes = np.empty((3, 6, len(index)))
    _numerator_kernel(np.asarray(index, dtype=np.int64), (phi, lam), local.stacks, w_planes)
    return w_planes


@kernel
def _numerator_kernel(index, parameters, local, w_planes):
    """``numerator_planes`` into ``w_planes (3, 6, K)``."""
    phi, lam = parameters
    w_ctrl = np.empty((6, 3))
    scratch = numerator_scratch()
    shared = phi.shape[0] == 1
    for k in range(index.shape[0]):
        s = index[k]
        row = 0 if shared else s
        numerator_into(s, phi[row], lam[row], local, scratch, w_ctrl)
        for j in range(6):
            for d in range(3):
                w_planes[d, j, k] = w_ctrl[j, d]


@inline
def numerator_scratch() -> np.ndarray:
    """Work array of ``numerator_into`` (``r, r', r''`` of an end), once per kernel call."""
    return np.empty(3)


@inline
def numerator_into(seg: int, phi: np.ndarray, lam: np.ndarray, local: tuple,
                   scratch: np.ndarray, w_ctrl: np.ndarray) -> None:
    """
    Segment ``seg``'s numerator ``w`` into ``w_ctrl (6, 3)``, control point by row.

    ``phi, lam (4,)``: its ``(phi_0', phi_1', phi_0'', phi_1'')`` and the same of
    ``lambda``; ``local``: ``LocalData.stacks``; ``scratch``: ``numerator_scratch()``.
    """
    (q0, q1, dq0, dq1, ddq0, ddq1), positions = local
    # The two ends by their own calls: a view chosen per end would cost every segment.
    _end_into(0, seg, (q0[seg], dq0[seg], ddq0[seg]), phi, lam, positions, scratch, w_ctrl)
    _end_into(1, seg, (q1[seg], dq1[seg], ddq1[seg]), phi, lam, positions, scratch, w_ctrl)


@inline
def _end_into(e: int, seg: int, quaternion: tuple[np.ndarray, ...], phi: np.ndarray,
              lam: np.ndarray, positions: tuple[np.ndarray, ...], scratch: np.ndarray,
              w_ctrl: np.ndarray) -> None:
    """
    Write the three control points of ``w_ctrl`` that end ``e`` of segment ``seg`` fixes.

    ``quaternion``: the end's ``q, dq, ddq (4,)``. The end's position is taken relative to
    the segment's first keyframe.
    """
    q, dq, ddq = quaternion
    c, dc, ddc = positions
    p1, p2 = phi[e], phi[2 + e]
    _weight_into(q, dq, ddq, p1, lam[e], p2, lam[2 + e], scratch)
    r, dr, ddr = scratch[0], scratch[1], scratch[2]
    # End e fixes the control points 0, 1, 2 (e = 0) or 5, 4, 3 (e = 1).
    at, step = (0, 1) if e == 0 else (5, -1)
    for k in range(3):
        offset = c[seg, e, k] - c[seg, 0, k]
        w = r * offset
        dw = dr * offset + p1 * dc[seg, e, k]
        ddw = ddr * offset + (2.0 * dr * p1 + p2) * dc[seg, e, k] + p1 ** 2 * ddc[seg, e, k]
        w_ctrl[at, k] = w
        w_ctrl[at + step, k] = w + step * dw / 5.0
        w_ctrl[at + 2 * step, k] = ddw / 20.0 + 2.0 * w_ctrl[at + step, k] - w
