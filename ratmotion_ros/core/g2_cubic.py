"""
G2 cubic quaternion segments: the closed form of Theorem 5 (paper Section 6, SPEC section 3).

All functions take segment-local data (derivatives with respect to ``t in [0, 1]``) as
``(S, 4)`` stacks of ``quat_wxyz`` and work on all S segments at once.
"""

from dataclasses import dataclass

import numpy as np

from .chunking import by_chunks

# Columns of A_i that are nearly dependent make the closed form amplify rounding and noise
# (SPEC section 5). Each column's part orthogonal to the columns before it (Gram-Schmidt in
# the order Q_i, Q_{1-i}, U_i, V_i), relative to the column's length, measures this
# independently of the segment length: consistent data
# sampled at h = 1/128 keep it above 1e-4, while rotation about one axis or constant
# orientation with 1e-9 noise give 1e-8 and below.
DEGENERATE_RATIO = 1e-6


@dataclass(frozen=True)
class CramerRatios:
    """
    The ratios ``D_{i,j}`` of SPEC section 3 and the conditioning of ``A_0, A_1``.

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


def _dot(a, b):
    """Column-wise dot products of component-major ``(4, S)`` stacks, ``(S,)``."""
    return np.einsum('ds,ds->s', a, b)


def _sweep(x, basis):
    """
    Remove the components along orthonormal ``basis`` vectors from ``x`` (modified G-S).

    Returns
    -------
    coords : list of ndarray, shape (S,)
        The coefficients removed, in ``basis`` order.
    rest : ndarray, shape (4, S)
        What is left of ``x``.

    """
    coords = []
    for e in basis:
        coords.append(_dot(e, x))
        x = x - coords[-1] * e
    return coords, x


def _normalise(x):
    """Return ``|x|`` ``(S,)`` and ``x / |x|`` of component-major ``(4, S)`` vectors."""
    length = np.sqrt(_dot(x, x))
    return length, x / length


@by_chunks
def cramer_ratios(q0, q1, u0, u1, v0, v1):
    """
    Solve ``A_i x = U_{1-i}`` with ``A_i = (Q_i, Q_{1-i}, U_i, V_i)``, so ``x = D_{i,:}``.

    Modified Gram-Schmidt in the column order of ``A_i``, with the right-hand side swept
    along (Björck's augmented form), which keeps the back-substitution as accurate as LU where
    columns are nearly parallel (short segments). Both ends share the plane of ``Q_0, Q_1``,
    so ``U_0, U_1, V_0, V_1`` are projected off it once; each end then orthonormalises its own
    ``U_i, V_i`` in the complement. The same pass gives the conditioning and the normal of
    Remark 6.

    Parameters
    ----------
    q0, q1, u0, u1, v0, v1 : ndarray, shape (S, 4)
        Segment-local Hermite data.

    Returns
    -------
    CramerRatios

    """
    # Component-major (4, S) views: the knot data are stored so that these rows are contiguous.
    q0, q1, u0, u1, v0, v1 = (a.T for a in (q0, q1, u0, u1, v0, v1))
    with np.errstate(divide='ignore', invalid='ignore'):
        r00, e0 = _normalise(q0)
        (r01,), rest = _sweep(q1, [e0])
        r11, e1 = _normalise(rest)
        # In-plane coordinates and the parts orthogonal to the plane of U_i, V_i.
        cols = {'u0': u0, 'u1': u1, 'v0': v0, 'v1': v1}
        plane, off = {}, {}
        for name, x in cols.items():
            plane[name], off[name] = _sweep(x, [e0, e1])
        d = np.empty((len(r00), 2, 4))
        normal = np.empty((len(r00), 2, 4))
        worst = r11 / np.sqrt(_dot(q1, q1))
        for i, (u, v, b) in enumerate((('u0', 'v0', 'u1'), ('u1', 'v1', 'u0'))):
            r22, f0 = _normalise(off[u])
            (r23,), rest = _sweep(off[v], [f0])
            r33, f1 = _normalise(rest)
            (y2, y3), _ = _sweep(off[b], [f0, f1])
            x4 = y3 / r33
            x3 = (y2 - r23 * x4) / r22
            # Back in the plane: s = x1 Q_i + x2 Q_{1-i} with Q_0 = r00 e0 and
            # Q_1 = r01 e0 + r11 e1.
            s0 = plane[b][0] - x3 * plane[u][0] - x4 * plane[v][0]
            s1 = plane[b][1] - x3 * plane[u][1] - x4 * plane[v][1]
            x_q1 = s1 / r11
            x_q0 = (s0 - r01 * x_q1) / r00
            for j, x in enumerate(((x_q0, x_q1) if i == 0 else (x_q1, x_q0)) + (x3, x4)):
                d[:, i, j] = x
            normal[:, i] = f1.T
            for r, col in ((r22, cols[u]), (r33, cols[v])):
                length = np.sqrt(_dot(col, col))
                worst = np.minimum(worst, np.where(length > 0.0, r / length, 0.0))
    degenerate = ~(worst >= DEGENERATE_RATIO)
    d[degenerate] = np.nan
    return CramerRatios(d=d, degenerate=degenerate, normal=normal)


def solvable(ratios):
    """Theorem 5's condition ``D_{0,4} < 0 < D_{1,4}`` on non-degenerate segments, ``(S,)``."""
    return ~ratios.degenerate & (ratios.d[:, 0, 3] < 0.0) & (ratios.d[:, 1, 3] > 0.0)


@by_chunks
def g2_parameters(d):
    """
    Reparameterization and scaling derivatives of the unique G2 cubic (SPEC section 3).

    Parameters
    ----------
    d : ndarray, shape (S, 2, 4)
        ``D_{i,j}`` of solvable segments.

    Returns
    -------
    phi1, lam1, phi2, lam2 : ndarray, shape (S, 2)
        ``phi_i'``, ``lambda_i'``, ``phi_i''``, ``lambda_i''`` at ``t = i``.

    """
    d04, d14 = d[:, 0, 3], d[:, 1, 3]
    phi1 = np.stack([2.0 * np.cbrt(d04 ** 2 * d14), -2.0 * np.cbrt(d14 ** 2 * d04)], axis=1)
    lam1 = np.stack([-3.0 - phi1[:, 0] * d[:, 1, 1], 3.0 - phi1[:, 1] * d[:, 0, 1]], axis=1)
    s = np.array([1.0, -1.0])
    # m_i = (-1)^(1 - i) phi_{1-i}' / 3, from (26).
    m = np.stack([-phi1[:, 1], phi1[:, 0]], axis=1) / 3.0
    lam2 = 6.0 * (m * d[:, :, 0] - 1.0 - 2.0 * s * lam1 / 3.0)
    phi2 = 6.0 * (m * d[:, :, 2] - 2.0 * s * phi1 / 3.0 - lam1 * phi1 / 3.0)
    return phi1, lam1, phi2, lam2


@by_chunks
def g2_cubic_ctrl(q0, q1, u0, u1, phi1, lam1):
    """
    Cubic control quaternions ``(S, 4, 4)`` from (22): ``B0 = Q0 ... B3 = Q1``.

    Stored component-major (memory order ``(4, 4, S)``), as every control-point stack of
    the core: kernels then work on long rows.
    """
    ctrl = np.empty((4, 4, len(q0)))
    ctrl[:, 0], ctrl[:, 3] = q0.T, q1.T
    ctrl[:, 1] = q0.T + (lam1[:, 0] * q0.T + phi1[:, 0] * u0.T) / 3.0
    ctrl[:, 2] = q1.T - (lam1[:, 1] * q1.T + phi1[:, 1] * u1.T) / 3.0
    return ctrl.transpose(2, 1, 0)


def c1_cubic_second_derivatives(q0, q1, u0, u1):
    """
    ``r''(0)`` and ``r''(1)`` of the C1 cubic (20) through ``Q0, Q1`` with ``U0, U1``.

    Returns
    -------
    ndarray, shape (S, 2, 4)
        ``V^L_i``-type replacements of Remark 6; ``D_{0,4}(r''(0)) = -1/2`` and
        ``D_{1,4}(r''(1)) = 1/2``.

    """
    r0 = 6.0 * (q1 - q0) - 2.0 * (u1 + 2.0 * u0)
    r1 = 6.0 * (q0 - q1) + 2.0 * (u0 + 2.0 * u1)
    return np.stack([r0, r1], axis=1)
