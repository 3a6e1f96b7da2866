"""
Derivatives at the keyframes from C2 splines through them (doc/theory.md, section 7).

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

Rotations can also take their data from the C2 angular-rate spline (scipy's
``RotationSpline``), a cubic in the rotation vector of each step: it follows large steps
between keyframes better than a cubic through the quaternion components. Its rate-squared
term is solved by fixed-point iteration, which diverges where a gap is short against its
neighbours and the rotation turns over it; a sequence whose iteration does not converge
takes the component spline instead (finite wherever the knots are strictly increasing).
"""

from __future__ import annotations

import numpy as np

from ..kernels import inline, kernel

# Fixed-point iterations on the nonlinear (rate-squared) term of the angular-rate spline and
# their relative tolerance (scipy's RotationSpline stops after 10 at 1e-9).
RATE_ITERATIONS = 50
RATE_TOLERANCE = 1e-13
# Below this rotation angle (rad) the Jacobian coefficients are summed from their series,
# whose closed forms cancel there; five terms leave ~1e-12 relative at 0.5.
SERIES_ANGLE = 0.5


def spline_derivatives(knots: np.ndarray, values: np.ndarray, starts: np.ndarray | None = None,
                       clamped: np.ndarray | None = None) -> tuple[np.ndarray, np.ndarray]:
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
    clamped : ndarray of bool, shape (B, 2), optional
        Sequences of at least four knots whose first / last knot has the end condition
        ``s' = 0`` instead (at rest: ``pauses``). Default none.

    Returns
    -------
    first, second : ndarray, shape (N + 1, k)
        ``s'(u_i)`` and ``s''(u_i)`` of the spline ``s`` of each column.

    """
    n_knots = len(knots)
    bounds = np.append(np.zeros(1, dtype=np.int64) if starts is None else starts, n_knots)
    first = np.empty(np.shape(values))
    second = np.empty(np.shape(values))
    clamped = np.zeros((len(bounds) - 1, 2), dtype=bool) if clamped is None else clamped
    _spline_kernel(np.ascontiguousarray(knots, dtype=float),
                   np.ascontiguousarray(values, dtype=float), bounds.astype(np.int64),
                   np.ascontiguousarray(clamped, dtype=np.bool_), first, second)
    return first, second


@kernel
def _spline_kernel(knots, values, bounds, clamped, first, second):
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
                _not_a_knot(knots, values, lo, hi, k, diag, rhs, first, clamped[b, 0],
                            clamped[b, 1])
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
def _not_a_knot(knots, values, lo, hi, k, diag, rhs, first, clamp_start, clamp_end):
    """
    Slopes of the not-a-knot spline (at least four knots) of column ``k`` into ``first``.

    A clamped end has the slope 0 instead: its row is ``m = 0``, which leaves the next row
    as it is.
    """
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
            if not clamp_start:
                d -= hl + hr
                r -= r_start
        else:
            # Row i's sub-diagonal h_i against row i - 1's super-diagonal h_{i-2}.
            factor = hr / diag[i - 1]
            d -= factor * (x[i - 1] - x[i - 2])
            r -= factor * rhs[i - 1]
        if i == n - 1 and not clamp_end:
            d -= hl + hr
            r -= r_end
        diag[i] = d
        rhs[i] = r
    # Back substitution.
    m[n - 1] = rhs[n - 1] / diag[n - 1]
    for i in range(n - 2, 0, -1):
        m[i] = (rhs[i] - (x[i] - x[i - 1]) * m[i + 1]) / diag[i]
    m[0] = 0.0 if clamp_start else (r_start - (h0 + h1) * m[1]) / h1
    m[n] = 0.0 if clamp_end else (r_end - (ha + hb) * m[n - 1]) / ha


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


def rotation_spline_derivatives(knots: np.ndarray, quat_wxyz: np.ndarray,
                                starts: np.ndarray | None = None,
                                end_rates: np.ndarray | None = None,
                                clamped: np.ndarray | None = None
                                ) -> tuple[np.ndarray, np.ndarray]:
    """
    First and second derivatives at the knots of the unit quaternion curve of a rotation spline.

    The rotation spline is the C2 angular-rate spline of scipy's ``RotationSpline``: on each
    segment ``R(u) = R_i exp(theta(u))`` with ``theta`` the cubic from 0 to
    ``log(R_i^T R_{i+1})``, the body-frame angular rate and acceleration continuous at every
    knot. The end rates are scipy's too: the constant rates of the end segments, which keep
    the spline robust on noisy keyframes at the price of an O(h) rate error at the ends.
    Two keyframes give the constant rate. A sequence whose rate iteration does not converge
    gets the not-a-knot spline of the quaternion components (``spline_derivatives``).

    Parameters
    ----------
    knots : ndarray, shape (N + 1,)
        Strictly increasing knot parameters.
    quat_wxyz : ndarray, shape (N + 1, 4)
        Unit quaternions, neighbours on one hemisphere.
    starts : ndarray of int, shape (B,), optional
        As for ``spline_derivatives``.
    end_rates : ndarray, shape (B, 2, 3), optional
        Body-frame angular rates at the first and last knot of each sequence, where better
        ones are known; default the chord rates.
    clamped : ndarray of bool, shape (B, 2), optional
        Ends at rest: their rate is zero (and so is the slope of the component spline of a
        sequence whose iteration does not converge, as ``spline_derivatives``).

    Returns
    -------
    first, second : ndarray, shape (N + 1, 4)
        ``q'`` and ``q''`` of the unit curve, ``quat_wxyz``.

    """
    knots = np.ascontiguousarray(knots, dtype=float)
    quat = np.ascontiguousarray(quat_wxyz, dtype=float)
    n_knots = len(knots)
    bounds = np.append(np.zeros(1, dtype=np.int64) if starts is None else starts, n_knots)
    at_rest = (np.zeros((len(bounds) - 1, 2), dtype=np.bool_) if clamped is None
               else np.ascontiguousarray(clamped, dtype=np.bool_))
    # Without given end rates the kernel writes the chord rates into the ends not at rest.
    chord = end_rates is None
    ends = (np.zeros((len(bounds) - 1, 2, 3)) if chord
            else np.where(at_rest[:, :, None], 0.0, np.asarray(end_rates, dtype=float)))
    rates = np.empty((n_knots, 3))
    accelerations = np.empty((n_knots, 3))
    converged = np.empty(len(bounds) - 1, dtype=np.bool_)
    _rate_spline_kernel(knots, quat, bounds.astype(np.int64), chord, at_rest, ends, rates,
                        accelerations, converged)
    first, second = np.empty((n_knots, 4)), np.empty((n_knots, 4))
    _unit_curve_kernel(quat, rates, accelerations, first, second)
    if not converged.all():
        diverged = np.repeat(~converged, np.diff(bounds))[:, None]
        component_first, component_second = spline_derivatives(knots, quat, bounds[:-1],
                                                               clamped)
        first = np.where(diverged, component_first, first)
        second = np.where(diverged, component_second, second)
    return first, second


@kernel
def _unit_curve_kernel(quat, rates, accelerations, first, second):
    """``q' = q (0, w) / 2`` and ``q'' = q (0, a) / 2 - |w|^2 q / 4`` for body rates ``w``."""
    product = np.empty(4)
    for i in range(quat.shape[0]):
        _times_pure(quat[i], rates[i], product)
        for k in range(4):
            first[i, k] = 0.5 * product[k]
        square = (rates[i, 0] * rates[i, 0] + rates[i, 1] * rates[i, 1]
                  + rates[i, 2] * rates[i, 2])
        _times_pure(quat[i], accelerations[i], product)
        for k in range(4):
            second[i, k] = 0.5 * product[k] - 0.25 * square * quat[i, k]


