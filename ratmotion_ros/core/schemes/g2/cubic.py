"""
G2 cubic quaternion segments: the closed form of Theorem 5 (paper, Section 6).

All functions take segment-local data (derivatives with respect to ``t in [0, 1]``) as
``(S, 4)`` stacks of ``quat_wxyz`` and work on all S segments at once.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ...kernels import dot4, inline, kernel
from ...maths.gram_schmidt import copy4, ill_conditioned, normalise, remove, worse


@dataclass
class CramerRatios:
    """
    Theorem 5's ratios ``D_{i,j}`` (doc/theory.md, section 3), conditioning of ``A_0, A_1``.

    Build-local: ``scheme.solve_segments`` makes new arrays for its caller, which solves
    again the rows where the data change (``cramer_into``, one segment at a time).

    Attributes
    ----------
    d : ndarray, shape (S, 2, 4)
        ``d[:, i, j - 1] = D_{i,j}``; NaN where ``degenerate``.
    degenerate : ndarray of bool, shape (S,)
        ``A_0`` or ``A_1`` is singular or ill-conditioned.
    normal : ndarray, shape (S, 2, 4)
        Unit normal of the hyperplane spanned by ``Q_i, Q_{1-i}, U_i``: the curvature
        condition of end ``i`` is a sign condition on ``<normal, V_i>`` (Remark 6).

    """

    d: np.ndarray
    degenerate: np.ndarray
    normal: np.ndarray


@inline
def _project(x, e0, e1, out, coords, length, c):
    """Copy ``x`` into ``out`` off the plane of ``e0, e1``; its coordinates, its length."""
    length[c] = np.sqrt(dot4(x, x))
    copy4(out, x)
    coords[0] = remove(out, e0)
    coords[1] = remove(out, e1)


@inline
def cramer_scratch() -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """Work arrays of ``cramer_into``, allocated once per kernel call."""
    return np.empty((4, 4)), np.empty((4, 2)), np.empty(4), np.empty((5, 4))


@inline
def solve_into(ends: tuple[np.ndarray, ...], scratch: tuple[np.ndarray, ...], d: np.ndarray,
               normal: np.ndarray, p: np.ndarray) -> bool:
    """
    Theorem 5 on one segment: its ratios, and its cubic's parameters as if it were solvable.

    ``ends``: the segment's local data ``(q0, q1, dq0, dq1, ddq0, ddq1)``, 4-vectors; into
    ``d (2, 4)`` and ``normal (2, 4)`` (``cramer_into``) and ``p (4, 2)``
    (``parameters_into``: NaN where the segment is degenerate). Return whether it is
    degenerate; whether it is solvable is ``solvable(degenerate, d[0, 3], d[1, 3])``.
    ``scratch``: ``cramer_scratch()``.
    """
    degenerate = cramer_into(ends, scratch, d, normal)
    parameters_into(d, p)
    return degenerate


@inline
def solvable(degenerate: bool, d04: float, d14: float) -> bool:
    """
    Theorem 5's condition ``D_{0,4} < 0 < D_{1,4}``, on a segment that is not degenerate.

    It takes the two ratios, not the ratios' array: the segment loops that call it run faster
    so (doc/design-notes.md, Fit speed).
    """
    return not degenerate and d04 < 0.0 and d14 > 0.0


@inline
def cramer_into(ends: tuple[np.ndarray, ...], scratch: tuple[np.ndarray, ...], d: np.ndarray,
                normal: np.ndarray) -> bool:
    """
    Solve ``A_i x = U_{1-i}`` with ``A_i = (Q_i, Q_{1-i}, U_i, V_i)``, so ``x = D_{i,:}``.

    For one segment's local data ``ends = (q0, q1, dq0, dq1, ddq0, ddq1)``, 4-vectors, into
    its ``d (2, 4)`` and ``normal (2, 4)`` (``CramerRatios``); return whether it is
    degenerate. ``scratch``: ``cramer_scratch()``.

    Modified Gram-Schmidt in the column order of ``A_i``, with the right-hand side swept
    along (Björck's augmented form), which keeps the back-substitution as accurate as LU where
    columns are nearly parallel (short segments). Both ends share the plane of ``Q_0, Q_1``,
    so ``U_0, U_1, V_0, V_1`` are projected off it once; each end then orthonormalises its own
    ``U_i, V_i`` in the complement. The same pass gives the conditioning and the normal of
    Remark 6.
    """
    q0, q1, dq0, dq1, ddq0, ddq1 = ends
    # cols: U0, U1, V0, V1 with their in-plane coordinates and lengths.
    cols, plane, length, basis = scratch
    e0, e1, f0, f1, b = basis[0], basis[1], basis[2], basis[3], basis[4]
    copy4(e0, q0)
    r00 = normalise(e0)
    copy4(e1, q1)
    r01 = remove(e1, e0)
    r11 = normalise(e1)
    worst = worse(np.inf, r11, np.sqrt(dot4(q1, q1)))
    # Inputs may differ in memory layout, so each column is copied by its own call.
    _project(dq0, e0, e1, cols[0], plane[0], length, 0)
    _project(dq1, e0, e1, cols[1], plane[1], length, 1)
    _project(ddq0, e0, e1, cols[2], plane[2], length, 2)
    _project(ddq1, e0, e1, cols[3], plane[3], length, 3)
    for i in range(2):
        # Columns U_i, V_i and right-hand side U_{1-i} of end i.
        cu, cv, cb = (0, 2, 1) if i == 0 else (1, 3, 0)
        copy4(f0, cols[cu])
        r22 = normalise(f0)
        copy4(f1, cols[cv])
        r23 = remove(f1, f0)
        r33 = normalise(f1)
        copy4(b, cols[cb])
        y2 = remove(b, f0)
        y3 = dot4(f1, b)
        x4 = y3 / r33
        x3 = (y2 - r23 * x4) / r22
        # Back in the plane: s = x1 Q_i + x2 Q_{1-i} with Q_0 = r00 e0 and
        # Q_1 = r01 e0 + r11 e1.
        s0 = plane[cb, 0] - x3 * plane[cu, 0] - x4 * plane[cv, 0]
        s1 = plane[cb, 1] - x3 * plane[cu, 1] - x4 * plane[cv, 1]
        x_q1 = s1 / r11
        x_q0 = (s0 - r01 * x_q1) / r00
        d[i, 0], d[i, 1] = (x_q0, x_q1) if i == 0 else (x_q1, x_q0)
        d[i, 2], d[i, 3] = x3, x4
        copy4(normal[i], f1)
        worst = worse(worse(worst, r22, length[cu]), r33, length[cv])
    degenerate = ill_conditioned(worst)
    if degenerate:
        for i in range(2):
            for j in range(4):
                d[i, j] = np.nan
    return degenerate


@inline
def parameters_into(d: np.ndarray, p: np.ndarray) -> None:
    """
    Reparameterization and scaling derivatives of one segment's G2 cubic (Theorem 5, eq. (26)).

    From ``D_{i,j}`` of a solvable segment, ``d (2, 4)``, into ``p (4, 2)``: rows ``phi_i'``,
    ``lambda_i'``, ``phi_i''``, ``lambda_i''``, columns ``t = i``.
    """
    d04, d14 = d[0, 3], d[1, 3]
    p[0, 0] = 2.0 * np.cbrt(d04 ** 2 * d14)
    p[0, 1] = -2.0 * np.cbrt(d14 ** 2 * d04)
    p[1, 0] = -3.0 - p[0, 0] * d[1, 1]
    p[1, 1] = 3.0 - p[0, 1] * d[0, 1]
    for i in range(2):
        sign = 1.0 - 2.0 * i
        # m_i = (-1)^(1 - i) phi_{1-i}' / 3, from (26).
        m = (p[0, 0] if i else -p[0, 1]) / 3.0
        p[3, i] = 6.0 * (m * d[i, 0] - 1.0 - 2.0 * sign * p[1, i] / 3.0)
        p[2, i] = 6.0 * (m * d[i, 2] - 2.0 * sign * p[0, i] / 3.0 - p[1, i] * p[0, i] / 3.0)


def g2_cubic_ctrl(q0: np.ndarray, q1: np.ndarray, dq0: np.ndarray, dq1: np.ndarray,
                  phi1: np.ndarray, lam1: np.ndarray,
                  index: np.ndarray | None = None) -> np.ndarray:
    """
    Cubic control quaternions ``(K, 4, 4)`` from (22): ``B0 = Q0 ... B3 = Q1``.

    Of the segments ``index`` (default all); ``phi1, lam1 (S, 2)`` hold ``phi'`` and
    ``lambda'`` at both ends in their first two columns (wider rows, as ``(S, 4)`` stacks of
    first and second derivatives, are read there). Stored component-major (memory order
    ``(4, 4, K)``), as every control-point stack of the core: evaluation then works on long
    rows.
    """
    index = np.arange(len(q0)) if index is None else index
    ctrl = np.empty((4, 4, len(index)))
    _cubic_kernel(q0, q1, dq0, dq1, phi1, lam1, index, ctrl)
    return ctrl.transpose(2, 1, 0)


@kernel
def _cubic_kernel(q0, q1, dq0, dq1, phi1, lam1, index, ctrl):
    """``g2_cubic_ctrl`` into the planes ``ctrl (4, 4, K)``."""
    points = np.empty((4, 4))
    for i in range(index.shape[0]):
        s = index[i]
        cubic_into(q0[s], q1[s], dq0[s], dq1[s], phi1[s, 0], phi1[s, 1], lam1[s, 0], lam1[s, 1],
                   points)
        for j in range(4):
            for k in range(4):
                ctrl[k, j, i] = points[j, k]


@inline
def cubic_into(q0: np.ndarray, q1: np.ndarray, dq0: np.ndarray, dq1: np.ndarray, phi0: float,
               phi1: float, lam0: float, lam1: float, ctrl: np.ndarray) -> None:
    """One segment's cubic control quaternions (22) into ``ctrl (4, 4)``, point by row."""
    for k in range(4):
        ctrl[0, k] = q0[k]
        ctrl[1, k] = q0[k] + (lam0 * q0[k] + phi0 * dq0[k]) / 3.0
        ctrl[2, k] = q1[k] - (lam1 * q1[k] + phi1 * dq1[k]) / 3.0
        ctrl[3, k] = q1[k]
