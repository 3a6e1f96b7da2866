"""Derivatives at the keyframes from local polynomial fits (paper Section 8, SPEC section 6)."""

import numpy as np

WINDOW = 5


def local_polynomial_derivatives(knots, values):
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

    Returns
    -------
    first, second : ndarray, shape (N + 1, k)
        ``p'(u_i)`` and ``p''(u_i)``, not normalised.

    """
    n_pts = min(WINDOW, len(knots))
    start = np.clip(np.arange(len(knots)) - WINDOW // 2, 0, len(knots) - n_pts)
    idx = start[:, None] + np.arange(n_pts)
    # Offsets scaled by the window width keep the weights well scaled whatever the units.
    scale = knots[idx[:, -1]] - knots[idx[:, 0]]
    x = (knots[idx] - knots[:, None]) / scale[:, None]
    w1, w2 = _lagrange_derivative_weights(x, np.arange(len(knots)) - start)
    window = values[idx]
    first = np.einsum('im,imk->ik', w1, window) / scale[:, None]
    second = np.einsum('im,imk->ik', w2, window) / scale[:, None] ** 2
    return first, second


def _lagrange_derivative_weights(x, centre):
    """
    Weights of ``p'(0)`` and ``p''(0)`` for the interpolating polynomial on nodes ``x``.

    Parameters
    ----------
    x : ndarray, shape (M, n)
        Distinct nodes of each row; node ``centre[i]`` of row ``i`` is 0.
    centre : ndarray of int, shape (M,)
        Position of the zero node in each row.

    Returns
    -------
    w1, w2 : ndarray, shape (M, n)

    """
    n = x.shape[1]
    is_c = np.arange(n) == centre[:, None]
    # For m != centre, l_m(x) = x R(x) / d_m with R the product over the other nodes, so
    # l_m'(0) = R(0) / d_m and l_m''(0) = 2 R'(0) / d_m = -2 R(0) sum(1 / x_j) / d_m.
    neg = np.where(is_c, 1.0, -x)
    inv = np.where(is_c, 0.0, 1.0 / np.where(is_c, 1.0, x))
    w1 = np.empty_like(x)
    w2 = np.empty_like(x)
    for m in range(n):
        others = [j for j in range(n) if j != m]
        denom = np.prod(x[:, [m]] - x[:, others], axis=1)
        r0 = np.prod(neg[:, others], axis=1)
        w1[:, m] = r0 / denom
        w2[:, m] = -2.0 * r0 * inv[:, others].sum(axis=1) / denom
    # The weights of a derivative sum to zero, which gives the centre's own weight.
    w1[is_c] = 0.0
    w2[is_c] = 0.0
    w1[is_c] = -w1.sum(axis=1)
    w2[is_c] = -w2.sum(axis=1)
    return w1, w2
