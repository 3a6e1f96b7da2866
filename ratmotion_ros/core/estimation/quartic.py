"""
Local quartic fits: the paper's estimation of the Hermite data (Section 8, Fig. 5).

The quartic polynomial through five consecutive keyframes, centred at each knot where
possible (doc/theory.md, section 7), differentiated there by Lagrange weights.
"""

from __future__ import annotations

import numpy as np

from ..kernels import inline, kernel

WINDOW = 5


def local_polynomial_derivatives(knots: np.ndarray, values: np.ndarray,
                                 starts: np.ndarray | None = None) -> np.ndarray:
    """
    First and second derivatives of the local quartic through five consecutive keyframes.

    The window is centred at each knot where possible and the first or last five keyframes
    at the ends; with fewer than five keyframes the polynomial through all of them is used.

    Parameters
    ----------
    knots : ndarray, shape (N + 1,)
        Strictly increasing knot parameters.
    values : ndarray, shape (N + 1, k)
        Samples at the knots.
    starts : ndarray of int, shape (B,), optional
        Increasing first indices of independent keyframe sequences stored one after the
        other (``starts[0] == 0``); windows never reach across them. Default: one sequence.

    Returns
    -------
    ndarray, shape (2, N + 1, k)
        ``p'(u_i)`` and ``p''(u_i)`` (by order), not normalised.

    """
    n_knots = len(knots)
    bounds = np.append(np.zeros(1, dtype=np.int64) if starts is None else starts, n_knots)
    out = np.empty((2,) + values.shape)
    _derivatives_kernel(np.ascontiguousarray(knots, dtype=float),
                        np.ascontiguousarray(values, dtype=float), bounds.astype(np.int64),
                        out[0], out[1])
    return out


@kernel
def _derivatives_kernel(knots, values, bounds, first, second):
    """``local_polynomial_derivatives`` into ``first`` and ``second``, one knot at a time."""
    scratch = np.empty((4, WINDOW))
    for b in range(bounds.shape[0] - 1):
        fit_rows(knots, values, bounds[b], bounds[b + 1], bounds[b], bounds[b + 1], scratch,
                 first, second)


@inline
def fit_rows(knots: np.ndarray, values: np.ndarray, lo: int, hi: int, a: int, b: int,
             scratch: np.ndarray, first: np.ndarray, second: np.ndarray) -> None:
    """
    ``local_polynomial_derivatives`` of knots ``a .. b - 1`` of the sequence ``lo .. hi - 1``.

    Into the same rows of ``first`` and ``second``; ``scratch``: ``(4, WINDOW)``. A knot's
    derivatives depend only on the keyframes of its window, so rows fitted in parts are
    those of the whole sequence, bit for bit.
    """
    x, w1, w2, last_x = scratch
    last_size = last_centre = -1
    size = min(WINDOW, hi - lo)
    for i in range(a, b):
        start = min(max(i - WINDOW // 2, lo), hi - size)
        # Offsets scaled by the window width keep the weights well scaled whatever the units.
        scale = knots[start + size - 1] - knots[start]
        same = size == last_size and i - start == last_centre
        for m in range(size):
            x[m] = (knots[start + m] - knots[i]) / scale
            same = same and x[m] == last_x[m]
        # Evenly spaced knots (PoseArray keyframes) repeat the window: same weights.
        if not same:
            _lagrange_derivative_weights(x, size, i - start, w1, w2)
            for m in range(size):
                last_x[m] = x[m]
            last_size, last_centre = size, i - start
        for k in range(values.shape[1]):
            d1 = d2 = 0.0
            for m in range(size):
                d1 += w1[m] * values[start + m, k]
                d2 += w2[m] * values[start + m, k]
            first[i, k] = d1 / scale
            second[i, k] = d2 / scale ** 2


@inline
def _lagrange_derivative_weights(x, n, centre, w1, w2):
    """
    Weights of ``p'(0)`` and ``p''(0)`` for the interpolating polynomial on nodes ``x[:n]``.

    Node ``centre`` is 0; the weights go into ``w1[:n]`` and ``w2[:n]``.
    """
    # For m != centre, l_m(x) = x R(x) / d_m with R the product over the other nodes, so
    # l_m'(0) = R(0) / d_m and l_m''(0) = 2 R'(0) / d_m = -2 R(0) sum(1 / x_j) / d_m.
    sum1 = sum2 = 0.0
    for m in range(n):
        if m == centre:
            continue
        denom, r0, inv = 1.0, 1.0, 0.0
        for j in range(n):
            if j != m:
                denom *= x[m] - x[j]
                if j != centre:
                    r0 *= -x[j]
                    inv += 1.0 / x[j]
        w1[m] = r0 / denom
        w2[m] = -2.0 * r0 * inv / denom
        sum1 += w1[m]
        sum2 += w2[m]
    # The weights of a derivative sum to zero, which gives the centre's own weight.
    w1[centre] = -sum1
    w2[centre] = -sum2