@inline
def _times_pure(q, v, out):
    """Product ``q (0, v)`` of a ``quat_wxyz`` and a vector into ``out``."""
    out[0] = -(q[1] * v[0] + q[2] * v[1] + q[3] * v[2])
    out[1] = q[0] * v[0] + (q[2] * v[2] - q[3] * v[1])
    out[2] = q[0] * v[1] + (q[3] * v[0] - q[1] * v[2])
    out[3] = q[0] * v[2] + (q[1] * v[1] - q[2] * v[0])


@kernel
def _rate_spline_kernel(knots, quat, bounds, chord, at_rest, ends, rates, accelerations,
                        converged):
    """
    Body rates and accelerations of the rate spline into ``rates``, ``accelerations``.

    ``ends (B, 2, 3)``: the end rates of every sequence; with ``chord``, the kernel writes
    them first at the ends not ``at_rest (B, 2)``: the constant rates of the end segments.
    ``converged[b]``: whether sequence ``b``'s rate iteration met ``RATE_TOLERANCE``.
    """
    n_all = knots.shape[0]
    delta = np.empty((n_all, 3))
    # Per step: b, a'/x, b'/x, a, c, |d|^2 (``_jacobians``): the Jacobians as products.
    coefficients = np.empty((n_all, 6))
    # Factored rows of the block-tridiagonal system: its pivots are multiples of the identity
    # (``_factor_rows``), kept as their inverses.
    pivot_inv = np.empty(n_all)
    two_h = np.empty(n_all)
    fixed = np.empty((n_all, 3))
    # The sweeps' right-hand sides, in the rows the accelerations are written to after them.
    rhs = accelerations
    # theta' at the end of each step, J(d_s)^-1 w_{s+1}: the nonlinear terms need them.
    slopes = np.empty((n_all, 3))
    tmp, work, second = np.empty((3, 3))
    steps, rows = (delta, coefficients), (pivot_inv, two_h, fixed)
    for b in range(bounds.shape[0] - 1):
        lo, hi = bounds[b], bounds[b + 1]
        for s in range(lo, hi - 1):
            _log_of_step(quat[s], quat[s + 1], delta[s])
            _jacobians(delta[s], coefficients[s])
        if chord:
            for k in range(3):
                if not at_rest[b, 0]:
                    ends[b, 0, k] = delta[lo, k] / (knots[lo + 1] - knots[lo])
                if not at_rest[b, 1]:
                    ends[b, 1, k] = delta[hi - 2, k] / (knots[hi - 1] - knots[hi - 2])
        converged[b] = True
        if hi - lo == 2:
            h = knots[lo + 1] - knots[lo]
            for k in range(3):
                rates[lo, k] = rates[lo + 1, k] = delta[lo, k] / h
                accelerations[lo, k] = accelerations[lo + 1, k] = 0.0
            continue
        for k in range(3):
            rates[lo, k] = ends[b, 0, k]
            rates[hi - 1, k] = ends[b, 1, k]
            for i in range(lo + 1, hi - 1):
                rates[i, k] = 0.0
        _factor_rows(knots, lo, hi, steps, rows, rates, slopes, tmp)
        converged[b] = False
        for _ in range(RATE_ITERATIONS):
            if _rate_sweep(lo, hi, steps, rows, rates, rhs, slopes, (tmp, work)):
                converged[b] = True
                break
        for s in range(lo, hi - 1):
            h = knots[s + 1] - knots[s]
            for k in range(3):
                accelerations[s, k] = (6.0 * delta[s, k] / h ** 2 - 4.0 * rates[s, k] / h
                                       - 2.0 * slopes[s, k] / h)
        # The last knot from the end of the last segment: J theta''(h) + nonlinear term.
        s = hi - 2
        h = knots[s + 1] - knots[s]
        for k in range(3):
            second[k] = (-6.0 * delta[s, k] / h ** 2 + 2.0 * rates[s, k] / h
                         + 4.0 * slopes[s, k] / h)
        _nonlinear_term(delta[s], coefficients[s], slopes[s], work)
        _jacobian_times(delta[s], coefficients[s], second, tmp)
        for k in range(3):
            accelerations[hi - 1, k] = tmp[k] + work[k]
        if not converged[b]:
            # Replaced by the component spline; zeros keep the unit-curve products finite.
            for i in range(lo, hi):
                for k in range(3):
                    rates[i, k] = accelerations[i, k] = 0.0


