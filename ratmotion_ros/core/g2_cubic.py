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


def gram_schmidt(cols, rhs=None):
    """
    Orthonormalise columns given component-major, ``cols[j]`` of shape ``(4, M)``.

    Modified Gram-Schmidt; a right-hand side is swept along with the columns (Björck's
    augmented form), which keeps ``R x = y`` accurate when columns are nearly parallel.

    Parameters
    ----------
    cols : list of ndarray, shape (4, M)
        The columns, in order.
    rhs : ndarray, shape (4, M), optional
        Right-hand side to transform.

    Returns
    -------
    basis : list of ndarray, shape (4, M)
        Orthonormal directions (NaN where a column depends on the earlier ones).
    r : dict
        ``r[i, j]``, ``(M,)``, the upper triangular factor of ``A = basis @ R``.
    independence : ndarray, shape (M,)
        ``min_j r[j, j] / |a_j|``; 0 for a zero column, 1 for orthogonal columns.
    y : list of ndarray, shape (M,)
        ``Q^T rhs`` (only if ``rhs`` is given).

    """
    basis, r = [], {}
    worst = np.ones(cols[0].shape[1])
    with np.errstate(divide='ignore', invalid='ignore'):
        for j, col in enumerate(cols):
            rest = col
            for i, e in enumerate(basis):
                r[i, j] = np.einsum('ds,ds->s', e, rest)
                rest = rest - r[i, j] * e
            r[j, j] = np.sqrt(np.einsum('ds,ds->s', rest, rest))
            length = np.sqrt(np.einsum('ds,ds->s', col, col))
            worst = np.minimum(worst, np.where(length > 0.0, r[j, j] / length, 0.0))
            basis.append(rest / r[j, j])
        if rhs is None:
            return basis, r, worst
        y = []
        for e in basis:
            y.append(np.einsum('ds,ds->s', e, rhs))
            rhs = rhs - y[-1] * e
    return basis, r, worst, y


def independence(columns):
    """Measure how independent the columns of ``(S, 4, 4)`` matrices are (``gram_schmidt``)."""
    return gram_schmidt([columns[..., j].T for j in range(columns.shape[-1])])[2]


@by_chunks
def cramer_ratios(q0, q1, u0, u1, v0, v1):
    """
    Solve ``A_i x = U_{1-i}`` with ``A_i = (Q_i, Q_{1-i}, U_i, V_i)``, so ``x = D_{i,:}``.

    One Gram-Schmidt pass over the columns gives the conditioning, the hyperplane normal and,
    by back-substitution, Cramer's ratios.

    Parameters
    ----------
    q0, q1, u0, u1, v0, v1 : ndarray, shape (S, 4)
        Segment-local Hermite data.

    Returns
    -------
    CramerRatios

    """
    # Component-major (4, 2S): end 0 in the first S columns, end 1 in the last S.
    cols = [np.concatenate([a, b]).T for a, b in ((q0, q1), (q1, q0), (u0, u1), (v0, v1))]
    rhs = np.concatenate([u1, u0]).T
    basis, r, worst, y = gram_schmidt(cols, rhs)
    x = [None] * 4
    with np.errstate(divide='ignore', invalid='ignore'):
        for j in (3, 2, 1, 0):
            x[j] = (y[j] - sum(r[j, k] * x[k] for k in range(j + 1, 4))) / r[j, j]
    n_seg = len(q0)
    degenerate = np.any(~(worst >= DEGENERATE_RATIO).reshape(2, n_seg), axis=0)
    d = np.stack(x, axis=-1).reshape(2, n_seg, 4).transpose(1, 0, 2)
    d[degenerate] = np.nan
    normal = basis[3].T.reshape(2, n_seg, 4).transpose(1, 0, 2)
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
    """Cubic control quaternions ``(S, 4, 4)`` from (22): ``B0 = Q0 ... B3 = Q1``."""
    b1 = q0 + (lam1[:, :1] * q0 + phi1[:, :1] * u0) / 3.0
    b2 = q1 - (lam1[:, 1:] * q1 + phi1[:, 1:] * u1) / 3.0
    return np.stack([q0, b1, b2, q1], axis=1)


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
