"""
G2 cubic quaternion segments: the closed form of Theorem 5 (paper Section 6, SPEC section 3).

All functions take segment-local data (derivatives with respect to ``t in [0, 1]``) as
``(S, 4)`` stacks of ``quat_wxyz`` and work on all S segments at once.
"""

from dataclasses import dataclass

import numpy as np

# Columns of A_i that are nearly dependent make the closed form amplify rounding and noise
# (SPEC section 5). Each column's part orthogonal to the columns before it, relative to the
# column's length, measures this independently of the segment length: consistent data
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

    """

    d: np.ndarray
    degenerate: np.ndarray


def independence(columns):
    """
    Smallest relative orthogonal part of the columns of ``(S, 4, 4)`` matrices, ``(S,)``.

    Gram-Schmidt in column order: ``min_j |a_j - proj(a_j)| / |a_j|`` with ``proj`` onto the
    span of the earlier columns; 0 for a zero column, 1 for orthogonal columns.
    """
    basis = []
    worst = np.ones(columns.shape[:-2])
    for j in range(columns.shape[-1]):
        col = columns[..., :, j]
        length = np.linalg.norm(col, axis=-1)
        rest = col
        for e in basis:
            rest = rest - np.einsum('...d,...d->...', rest, e)[..., None] * e
        part = np.linalg.norm(rest, axis=-1)
        with np.errstate(divide='ignore', invalid='ignore'):
            rel = np.where(length > 0.0, part / np.where(length > 0.0, length, 1.0), 0.0)
        worst = np.minimum(worst, rel)
        basis.append(rest / np.where(part > 0.0, part, 1.0)[..., None])
    return worst


def cramer_ratios(q0, q1, u0, u1, v0, v1):
    """
    ``D_{i,j} = det A_i^(j)(U_{1-i}) / det A_i`` with ``A_i = (Q_i, Q_{1-i}, U_i, V_i)``.

    Parameters
    ----------
    q0, q1, u0, u1, v0, v1 : ndarray, shape (S, 4)
        Segment-local Hermite data.

    Returns
    -------
    CramerRatios

    """
    a = np.stack([np.stack([q0, q1, u0, v0], axis=-1),
                  np.stack([q1, q0, u1, v1], axis=-1)], axis=1)
    rhs = np.stack([u1, u0], axis=1)
    degenerate = np.any(~(independence(a) >= DEGENERATE_RATIO), axis=1)
    # Degenerate systems are solved against the identity so that one singular segment does
    # not abort the batched solve; their ratios are masked to NaN below.
    safe = np.where(degenerate[:, None, None, None], np.eye(4), a)
    d = np.linalg.solve(safe, rhs[..., None])[..., 0]
    d[degenerate] = np.nan
    return CramerRatios(d=d, degenerate=degenerate)


def solvable(ratios):
    """Theorem 5's condition ``D_{0,4} < 0 < D_{1,4}`` on non-degenerate segments, ``(S,)``."""
    return ~ratios.degenerate & (ratios.d[:, 0, 3] < 0.0) & (ratios.d[:, 1, 3] > 0.0)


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
