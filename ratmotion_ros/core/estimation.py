"""Derivatives at the keyframes from local polynomial fits (paper Section 8, SPEC section 6)."""

import numpy as np
from numpy.lib.stride_tricks import sliding_window_view

WINDOW = 5
BLOCK = 4096


def local_polynomial_derivatives(knots, values, starts=None):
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
    first, second : ndarray, shape (N + 1, k)
        ``p'(u_i)`` and ``p''(u_i)``, not normalised.

    """
    n_knots = len(knots)
    step = np.diff(knots)
    uniform = len(step) > 0 and np.all(step == step[0])
    if uniform and starts is None and n_knots >= WINDOW:
        return _uniform_derivatives(step[0], values)
    index = np.arange(n_knots)
    bounds = np.append(np.zeros(1, dtype=int) if starts is None else starts, n_knots)
    seq = np.searchsorted(bounds, index, side='right') - 1
    lo, hi = bounds[seq], bounds[seq + 1]
    n_pts = np.minimum(WINDOW, hi - lo)
    first = np.empty(values.shape)
    second = np.empty(values.shape)
    # Sequences shorter than the window use smaller windows: one pass per window size.
    sizes = [WINDOW] if n_pts.min() == WINDOW else np.unique(n_pts)
    for size in sizes:
        rows = index if len(sizes) == 1 else np.flatnonzero(n_pts == size)
        start = np.clip(rows - WINDOW // 2, lo[rows], hi[rows] - size)
        centre = rows - start
        if uniform:
            # Equally spaced knots (PoseArray keyframes) have one window shape per position
            # of the knot in its window.
            pos = np.arange(size)
            patterns = _lagrange_derivative_weights((pos - pos[:, None]) / (size - 1.0), pos)
        # Blocks keep the gathered windows in cache (fresh 10 MB temporaries cost more in
        # page faults than in arithmetic).
        for a in range(0, len(rows), BLOCK):
            block = slice(a, a + BLOCK)
            idx = start[block, None] + np.arange(size)
            # Offsets scaled by the window width keep the weights well scaled whatever the
            # units.
            scale = (knots[idx[:, -1]] - knots[idx[:, 0]])[:, None]
            if uniform:
                w1, w2 = (w[centre[block]] for w in patterns)
            else:
                x = (knots[idx] - knots[rows[block], None]) / scale
                w1, w2 = _lagrange_derivative_weights(x, centre[block])
            window = values[idx]
            target = block if len(sizes) == 1 else rows[block]
            first[target] = np.einsum('im,imk->ik', w1, window) / scale
            second[target] = np.einsum('im,imk->ik', w2, window) / scale ** 2
    return first, second


def _uniform_derivatives(step, values):
    """
    Local quartic fits on one sequence of equally spaced knots (PoseArray keyframes).

    Every interior knot has the same centred window, so its derivatives are one weighted sum
    over a sliding window of the values, without gathering windows.
    """
    pos = np.arange(WINDOW)
    w1, w2 = _lagrange_derivative_weights((pos - pos[:, None]) / (WINDOW - 1.0), pos)
    scale = (WINDOW - 1) * step
    windows = sliding_window_view(values, WINDOW, axis=0)
    centre, ends = WINDOW // 2, [0, 1, WINDOW - 2, WINDOW - 1]
    out = []
    for w, power in ((w1, 1), (w2, 2)):
        d = np.empty(values.shape)
        d[centre:-centre] = np.einsum('ikm,m->ik', windows, w[centre])
        d[:centre] = w[ends[:centre]] @ values[:WINDOW]
        d[-centre:] = w[ends[centre:]] @ values[-WINDOW:]
        out.append(d / scale ** power)
    return tuple(out)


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
