"""The time law psi of G2 segments: end conditions, exact identity, monotonicity, C2 in time."""

from core_checks import g2_parameters, solved_segments
from kernel_references import theorem5_holds
import numpy as np
import pytest
from ratmotion_ros.core import paper_example
from ratmotion_ros.core.knot_data import LocalData
from ratmotion_ros.core.maths.bezier import bernstein_basis, derivative_ctrl
from ratmotion_ros.core.maths.quaternion import unit_curve_derivatives, xyzw_to_wxyz
from ratmotion_ros.core.schemes.g2.cubic import g2_cubic_ctrl
from ratmotion_ros.core.schemes.g2.time_law import MAX_BISECTIONS, monotone, monotone_scratch
from ratmotion_ros.core.schemes.g2.time_law import time_law_coefficients, time_law_values
from ratmotion_ros.core.schemes.translation import numerator_planes


def is_monotone(coeffs):
    """Return ``time_law.monotone`` of every row of ``coeffs (K, 6)``, ``(K,)`` bool."""
    scratch = monotone_scratch(MAX_BISECTIONS)
    return np.array([monotone(row, MAX_BISECTIONS, scratch) for row in coeffs])


def _ends(coeffs):
    k = len(coeffs)
    seg = np.repeat(np.arange(k), 2)
    s = np.tile([0.0, 1.0], k)
    return [v.reshape(k, 2) for v in time_law_values(coeffs, seg, s)]


def test_end_conditions_invert_phi_to_second_order():
    rng = np.random.default_rng(1)
    phi1 = rng.uniform(0.3, 3.0, (50, 2))
    phi2 = rng.normal(0.0, 3.0, (50, 2))
    psi, d_psi, dd_psi, _ = _ends(time_law_coefficients(phi1, phi2))
    assert np.allclose(psi, [0.0, 1.0], rtol=0.0, atol=1e-13)
    assert np.allclose(d_psi, 1.0 / phi1, rtol=0.0, atol=1e-12)
    assert np.allclose(dd_psi, -phi2 / phi1 ** 3, rtol=1e-12, atol=1e-11)


def test_identity_reparameterization_gives_the_identity_exactly():
    coeffs = time_law_coefficients(np.ones((3, 2)), np.zeros((3, 2)))
    assert np.array_equal(coeffs, np.tile([0.0, 1.0, 0.0, 0.0, 0.0, 0.0], (3, 1)))
    s = np.linspace(0.0, 1.0, 101)
    psi, d_psi, dd_psi, ddd_psi = time_law_values(coeffs, np.zeros(101, dtype=int), s)
    assert np.array_equal(psi, s)
    assert np.array_equal(d_psi, np.ones(101)) and np.array_equal(dd_psi, np.zeros(101))
    assert np.array_equal(ddd_psi, np.zeros(101))
    assert is_monotone(coeffs).all()


def _roots_say_monotone(c):
    """Decide psi' > 0 on [0, 1] from the quartic's ends and real roots (the reference)."""
    dpsi = np.polynomial.Polynomial(c).deriv()
    if dpsi(0.0) <= 0.0 or dpsi(1.0) <= 0.0:
        return False
    roots = dpsi.roots()
    real = roots[np.abs(roots.imag) < 1e-9].real
    return not np.any((real > 0.0) & (real < 1.0))


def test_monotonicity_agrees_with_the_roots_of_psi_prime():
    rng = np.random.default_rng(2)
    phi1 = np.exp(rng.uniform(np.log(0.1), np.log(10.0), (3000, 2)))
    phi2 = rng.normal(0.0, 1.0, (3000, 2)) * 10.0 ** rng.uniform(-2, 2, (3000, 1))
    coeffs = time_law_coefficients(phi1, phi2)
    ours = is_monotone(coeffs)
    reference = np.array([_roots_say_monotone(c) for c in coeffs])
    assert np.array_equal(ours, reference)
    # Both outcomes occur, and monotone laws whose Bernstein form is not (bisection needed).
    a, b = 1.0 / phi1, -phi2 / phi1 ** 3
    ctrl = np.stack([np.zeros(3000), a[:, 0] / 5, b[:, 0] / 20 + 2 * a[:, 0] / 5,
                     b[:, 1] / 20 + 1 - 2 * a[:, 1] / 5, 1 - a[:, 1] / 5, np.ones(3000)], axis=1)
    bernstein_positive = np.all(np.diff(ctrl, axis=1) > 0.0, axis=1)
    assert (~ours).sum() > 100
    assert (ours & ~bernstein_positive).sum() > 20


@pytest.mark.parametrize('phi1, phi2, expected', [
    ((1.0, 1.0), (0.0, 0.0), True),
    ((0.8, 1.25), (0.3, -0.2), True),
    # Ends much faster than the mean rate of 1 force psi back: psi' < 0 inside.
    ((0.2, 0.2), (0.0, 0.0), False),
    ((1.0, 1.0), (60.0, -60.0), False),
])
def test_monotonicity_cases(phi1, phi2, expected):
    coeffs = time_law_coefficients(np.array([phi1]), np.array([phi2]))
    assert is_monotone(coeffs)[0] == expected
    dense = time_law_values(coeffs, np.zeros(10001, dtype=int), np.linspace(0, 1, 10001))[1]
    assert (dense.min() > 0.0) == expected


