"""
G2 cubic quaternion segments: the closed form of Theorem 5 (paper Section 6, SPEC section 3).

All functions take segment-local data (derivatives with respect to ``t in [0, 1]``) as
``(S, 4)`` stacks of ``quat_wxyz`` and work on all S segments at once.
"""

from dataclasses import dataclass

import numpy as np

from .gram_schmidt import copy4, ill_conditioned, normalise, remove, worse
from .kernels import dot4, inline, kernel


@dataclass
class CramerRatios:
    """
    The ratios ``D_{i,j}`` of SPEC section 3 and the conditioning of ``A_0, A_1``.

    Build-local: each ``cramer_ratios`` call makes new arrays for its caller, which may
    replace rows where the data change (``set_rows``).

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

    def take(self, index):
        """Return the ratios of the segments ``index``."""
        return CramerRatios(d=self.d[index], degenerate=self.degenerate[index],
                            normal=self.normal[index])

    def set_rows(self, seg, ratios):
        """Replace the rows ``seg`` by those of ``ratios`` (of these segments only)."""
        self.d[seg] = ratios.d
        self.degenerate[seg] = ratios.degenerate
        self.normal[seg] = ratios.normal


@inline
def _project(x, e0, e1, out, coords, length, c):
    """Copy ``x`` into ``out`` off the plane of ``e0, e1``; its coordinates, its length."""
    length[c] = np.sqrt(dot4(x, x))
    copy4(out, x)
    coords[0] = remove(out, e0)
    coords[1] = remove(out, e1)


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
    n_seg = len(q0)
    d = np.empty((n_seg, 2, 4))
    degenerate = np.empty(n_seg, dtype=bool)
    normal = np.empty((n_seg, 2, 4))
    _cramer_kernel(q0, q1, u0, u1, v0, v1, d, degenerate, normal)
    return CramerRatios(d=d, degenerate=degenerate, normal=normal)


@kernel
def _cramer_kernel(q0, q1, u0, u1, v0, v1, d, degenerate, normal):
    """``cramer_ratios`` into ``d, degenerate, normal``, one segment at a time."""
    # cols: U0, U1, V0, V1 with their in-plane coordinates and lengths.
    cols = np.empty((4, 4))
    plane = np.empty((4, 2))
    length = np.empty(4)
    e0, e1, f0, f1, b = np.empty((5, 4))
    for s in range(q0.shape[0]):
        copy4(e0, q0[s])
        r00 = normalise(e0)
        copy4(e1, q1[s])
        r01 = remove(e1, e0)
        r11 = normalise(e1)
        worst = worse(np.inf, r11, np.sqrt(dot4(q1[s], q1[s])))
        # Inputs may differ in memory layout, so each column is copied by its own call.
        _project(u0[s], e0, e1, cols[0], plane[0], length, 0)
        _project(u1[s], e0, e1, cols[1], plane[1], length, 1)
        _project(v0[s], e0, e1, cols[2], plane[2], length, 2)
        _project(v1[s], e0, e1, cols[3], plane[3], length, 3)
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
            d[s, i, 0], d[s, i, 1] = (x_q0, x_q1) if i == 0 else (x_q1, x_q0)
            d[s, i, 2], d[s, i, 3] = x3, x4
            copy4(normal[s, i], f1)
            worst = worse(worse(worst, r22, length[cu]), r33, length[cv])
        degenerate[s] = ill_conditioned(worst)
        if degenerate[s]:
            d[s] = np.nan


@dataclass(frozen=True)
class G2Parameters:
    """
    Reparameterization and scaling derivatives of G2 cubics at both ends.

    Attributes
    ----------
    phi1, lam1, phi2, lam2 : ndarray, shape (S, 2)
        ``phi_i'``, ``lambda_i'``, ``phi_i''``, ``lambda_i''`` at ``t = i``.

    """

    phi1: np.ndarray
    lam1: np.ndarray
    phi2: np.ndarray
    lam2: np.ndarray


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
    G2Parameters

    """
    out = np.empty((4, len(d), 2))
    _parameters_kernel(d, out)
    return G2Parameters(phi1=out[0], lam1=out[1], phi2=out[2], lam2=out[3])


@kernel
def _parameters_kernel(d, out):
    """``g2_parameters`` into ``out (4, S, 2)``: ``phi', lambda', phi'', lambda''``."""
    phi1, lam1, phi2, lam2 = out
    for s in range(d.shape[0]):
        d04, d14 = d[s, 0, 3], d[s, 1, 3]
        phi1[s, 0] = 2.0 * np.cbrt(d04 ** 2 * d14)
        phi1[s, 1] = -2.0 * np.cbrt(d14 ** 2 * d04)
        lam1[s, 0] = -3.0 - phi1[s, 0] * d[s, 1, 1]
        lam1[s, 1] = 3.0 - phi1[s, 1] * d[s, 0, 1]
        for i in range(2):
            sign = 1.0 - 2.0 * i
            # m_i = (-1)^(1 - i) phi_{1-i}' / 3, from (26).
            m = (phi1[s, 0] if i else -phi1[s, 1]) / 3.0
            lam2[s, i] = 6.0 * (m * d[s, i, 0] - 1.0 - 2.0 * sign * lam1[s, i] / 3.0)
            phi2[s, i] = 6.0 * (m * d[s, i, 2] - 2.0 * sign * phi1[s, i] / 3.0
                                - lam1[s, i] * phi1[s, i] / 3.0)


def g2_cubic_ctrl(q0, q1, u0, u1, phi1, lam1):
    """
    Cubic control quaternions ``(S, 4, 4)`` from (22): ``B0 = Q0 ... B3 = Q1``.

    Stored component-major (memory order ``(4, 4, S)``), as every control-point stack of
    the core: evaluation then works on long rows.
    """
    ctrl = np.empty((4, 4, len(q0)))
    _cubic_kernel(q0, q1, u0, u1, phi1, lam1, ctrl)
    return ctrl.transpose(2, 1, 0)


@kernel
def _cubic_kernel(q0, q1, u0, u1, phi1, lam1, ctrl):
    """``g2_cubic_ctrl`` into the planes ``ctrl (4, 4, S)``."""
    for s in range(q0.shape[0]):
        for k in range(4):
            ctrl[k, 0, s] = q0[s, k]
            ctrl[k, 1, s] = q0[s, k] + (lam1[s, 0] * q0[s, k] + phi1[s, 0] * u0[s, k]) / 3.0
            ctrl[k, 2, s] = q1[s, k] - (lam1[s, 1] * q1[s, k] + phi1[s, 1] * u1[s, k]) / 3.0
            ctrl[k, 3, s] = q1[s, k]