@inline
def _factor_rows(knots, lo, hi, steps, rows, rates, slopes, tmp):
    """
    Block elimination of the interior rows ``lo + 1 .. hi - 2``: what no sweep changes.

    ``steps``: every step's ``delta`` and Jacobian ``coefficients``; ``rows``: the factored
    rows ``pivot_inv, two_h, fixed``, written here.

    Row of knot ``i``: ``2 J_{i-1} w_{i-1} / h_{i-1} + 4 (1 / h_{i-1} + 1 / h_i) w_i
    + 2 J_i^{-1} w_{i+1} / h_i = 6 (d_{i-1} / h_{i-1}^2 + d_i / h_i^2) - n_{i-1}``: the
    acceleration continuity at knot ``i``, with ``n`` the nonlinear term at the end of segment
    ``i - 1``. Row ``i - 1``'s super-diagonal block ``2 J_{i-1}^{-1} / h_{i-1}`` is the inverse
    of row ``i``'s sub-diagonal block up to the factor ``4 / h_{i-1}^2``, so a pivot ``p I``
    gives the next pivot ``(4 (1 / h_{i-1} + 1 / h_i) - 4 / (h_{i-1}^2 p)) I``: the
    elimination is the scalar one of the cubic spline through the rotation vectors, with
    pivots above ``4 / h_i``, and its elimination factors are ``2 J_{i-1} / (h_{i-1} p)``.

    Into ``pivot_inv[i]``: ``1 / p``; ``two_h[s]``: ``2 / h_s`` of the segments;
    ``fixed[i]``: the right-hand side without the nonlinear term, with the given end rates
    ``rates[lo]``, ``rates[hi - 1]`` moved to it; ``slopes[s]``: ``J(d_s)^-1 w_{s+1}`` of
    the rates before the first sweep (zero but at the last knot).
    """
    delta, coefficients = steps
    pivot_inv, two_h, fixed = rows
    for s in range(lo, hi - 1):
        two_h[s] = 2.0 / (knots[s + 1] - knots[s])
    for i in range(lo + 1, hi - 1):
        hl, hr = knots[i] - knots[i - 1], knots[i + 1] - knots[i]
        pivot = 4.0 * (1.0 / hl + 1.0 / hr)
        if i > lo + 1:
            pivot -= two_h[i - 1] * two_h[i - 1] * pivot_inv[i - 1]
        pivot_inv[i] = 1.0 / pivot
        for k in range(3):
            fixed[i, k] = 6.0 * (delta[i - 1, k] / hl ** 2 + delta[i, k] / hr ** 2)
    for s in range(lo, hi - 2):
        for k in range(3):
            slopes[s, k] = 0.0
    _inverse_times(delta[hi - 2], coefficients[hi - 2], rates[hi - 1], slopes[hi - 2])
    for k in range(3):
        fixed[hi - 2, k] -= two_h[hi - 2] * slopes[hi - 2, k]
    _jacobian_times(delta[lo], coefficients[lo], rates[lo], tmp)
    for k in range(3):
        fixed[lo + 1, k] -= two_h[lo] * tmp[k]


