"""
The estimation stage: derivatives not given, from the keyframes.

``'quartic'``: local quartic fits through five keyframes (the paper's method, Section 8).
``'spline'``: the not-a-knot C2 cubic spline through the positions and the C2 angular-rate
rotation spline through the rotations (``spline``). Both: doc/theory.md, section 7.
``'auto'`` chooses between the two per motion from a G2 solve (``choice``).
Knots bounding a pause get zero derivatives, and the splines end there with zero slope or
rate (``pauses``).
"""

import numpy as np

from .pauses import moving_runs, without_overshoot
from .spline import rotation_spline_derivatives, spline_derivatives
from ..hermite_data import GivenDerivatives
from ..kernels import inline, kernel
from ..knot_data import KnotData

WINDOW = 5
_NOTHING_GIVEN = GivenDerivatives()


def estimate_knot_data(keyframes, given=_NOTHING_GIVEN, estimation='quartic'):
    """
    Complete the Hermite data of validated keyframes.

    Knots bounding a pause (``keyframes.pause``) are at rest: their estimated derivatives
    are zero, and the other knots' are estimated on the moving runs between the pauses as
    on separate motions (``pauses``).

    Parameters
    ----------
    keyframes : Keyframes
        One or more motions stored one after the other; no fit reaches across two.
    given : GivenDerivatives
        Derivatives the caller supplied; the others are estimated.
    estimation : str
        ``'quartic'`` or ``'spline'``.

    Returns
    -------
    KnotData

    """
    positions = given.t is None or given.f is None
    rotations = given.u is None or given.v is None
    if not keyframes.pause.any():
        estimated = _estimated(keyframes.knots, keyframes.positions, keyframes.q,
                               keyframes.starts, None, estimation, positions, rotations)
    else:
        runs = moving_runs(keyframes)
        index = runs.index
        in_runs = _estimated(keyframes.knots[index], keyframes.positions[index],
                             keyframes.q[index], runs.starts, runs.clamped, estimation,
                             positions, rotations)
        t, f, u, v = (None if x is None else _at_rest_elsewhere(x, index, runs.rest)
                      for x in in_runs)
        for values, first, second in ((keyframes.positions, t, f), (keyframes.q, u, v)):
            if first is not None:
                without_overshoot(keyframes.knots, values, first, second, runs.rest,
                                  keyframes.active)
        estimated = t, f, u, v
    given = given.t, given.f, given.u, given.v
    t, f, u, v = (e if g is None else g for e, g in zip(estimated, given))
    return KnotData(knots=keyframes.knots, c=keyframes.positions, t=t, f=f, q=keyframes.q,
                    u=u, v=v, active=keyframes.active)


def _estimated(knots, positions, q, starts, clamped, estimation, with_positions,
               with_rotations):
    """
    Estimated ``(t, f, u, v)`` of keyframes stored as ``starts`` says; None where not asked.

    There may be no sequence at all (motions that pause throughout). The spline ends marked
    in ``clamped`` ``(B, 2)`` (or None) are at rest: zero slope or rate.
    """
    t = f = u = v = None
    if not len(knots):
        return (np.zeros((0, 3)),) * 2 + (np.zeros((0, 4)),) * 2
    if estimation == 'spline':
        # Rotations first: the rate spline's scratch is the largest of the fits, and it is
        # gone before the positions' derivatives are made.
        if with_rotations:
            u, v = rotation_spline_derivatives(knots, q, starts, clamped=clamped)
        if with_positions:
            t, f = spline_derivatives(knots, positions, starts, clamped)
    else:
        # One fit each, as the splines: contiguous derivatives, which the kernels that read
        # them take as they are (columns of one fit would be copied at every call).
        if with_positions:
            t, f = local_polynomial_derivatives(knots, positions, starts)
        if with_rotations:
            u, v = local_polynomial_derivatives(knots, q, starts)
    return t, f, u, v


def _at_rest_elsewhere(values, index, rest):
    """``values (K, d)`` of the knots ``index``, zero at the knots ``rest (M,)`` and the others."""
    out = np.zeros((len(rest), values.shape[1]))
    out[index] = values
    out[rest] = 0.0
    return out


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
def fit_rows(knots, values, lo, hi, a, b, scratch, first, second):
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