def test_derivatives_match_the_polynomial():
    rng = np.random.default_rng(4)
    coeffs = time_law_coefficients(rng.uniform(0.5, 2.0, (5, 2)), rng.normal(0.0, 2.0, (5, 2)))
    seg = np.repeat(np.arange(5), 7)
    s = np.tile(np.linspace(0.0, 1.0, 7), 5)
    ours = time_law_values(coeffs, seg, s)
    for order in range(4):
        exact = [np.polynomial.Polynomial(coeffs[k]).deriv(order)(x) for k, x in zip(seg, s)]
        assert np.allclose(ours[order], exact, rtol=1e-12, atol=1e-12)


def test_nan_is_not_monotone():
    coeffs = time_law_coefficients(np.array([[np.nan, 1.0]]), np.zeros((1, 2)))
    assert not is_monotone(coeffs)[0]


def _polynomial_derivatives(ctrl, t):
    """Values and first two derivatives ``(3, K, dim)`` of Bézier stacks at ``t (K,)``."""
    out = []
    for order in range(3):
        d = derivative_ctrl(ctrl, order)
        out.append(np.einsum('kj,kjd->kd', bernstein_basis(d.shape[1] - 1, t), d))
    return out


def test_g2_segments_through_psi_have_the_hermite_derivatives_in_the_knot_parameter():
    h = 0.5
    times = np.arange(0.0, 8.0 + h / 2, h)
    q, dq, ddq = (xyzw_to_wxyz(x) for x in paper_example.quaternion(times))
    Q, U, V = unit_curve_derivatives(q, dq, ddq)
    C, T, F = paper_example.position(times)
    local = [x[:-1] for x in (Q, h * U, h ** 2 * V)] + [x[1:] for x in (Q, h * U, h ** 2 * V)]
    q0, u0, v0, q1, u1, v1 = local
    solved = solved_segments(q0, q1, u0, u1, v0, v1)
    assert theorem5_holds(solved.ratios.degenerate, solved.ratios.d).all()
    phi1, lam1, phi2, lam2 = g2_parameters(solved)
    # Exact data that no cubic holds: the reparameterization is far from the identity.
    assert np.max(np.abs(phi1 - 1.0)) > 0.05 and np.max(np.abs(phi2)) > 0.05
    q_ctrl = g2_cubic_ctrl(q0, q1, u0, u1, phi1, lam1)
    c, t, f = (np.stack([x[:-1], x[1:]], axis=1) for x in (C, h * T, h ** 2 * F))
    local = LocalData(q0=q0, q1=q1, dq0=u0, dq1=u1, ddq0=v0, ddq1=v1, c=c, dc=t, ddc=f)
    # Relative to each segment's first keyframe: the derivatives checked below are the same.
    w_ctrl = numerator_planes(np.arange(len(q0)), solved.phi, solved.lam,
                              local).transpose(2, 1, 0)
    coeffs = time_law_coefficients(phi1, phi2)
    assert is_monotone(coeffs).all()
    n_seg = len(q0)
    for end in (0, 1):
        s = np.full(n_seg, float(end))
        tt, d_psi, dd_psi, _ = time_law_values(coeffs, np.arange(n_seg), s)
        qs = _polynomial_derivatives(q_ctrl, tt)
        ws = _polynomial_derivatives(w_ctrl, tt)
        # Chain rule through psi, then 1 / h to the knot parameter.
        g = [qs[0], qs[1] * d_psi[:, None], qs[2] * d_psi[:, None] ** 2 + qs[1] * dd_psi[:, None]]
        _, n1, n2 = unit_curve_derivatives(*g)
        r = np.einsum('kd,kd->k', qs[0], qs[0])[:, None]
        dr = 2.0 * np.einsum('kd,kd->k', qs[0], qs[1])[:, None]
        ddr = 2.0 * (np.einsum('kd,kd->k', qs[1], qs[1])
                     + np.einsum('kd,kd->k', qs[0], qs[2]))[:, None]
        p = ws[0] / r
        dp = (ws[1] - dr * p) / r
        ddp = (ws[2] - 2.0 * dr * dp - ddr * p) / r
        c1 = dp * d_psi[:, None]
        c2 = ddp * d_psi[:, None] ** 2 + dp * dd_psi[:, None]
        knot = slice(end, n_seg + end)
        for ours, data, order in ((n1, U, 1), (n2, V, 2), (c1, T, 1), (c2, F, 2)):
            ours = ours / h ** order
            scale = np.max(np.abs(data[knot]))
            assert np.max(np.abs(ours - data[knot])) < 1e-9 * scale, (end, order)
