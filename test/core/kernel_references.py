"""
Plain numpy references of the formulas the core's kernels compute, for the tests to compare.

Each follows the paper's equations as printed, on whole stacks of segments: Cramer's rule for
Theorem 5's ratios, (27) for the parameters, (22) for the cubic, Section 7's end conditions
for the numerator, and the quintic guard's distances from the curves sampled. The kernels
compute the same quantities another way (Gram-Schmidt, the rows of (26), closed-form control
points): the two agree to rounding.
"""

from math import comb

import numpy as np

# The quintic guard's bounds and samples (doc/theory.md, section 6).
TRANSLATION_BOUND = 0.05
ROTATION_BOUND = 0.05
MIN_ARC = 0.05
GUARD_SAMPLES = (np.arange(4) + 0.5) / 4
# Reparameterizations near the identity, as 'auto' keeps them (doc/theory.md, section 7).
MAX_PHI1_OFFSET = 0.25
MAX_PHI2 = 1.0


def _systems(q0, q1, dq0, dq1, ddq0, ddq1):
    """``A_i = (Q_i, Q_{1-i}, U_i, V_i)`` as column stacks ``(S, 4, 4)`` and ``U_{1-i}``."""
    return ((np.stack([q0, q1, dq0, ddq0], axis=-1), dq1),
            (np.stack([q1, q0, dq1, ddq1], axis=-1), dq0))


def cramer_ratios(q0, q1, dq0, dq1, ddq0, ddq1):
    """``D_{i,j} = det A_i^(j)(U_{1-i}) / det A_i`` by Cramer's rule, ``(S, 2, 4)``."""
    d = np.empty((len(q0), 2, 4))
    for i, (a, rhs) in enumerate(_systems(q0, q1, dq0, dq1, ddq0, ddq1)):
        det = np.linalg.det(a)
        for j in range(4):
            replaced = a.copy()
            replaced[:, :, j] = rhs
            d[:, i, j] = np.linalg.det(replaced) / det
    return d


def hyperplane_normals(q0, q1, dq0, dq1, ddq0, ddq1):
    """Return unit normals ``(S, 2, 4)`` of the span of ``Q_i, Q_{1-i}, U_i``, V_i's side."""
    normals = np.empty((len(q0), 2, 4))
    for i, (a, _) in enumerate(_systems(q0, q1, dq0, dq1, ddq0, ddq1)):
        rows = a[:, :, :3].transpose(0, 2, 1)
        # The generalised cross product of three 4-vectors: signed 3 x 3 minors.
        n = np.stack([(-1) ** k * np.linalg.det(np.delete(rows, k, axis=2))
                      for k in range(4)], axis=-1)
        n /= np.linalg.norm(n, axis=-1, keepdims=True)
        side = np.sign(np.einsum('sk,sk->s', n, a[:, :, 3]))
        normals[:, i] = n * side[:, None]
    return normals


def theorem5_holds(degenerate, d):
    """Theorem 5's condition ``D_{0,4} < 0 < D_{1,4}`` where not degenerate, ``(S,)``."""
    return ~degenerate & (d[:, 0, 3] < 0.0) & (d[:, 1, 3] > 0.0)


def theorem5_parameters(d):
    """
    ``phi', lambda', phi'', lambda''`` ``(S, 2)`` each, columns ``i = 0, 1``, as (27) prints.

    Real cube roots with the absolute values and signs of (27).
    """
    def root(x):
        return np.cbrt(np.abs(x)) * np.sign(x)

    phi1, lam1, phi2, lam2 = (np.empty((len(d), 2)) for _ in range(4))
    for i in (0, 1):
        o = 1 - i
        di4, do4 = d[:, i, 3], d[:, o, 3]
        mixed_i = np.cbrt(di4 ** 2 * np.abs(do4)) * np.sign(do4)
        mixed_o = np.cbrt(do4 ** 2 * np.abs(di4)) * np.sign(di4)
        phi1[:, i] = 2.0 * (-1) ** i * mixed_i
        phi2[:, i] = (4.0 * root(d[:, 0, 3] * d[:, 1, 3])
                      * (root(di4) + root(do4) * (d[:, i, 2] + 2.0 * di4 * d[:, o, 1])))
        lam1[:, i] = (-1) ** o * (3.0 + 2.0 * d[:, o, 1] * mixed_i)
        lam2[:, i] = 2.0 * (3.0 + 4.0 * d[:, o, 1] * mixed_i + 2.0 * d[:, i, 0] * mixed_o)
    return phi1, lam1, phi2, lam2


def g2_cubic(q0, q1, dq0, dq1, phi1, lam1):
    """Control quaternions ``(S, 4, 4)`` of (22): ``B_1 = Q_0 + (lambda_0' Q_0 + ...) / 3``."""
    b1 = q0 + (lam1[:, :1] * q0 + phi1[:, :1] * dq0) / 3.0
    b2 = q1 - (lam1[:, 1:] * q1 + phi1[:, 1:] * dq1) / 3.0
    return np.stack([q0, b1, b2, q1], axis=1)


def _basis_polynomials(degree):
    """Return the Bernstein basis of ``degree`` as numpy polynomials."""
    t = np.polynomial.Polynomial([0.0, 1.0])
    return [comb(degree, j) * t ** j * (1.0 - t) ** (degree - j) for j in range(degree + 1)]


def bernstein(degree, t):
    """Bernstein basis ``(M, degree + 1)`` at ``t (M,)``."""
    return np.stack([b(np.asarray(t, dtype=float)) for b in _basis_polynomials(degree)],
                    axis=-1)


