"""
Derivatives at the keyframes from C2 cubic splines through them (SPEC section 10).

Every column of the keyframe values gets the C2 cubic spline in the knot parameter with
not-a-knot end conditions (the third derivative is continuous at the second and the
second-to-last knot), scipy's ``CubicSpline`` default: it needs no derivative at the ends and
reproduces cubics exactly. Two keyframes give the straight line, three the parabola through
them, as scipy does.

The slopes solve scipy's tridiagonal system. Its two not-a-knot rows are not diagonally
dominant, so each is subtracted from its neighbour first: the remaining system for the
interior slopes is strictly diagonally dominant, which makes Gaussian elimination without
pivoting (the Thomas algorithm, O(N) per column) stable, and the two end slopes follow from
the end rows.
"""

import numpy as np

from .kernels import inline, kernel


def spline_derivatives(knots, values, starts=None):
    """
    First and second derivatives at the knots of the not-a-knot C2 cubic spline.

    Parameters
    ----------
    knots : ndarray, shape (N + 1,)
        Strictly increasing knot parameters (times or indices).
    values : ndarray, shape (N + 1, k)
        Samples at the knots; every column gets its own spline.
    starts : ndarray of int, shape (B,), optional
        Increasing first indices of independent keyframe sequences stored one after the
        other (``starts[0] == 0``), each with at least two knots; every sequence gets its
        own splines. Default: one sequence.

    Returns
    -------
    first, second : ndarray, shape (N + 1, k)
        ``s'(u_i)`` and ``s''(u_i)`` of the spline ``s`` of each column.

    """
    n_knots = len(knots)
    bounds = np.append(np.zeros(1, dtype=np.int64) if starts is None else starts, n_knots)
    first = np.empty(np.shape(values))
    second = np.empty(np.shape(values))
    _spline_kernel(np.ascontiguousarray(knots, dtype=float),
                   np.ascontiguousarray(values, dtype=float), bounds.astype(np.int64),
                   first, second)
    return first, second


@kernel
def _spline_kernel(knots, values, bounds, first, second):
    """``spline_derivatives`` into ``first`` and ``second``, one sequence at a time."""
    # Modified diagonal (factor of the elimination) and right-hand sides, shared by columns.
    diag = np.empty(knots.shape[0])
    rhs = np.empty(knots.shape[0])
    for b in range(bounds.shape[0] - 1):
        lo, hi = bounds[b], bounds[b + 1]
        for k in range(values.shape[1]):
            if hi - lo == 2:
                _line(knots, values, lo, k, first, second)
            elif hi - lo == 3:
                _parabola(knots, values, lo, k, first, second)
            else:
                _not_a_knot(knots, values, lo, hi, k, diag, rhs, first)
                _curvatures(knots, values, lo, hi, k, first, second)


@inline
def _line(knots, values, lo, k, first, second):
    """Two knots: the straight line."""
    slope = (values[lo + 1, k] - values[lo, k]) / (knots[lo + 1] - knots[lo])
    first[lo, k] = first[lo + 1, k] = slope
    second[lo, k] = second[lo + 1, k] = 0.0


@inline
def _parabola(knots, values, lo, k, first, second):
    """Three knots: the parabola through them."""
    h0, h1 = knots[lo + 1] - knots[lo], knots[lo + 2] - knots[lo + 1]
    s0 = (values[lo + 1, k] - values[lo, k]) / h0
    s1 = (values[lo + 2, k] - values[lo + 1, k]) / h1
    curvature = 2.0 * (s1 - s0) / (h0 + h1)
    first[lo + 1, k] = (h1 * s0 + h0 * s1) / (h0 + h1)
    first[lo, k] = first[lo + 1, k] - curvature * h0
    first[lo + 2, k] = first[lo + 1, k] + curvature * h1
    second[lo, k] = second[lo + 1, k] = second[lo + 2, k] = curvature


@inline
def _not_a_knot(knots, values, lo, hi, k, diag, rhs, first):
    """Slopes of the not-a-knot spline (at least four knots) of column ``k`` into ``first``."""
    n = hi - lo - 1
    x, y = knots[lo:hi], values[lo:hi, k]
    m = first[lo:hi, k]
    # Row i (1 <= i <= n - 1): h_i m_{i-1} + 2 (h_{i-1} + h_i) m_i + h_{i-1} m_{i+1}
    # = 3 (h_i s_{i-1} + h_{i-1} s_i), with h_i = x_{i+1} - x_i and s_i the chord slopes.
    # Row 0: h_1 m_0 + (x_2 - x_0) m_1 = r_0; row n: (x_n - x_{n-2}) m_{n-1} + h_{n-2} m_n
    # = r_n. Subtracting row 0 from row 1 and row n from row n - 1 removes m_0 and m_n.
    h0, h1 = x[1] - x[0], x[2] - x[1]
    s0, s1 = (y[1] - y[0]) / h0, (y[2] - y[1]) / h1
    r_start = ((h0 + 2.0 * (h0 + h1)) * h1 * s0 + h0 ** 2 * s1) / (h0 + h1)
    ha, hb = x[n - 1] - x[n - 2], x[n] - x[n - 1]
    sa, sb = (y[n - 1] - y[n - 2]) / ha, (y[n] - y[n - 1]) / hb
    r_end = (hb ** 2 * sa + (2.0 * (ha + hb) + hb) * ha * sb) / (ha + hb)
    # Forward elimination over rows 1 .. n - 1 (unknowns m_1 .. m_{n-1}); the subtracted
    # end rows take the sub-diagonal of row 1 and the super-diagonal of row n - 1 to zero.
    for i in range(1, n):
        hl, hr = x[i] - x[i - 1], x[i + 1] - x[i]
        d = 2.0 * (hl + hr)
        r = 3.0 * (hr * (y[i] - y[i - 1]) / hl + hl * (y[i + 1] - y[i]) / hr)
        if i == 1:
            d -= hl + hr
            r -= r_start
        else:
            # Row i's sub-diagonal h_i against row i - 1's super-diagonal h_{i-2}.
            factor = hr / diag[i - 1]
            d -= factor * (x[i - 1] - x[i - 2])
            r -= factor * rhs[i - 1]
        if i == n - 1:
            d -= hl + hr
            r -= r_end
        diag[i] = d
        rhs[i] = r
    # Back substitution.
    m[n - 1] = rhs[n - 1] / diag[n - 1]
    for i in range(n - 2, 0, -1):
        m[i] = (rhs[i] - (x[i] - x[i - 1]) * m[i + 1]) / diag[i]
    m[0] = (r_start - (h0 + h1) * m[1]) / h1
    m[n] = (r_end - (ha + hb) * m[n - 1]) / ha


@inline
def _curvatures(knots, values, lo, hi, k, first, second):
    """Second derivatives of the cubic Hermite pieces at the knots, from the slopes."""
    for i in range(lo, hi - 1):
        h = knots[i + 1] - knots[i]
        s = (values[i + 1, k] - values[i, k]) / h
        second[i, k] = (6.0 * s - 4.0 * first[i, k] - 2.0 * first[i + 1, k]) / h
    i = hi - 2
    h = knots[i + 1] - knots[i]
    s = (values[i + 1, k] - values[i, k]) / h
    second[hi - 1, k] = (-6.0 * s + 2.0 * first[i, k] + 4.0 * first[i + 1, k]) / h
