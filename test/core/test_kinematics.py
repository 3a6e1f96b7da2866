"""Exact velocities and accelerations: a constant-twist screw motion and finite differences."""

import numpy as np
import pytest
from ratmotion_ros.core import HermiteData, interpolate_motion, paper_example
from ratmotion_ros.core.maths.quaternion import unit_curve_derivatives, wxyz_to_xyzw, xyzw_to_wxyz
from ratmotion_ros.core.motion.kinematics import Kinematics, kinematics_into
from ratmotion_ros.core.schemes.g2.time_law import time_law_coefficients, time_law_values
from scipy.spatial.transform import Rotation

OMEGA = np.array([0.4, -1.1, 0.7])
VELOCITY = np.array([0.3, 0.2, -0.5])
H = 0.37
# phi' and phi'' of a segment far from the identity (its psi is monotone).
PHI1, PHI2 = np.array([[0.7, 1.4]]), np.array([[0.9, -1.3]])


def _hamilton(a, b):
    """Products ``a b`` of ``quat_wxyz`` stacks ``(M, 4)``."""
    a0, av, b0, bv = a[:, :1], a[:, 1:], b[:, :1], b[:, 1:]
    return np.concatenate([a0 * b0 - np.sum(av * bv, axis=1, keepdims=True),
                           a0 * bv + b0 * av + np.cross(av, bv)], axis=1)


def _time_law(identity, s):
    phi1, phi2 = (np.ones((1, 2)), np.zeros((1, 2))) if identity else (PHI1, PHI2)
    values = time_law_values(time_law_coefficients(phi1, phi2), np.zeros(len(s), dtype=int), s)
    return values[:3]


def _screw_segment(s, identity):
    """
    Build a constant-twist screw motion as a segment of non-unit ``q`` traversed through psi.

    The segment's geometry parameter is ``t = psi(s)`` and the motion at ``u = h s`` is the
    screw, so the segment is ``q(t) = f(t) n(h g(t))`` with ``g`` the inverse of ``psi``,
    whose derivatives at ``t = psi(s)`` are ``1 / psi'`` and ``-psi'' / psi'^3``.
    """
    t, d_psi, dd_psi = _time_law(identity, s)
    g1, g2 = 1.0 / d_psi, -dd_psi / d_psi ** 3
    n0 = xyzw_to_wxyz(Rotation.from_rotvec([0.3, 0.8, -0.2]).as_quat())[None]
    n = xyzw_to_wxyz((Rotation.from_rotvec(np.outer(H * s, OMEGA))
                      * Rotation.from_quat(wxyz_to_xyzw(n0))).as_quat())
    half_omega = np.concatenate([[0.0], OMEGA / 2.0])[None]
    dn = _hamilton(np.repeat(half_omega, len(s), axis=0), n)
    ddn = -np.sum(OMEGA ** 2) / 4.0 * n
    # n(h g(t)) differentiated in t.
    dn_t = dn * (H * g1)[:, None]
    ddn_t = ddn * (H * g1)[:, None] ** 2 + dn * (H * g2)[:, None]
    f, df, ddf = 1.0 + 0.5 * t - 0.3 * t ** 2, 0.5 - 0.6 * t, np.full_like(t, -0.6)
    q = f[:, None] * n
    dq = df[:, None] * n + f[:, None] * dn_t
    ddq = ddf[:, None] * n + 2.0 * df[:, None] * dn_t + f[:, None] * ddn_t
    # Origin c(u) = c0 + v u, written as w = r c with r = |q|^2.
    c = np.array([1e3, -2e3, 5e2]) + np.outer(H * s, VELOCITY)
    dc_t = np.outer(H * g1, VELOCITY)
    ddc_t = np.outer(H * g2, VELOCITY)
    return (q, dq, ddq), _numerator((q, dq, ddq), (c, dc_t, ddc_t)), (d_psi, dd_psi)


def _numerator(quats, origins):
    """``w = r c`` and its first two derivatives from ``q`` and ``c`` and theirs, ``r = |q|^2``."""
    (q, dq, ddq), (c, dc, ddc) = quats, origins
    r = np.sum(q * q, axis=1)[:, None]
    dr = 2.0 * np.sum(q * dq, axis=1)[:, None]
    ddr = 2.0 * (np.sum(dq * dq, axis=1) + np.sum(q * ddq, axis=1))[:, None]
    return r * c, dr * c + r * dc, ddr * c + 2.0 * dr * dc + r * ddc