def hermite_quintic(p0, p1, d0, d1, dd0, dd1):
    """
    Quintic control points ``(S, 6, dim)`` with the given values and derivatives at both ends.

    By solving the six end conditions on the Bernstein basis, not by their closed form.
    """
    rows = [[b.deriv(order)(end) if order else b(end) for b in _basis_polynomials(5)]
            for end in (0.0, 1.0) for order in range(3)]
    data = np.stack([p0, d0, dd0, p1, d1, dd1], axis=1)
    return np.linalg.solve(np.array(rows), data)


def bezier(ctrl, t):
    """Points ``(S, M, dim)`` of curves ``ctrl (S, n + 1, dim)`` at ``t (M,)``."""
    return np.einsum('mj,sjd->smd', bernstein(ctrl.shape[1] - 1, t), ctrl)


def _weight_derivatives(q_ctrl, end):
    """``r, r', r''`` of ``r = |q|^2`` at ``t = end`` of curves ``q_ctrl (S, n + 1, 4)``."""
    n = q_ctrl.shape[1] - 1
    basis = _basis_polynomials(n)
    q, dq, ddq = (np.einsum('j,sjd->sd', [b.deriv(k)(end) if k else b(end) for b in basis],
                            q_ctrl) for k in range(3))
    return (np.einsum('sd,sd->s', q, q), 2.0 * np.einsum('sd,sd->s', q, dq),
            2.0 * (np.einsum('sd,sd->s', dq, dq) + np.einsum('sd,sd->s', q, ddq)))


def numerator(q_ctrl, c, dc, ddc, phi1, phi2):
    """
    Numerator ``w (S, 6, 3)`` of the origin ``c = c_0 + w / r``, by Section 7's conditions.

    ``w = r c``, ``w' = r' c + phi' T``, ``w'' = r'' c + (2 r' phi' + phi'') T + phi'^2 F``
    at both ends, with ``c`` relative to the segment's first keyframe and ``r = |q|^2`` of
    the curve ``q_ctrl``; ``c, dc, ddc (S, 2, 3)`` in the local parameter.
    """
    ends = []
    for e in (0, 1):
        r, dr, ddr = (x[:, None] for x in _weight_derivatives(q_ctrl, float(e)))
        ce = c[:, e] - c[:, 0]
        p1, p2 = phi1[:, e:e + 1], phi2[:, e:e + 1]
        ends.append((r * ce, dr * ce + p1 * dc[:, e],
                     ddr * ce + (2.0 * dr * p1 + p2) * dc[:, e] + p1 ** 2 * ddc[:, e]))
    (w0, dw0, ddw0), (w1, dw1, ddw1) = ends
    return hermite_quintic(w0, w1, dw0, dw1, ddw0, ddw1)


def time_law(phi1, phi2, s):
    """``psi (S, M)`` at ``s (M,)``: the quintic inverting ``phi`` to second order at the ends."""
    one, zero = np.ones(len(phi1)), np.zeros(len(phi1))
    ctrl = hermite_quintic(zero[:, None], one[:, None], 1.0 / phi1[:, :1], 1.0 / phi1[:, 1:],
                           -phi2[:, :1] / phi1[:, :1] ** 3, -phi2[:, 1:] / phi1[:, 1:] ** 3)
    return bezier(ctrl, s)[:, :, 0]


def quintic_guard_excess(q0, q1, dq0, dq1, ddq0, ddq1, c, dc, ddc, phi1, lam1, phi2):
    """
    How far each G2 segment strays from its C2 quintic, relative to the guard's bounds, ``(S,)``.

    The largest over the guard's samples of the origin's distance over ``TRANSLATION_BOUND
    L`` and of the rotation angle over ``ROTATION_BOUND max(arc, MIN_ARC)``: the quintic guard
    rejects the segments above 1.
    """
    cubic_q = g2_cubic(q0, q1, dq0, dq1, phi1, lam1)
    cubic_w = numerator(cubic_q, c, dc, ddc, phi1, phi2)
    unit = np.ones_like(phi1)
    quintic_q = hermite_quintic(q0, q1, dq0, dq1, ddq0, ddq1)
    quintic_w = numerator(quintic_q, c, dc, ddc, unit, 0.0 * unit)
    excess = np.empty(len(q0))
    for k in range(len(q0)):
        at = time_law(phi1[k:k + 1], phi2[k:k + 1], GUARD_SAMPLES)[0]
        qa, wa = bezier(cubic_q[k:k + 1], at)[0], bezier(cubic_w[k:k + 1], at)[0]
        qb, wb = (bezier(x[k:k + 1], GUARD_SAMPLES)[0] for x in (quintic_q, quintic_w))
        ra, rb = np.sum(qa * qa, axis=1), np.sum(qb * qb, axis=1)
        moved = np.linalg.norm(wa / ra[:, None] - wb / rb[:, None], axis=1)
        cos_half = np.abs(np.sum(qa * qb, axis=1)) / np.sqrt(ra * rb)
        turned = 2.0 * np.arccos(np.minimum(cos_half, 1.0))
        length = max(np.linalg.norm(c[k, 1] - c[k, 0]), *np.linalg.norm(dc[k], axis=1))
        arc = 2.0 * np.arccos(np.clip(np.dot(q0[k], q1[k]), -1.0, 1.0))
        excess[k] = max(np.max(moved) / (TRANSLATION_BOUND * length),
                        np.max(turned) / (ROTATION_BOUND * max(arc, MIN_ARC)))
    return excess


def far_from_identity(phi):
    """Segments whose ``phi (S, 4)`` is far from the identity, as ``'auto'`` rejects them."""
    return ((np.abs(phi[:, :2] - 1.0) > MAX_PHI1_OFFSET)
            | (np.abs(phi[:, 2:]) > MAX_PHI2)).any(axis=1)
