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
    # Offsets scaled by the window width keep the Vandermonde systems well conditioned
    # whatever the units of the knots.
    scale = knots[idx[:, -1]] - knots[idx[:, 0]]
    x = (knots[idx] - knots[:, None]) / scale[:, None]
    vander = x[:, :, None] ** np.arange(n_pts)
    coeffs = np.linalg.solve(vander, values[idx])
    first = coeffs[:, 1] / scale[:, None]
    second = 2.0 * coeffs[:, 2] / scale[:, None] ** 2 if n_pts > 2 else np.zeros_like(first)
    return first, second