def _stack_kinematics(quats, ws, d_psi, dd_psi, h):
    """``kinematics_into`` on every sample of derivative stacks, ``(M, 4)`` and ``(M, 3)``."""
    q, w = np.stack(quats, axis=1), np.stack(ws, axis=1)
    out = np.empty((4, len(q), 3))
    for m in range(len(q)):
        kinematics_into(q[m], w[m], float(d_psi[m]), float(dd_psi[m]), float(h), out, m)
    return Kinematics(*out)


@pytest.mark.parametrize('identity', [True, False])
def test_constant_twist_screw_motion(identity):
    s = np.linspace(0.0, 1.0, 41)
    quats, ws, (d_psi, dd_psi) = _screw_segment(s, identity)
    k = _stack_kinematics(quats, ws, d_psi, dd_psi, H)
    assert np.allclose(k.velocity, VELOCITY, rtol=0.0, atol=1e-11)
    assert np.allclose(k.angular_velocity, OMEGA, rtol=0.0, atol=1e-12)
    # c'' comes from w = r c with |c| about 2e3: its rounding is about 1e-11.
    assert np.allclose(k.acceleration, 0.0, rtol=0.0, atol=3e-11)
    assert np.allclose(k.angular_acceleration, 0.0, rtol=0.0, atol=1e-12)


def _paper_segment(t):
    """Return ``q, q', q''`` and ``c, c', c''`` in ``t`` of a segment of the paper's example."""
    scale = 1.5
    q = [xyzw_to_wxyz(x) * scale ** k for k, x in
         enumerate(paper_example.quaternion(2.0 + scale * t))]
    c = [x * scale ** k for k, x in enumerate(paper_example.position(2.0 + scale * t))]
    return q, c


def _pose(u, identity):
    t = _time_law(identity, u / H)[0]
    (q, _, _), (c, _, _) = _paper_segment(t)
    return c, Rotation.from_quat(wxyz_to_xyzw(q))


def _kinematics(u, identity):
    t, d_psi, dd_psi = _time_law(identity, u / H)
    q, c = _paper_segment(t)
    return _stack_kinematics(q, _numerator(q, c), d_psi, dd_psi, H)


@pytest.mark.parametrize('identity', [True, False])
def test_against_finite_differences(identity):
    u = np.linspace(0.05, 0.95, 19) * H
    e = 1e-5
    k = _kinematics(u, identity)
    (c_plus, r_plus), (c_minus, r_minus) = _pose(u + e, identity), _pose(u - e, identity)
    velocity = (c_plus - c_minus) / (2.0 * e)
    angular_velocity = (r_plus * r_minus.inv()).as_rotvec() / (2.0 * e)
    k_plus, k_minus = _kinematics(u + e, identity), _kinematics(u - e, identity)
    acceleration = (k_plus.velocity - k_minus.velocity) / (2.0 * e)
    angular_acceleration = (k_plus.angular_velocity - k_minus.angular_velocity) / (2.0 * e)
    for ours, fd in ((k.velocity, velocity), (k.angular_velocity, angular_velocity),
                     (k.acceleration, acceleration),
                     (k.angular_acceleration, angular_acceleration)):
        assert np.allclose(ours, fd, rtol=0.0, atol=1e-6 * np.max(np.abs(fd)))


def _screw_keyframes(n, h):
    """Keyframes of the constant-twist screw motion at ``u = i h`` and its exact derivatives."""
    u = h * np.arange(n)
    rot = Rotation.from_rotvec(np.outer(u, OMEGA)) * Rotation.from_rotvec([0.3, 0.8, -0.2])
    q = xyzw_to_wxyz(rot.as_quat())
    half_omega = np.tile(np.concatenate([[0.0], OMEGA / 2.0]), (n, 1))
    dq = _hamilton(half_omega, q)
    ddq = -np.sum(OMEGA ** 2) / 4.0 * q
    c = np.array([1e3, -2e3, 5e2]) + np.outer(u, VELOCITY)
    herm = HermiteData(T=np.tile(VELOCITY, (n, 1)), F=np.zeros((n, 3)), U=wxyz_to_xyzw(dq),
                       V=wxyz_to_xyzw(ddq))
    return u, c, wxyz_to_xyzw(q), herm