@inline
def _rate_sweep(lo, hi, steps, rows, rates, rhs, slopes, scratch):
    """
    Solve the factored rows once with the nonlinear terms of ``rates``, ``slopes`` to match.

    ``steps``, ``rows``: as ``_factor_rows`` takes and leaves them; ``scratch``: two
    3-vectors. Return whether no rate changed by more than ``RATE_TOLERANCE`` relative (False
    for NaN).
    """
    delta, coefficients = steps
    pivot_inv, two_h, fixed = rows
    tmp, work = scratch
    for i in range(lo + 1, hi - 1):
        _nonlinear_term(delta[i - 1], coefficients[i - 1], slopes[i - 1], work)
        for k in range(3):
            rhs[i, k] = fixed[i, k] - work[k]
        if i > lo + 1:
            # The elimination factor 2 J_{i-1} / (h_{i-1} p_{i-1}) on the previous row.
            _jacobian_times(delta[i - 1], coefficients[i - 1], rhs[i - 1], tmp)
            factor = two_h[i - 1] * pivot_inv[i - 1]
            for k in range(3):
                rhs[i, k] -= factor * tmp[k]
    small = True
    for i in range(hi - 2, lo, -1):
        for k in range(3):
            work[k] = rhs[i, k]
        if i < hi - 2:
            _inverse_times(delta[i], coefficients[i], rates[i + 1], slopes[i])
            for k in range(3):
                work[k] -= two_h[i] * slopes[i, k]
        for k in range(3):
            value = pivot_inv[i] * work[k]
            # Written so that NaN counts as a change.
            if not abs(value - rates[i, k]) <= RATE_TOLERANCE * (1.0 + abs(value)):
                small = False
            rates[i, k] = value
    _inverse_times(delta[lo], coefficients[lo], rates[lo + 1], slopes[lo])
    return small


@inline
def _log_of_step(q0, q1, out):
    """Rotation vector of ``conj(q0) q1`` (body frame of ``q0``) into ``out``."""
    w = q0[0] * q1[0] + q0[1] * q1[1] + q0[2] * q1[2] + q0[3] * q1[3]
    x = q0[0] * q1[1] - q1[0] * q0[1] - (q0[2] * q1[3] - q0[3] * q1[2])
    y = q0[0] * q1[2] - q1[0] * q0[2] - (q0[3] * q1[1] - q0[1] * q1[3])
    z = q0[0] * q1[3] - q1[0] * q0[3] - (q0[1] * q1[2] - q0[2] * q1[1])
    s = np.sqrt(x * x + y * y + z * z)
    # angle / sin(angle / 2), with the limit 2 at zero.
    scale = 2.0 * np.arctan2(s, w) / s if s > 0.0 else 2.0 / w
    out[0], out[1], out[2] = scale * x, scale * y, scale * z


@inline
def _coefficients(x):
    """
    Return ``a, b, c, a'/x, b'/x`` at angle ``x``.

    ``J = I - a [d] + b [d]^2`` and ``J^-1 = I + [d] / 2 + c [d]^2`` with ``[d]`` the cross
    product matrix of ``d``, ``|d| = x``.
    """
    if x < SERIES_ANGLE:
        x2 = x * x
        a = 1 / 2 - x2 * (1 / 24 - x2 * (1 / 720 - x2 * (1 / 40320 - x2 / 3628800)))
        b = 1 / 6 - x2 * (1 / 120 - x2 * (1 / 5040 - x2 * (1 / 362880 - x2 / 39916800)))
        c = 1 / 12 + x2 * (1 / 720 + x2 * (1 / 30240 + x2 * (1 / 1209600 + x2 / 47900160)))
        da = -2 / 24 + x2 * (4 / 720 - x2 * (6 / 40320
                                             - x2 * (8 / 3628800 - x2 * 10 / 479001600)))
        db = -2 / 120 + x2 * (4 / 5040 - x2 * (6 / 362880
                                               - x2 * (8 / 39916800 - x2 * 10 / 6227020800)))
        return a, b, c, da, db
    sin, cos = np.sin(x), np.cos(x)
    a = (1.0 - cos) / x ** 2
    b = (x - sin) / x ** 3
    c = 1.0 / x ** 2 - 1.0 / (2.0 * x * np.tan(x / 2.0))
    da = sin / x ** 3 - 2.0 * (1.0 - cos) / x ** 4
    db = (1.0 - cos) / x ** 4 - 3.0 * (x - sin) / x ** 5
    return a, b, c, da, db


@inline
def _jacobians(d, coefficients):
    """
    Coefficients of the right Jacobian ``J(d)`` of ``exp`` (body rate = ``J theta'``).

    Into ``coefficients (6,)``: ``b, a'/x, b'/x`` for ``_nonlinear_term``, then ``a, c,
    |d|^2`` for ``_jacobian_times`` and ``_inverse_times``.
    """
    norm2 = d[0] ** 2 + d[1] ** 2 + d[2] ** 2
    a, b, c, da, db = _coefficients(np.sqrt(norm2))
    coefficients[0], coefficients[1], coefficients[2] = b, da, db
    coefficients[3], coefficients[4], coefficients[5] = a, c, norm2


@inline
def _jacobian_times(d, coefficients, v, out):
    """``out = J(d) v = v - a [d] v + b [d]^2 v``, with ``[d]^2 v = d (d . v) - |d|^2 v``."""
    _polynomial_times(d, v, -coefficients[3], coefficients[0], coefficients[5], out)


@inline
def _inverse_times(d, coefficients, v, out):
    """``out = J(d)^-1 v = v + [d] v / 2 + c [d]^2 v``."""
    _polynomial_times(d, v, 0.5, coefficients[4], coefficients[5], out)


@inline
def _polynomial_times(d, v, first, second, norm2, out):
    """``out = (I + first [d] + second [d]^2) v`` for the cross product matrix ``[d]``."""
    dv = d[0] * v[0] + d[1] * v[1] + d[2] * v[2]
    keep = 1.0 - second * norm2
    c0, c1, c2 = d[1] * v[2] - d[2] * v[1], d[2] * v[0] - d[0] * v[2], d[0] * v[1] - d[1] * v[0]
    out[0] = keep * v[0] + first * c0 + second * dv * d[0]
    out[1] = keep * v[1] + first * c1 + second * dv * d[1]
    out[2] = keep * v[2] + first * c2 + second * dv * d[2]


@inline
def _nonlinear_term(d, coefficients, v, out):
    """
    ``(dJ/dt) theta'`` at ``theta = d``, ``theta' = v``: the rate-squared part of ``alpha``.

    ``coefficients``: ``b, a'/x, b'/x`` of ``d`` (``_jacobians``), the same in every sweep.
    """
    b, da, db = coefficients[0], coefficients[1], coefficients[2]
    dv = d[0] * v[0] + d[1] * v[1] + d[2] * v[2]
    c0, c1, c2 = d[1] * v[2] - d[2] * v[1], d[2] * v[0] - d[0] * v[2], d[0] * v[1] - d[1] * v[0]
    # d x (d x v) and v x (d x v).
    e0, e1, e2 = d[1] * c2 - d[2] * c1, d[2] * c0 - d[0] * c2, d[0] * c1 - d[1] * c0
    f0, f1, f2 = v[1] * c2 - v[2] * c1, v[2] * c0 - v[0] * c2, v[0] * c1 - v[1] * c0
    out[0] = -da * dv * c0 + db * dv * e0 + b * f0
    out[1] = -da * dv * c1 + db * dv * e1 + b * f1
    out[2] = -da * dv * c2 + db * dv * e2 + b * f2