@pytest.mark.parametrize('scheme', ['g2', 'c2'])
def test_motion_of_a_screw_has_its_constant_twist(scheme):
    u, c, q, herm = _screw_keyframes(9, H)
    motion = interpolate_motion(c, q, times=u, hermite=herm, scheme=scheme)
    # At the knots, exactly the data; inside, the interpolant's error.
    for at, first, second in ((u, 1e-11, 1e-10), (np.linspace(u[0], u[-1], 97), 1e-4, 1e-2)):
        v, omega = motion.velocity(at)
        a, alpha = motion.acceleration(at)
        assert np.allclose(v, VELOCITY, rtol=0.0, atol=first)
        assert np.allclose(omega, OMEGA, rtol=0.0, atol=first)
        assert np.allclose(a, 0.0, rtol=0.0, atol=second)
        assert np.allclose(alpha, 0.0, rtol=0.0, atol=second)


@pytest.mark.parametrize('time_law', [True, False])
def test_motion_velocity_and_acceleration_against_finite_differences(time_law):
    times, c, q, _ = paper_example.keyframes(0.5)
    motion = interpolate_motion(c, q, times=times, estimation='quartic', time_law=time_law)
    assert 'g2' in set(motion.segments.scheme)
    # Inside the segments: without the time law the derivatives jump at the knots.
    u = (times[:-1, None] + 0.5 * np.array([0.05, 0.3, 0.6, 0.95])).ravel()
    e = 1e-5
    v, omega = motion.velocity(u)
    a, alpha = motion.acceleration(u)
    (c_plus, q_plus), (c_minus, q_minus) = motion.evaluate(u + e), motion.evaluate(u - e)
    rotation = Rotation.from_quat(q_plus) * Rotation.from_quat(q_minus).inv()
    (v_plus, w_plus), (v_minus, w_minus) = motion.velocity(u + e), motion.velocity(u - e)
    for ours, fd in ((v, (c_plus - c_minus) / (2.0 * e)), (omega, rotation.as_rotvec() / (2 * e)),
                     (a, (v_plus - v_minus) / (2.0 * e)), (alpha, (w_plus - w_minus) / (2 * e))):
        assert np.allclose(ours, fd, rtol=0.0, atol=1e-6 * np.max(np.abs(fd)))


def test_motion_velocity_at_the_knots_is_the_data_through_the_time_law():
    times, c, q, herm = paper_example.keyframes(0.5)
    timed, raw = (interpolate_motion(c, q, times=times, hermite=herm, time_law=law)
                  for law in (True, False))
    assert np.all(timed.segments.scheme == 'g2')
    unit = xyzw_to_wxyz(q) / np.linalg.norm(q, axis=1, keepdims=True)
    _, dq, _ = unit_curve_derivatives(xyzw_to_wxyz(q), xyzw_to_wxyz(herm.U),
                                      xyzw_to_wxyz(herm.V))
    conj = unit * np.array([1.0, -1.0, -1.0, -1.0])
    omega = 2.0 * _hamilton(dq, conj)[:, 1:]
    v, w = timed.velocity(times)
    assert np.allclose(v, herm.T, rtol=0.0, atol=1e-10)
    assert np.allclose(w, omega, rtol=0.0, atol=1e-10)
    v_raw, _ = raw.velocity(times)
    assert np.max(np.abs(v_raw - herm.T)) > 1e-2


def test_motion_kinematics_do_not_depend_on_the_order_of_the_parameters():
    times, c, q, _ = paper_example.keyframes(0.5)
    motion = interpolate_motion(c, q, times=times, estimation='quartic')
    u = np.concatenate([np.linspace(times[0], times[-1], 41), times])
    # Shuffled: most samples leave their neighbour's segment for one that is not the next.
    order = np.random.default_rng(4).permutation(len(u))
    ordered, shuffled = motion.kinematics(u), motion.kinematics(u[order])
    for name in ('velocity', 'angular_velocity', 'acceleration', 'angular_acceleration'):
        assert np.array_equal(getattr(shuffled, name), getattr(ordered, name)[order]), name
