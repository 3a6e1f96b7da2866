"""The G1 quartic scheme: Theorem 2, Remark 4, inserted points, continuity, degree, options."""

from core_checks import assert_point_bezier, rotation_walk
import numpy as np
import pytest
from ratmotion_ros.core import HermiteData, interpolate_motion, MotionInputError, paper_example
from ratmotion_ros.core.maths.bezier import bernstein_basis
from ratmotion_ros.core.maths.c1_cubic import c1_cubic_ctrl
from ratmotion_ros.core.maths.quaternion import xyzw_to_wxyz
from ratmotion_ros.core.schemes.g1_quartic import collinear_pair, remark4_parameter
from ratmotion_ros.core.schemes.g1_quartic import theorem2_pair, theorem2_ratios
from ratmotion_ros.tools.analysis import continuity_report
from scipy.spatial.transform import Rotation

POINTS = np.array([[0.0, 0.0, 0.0], [0.3, -0.2, 0.5], [-1.0, 0.4, 0.2], [2.0, 1.0, -1.5]])


def _assert_g1(motion, tol=1e-9):
    report = continuity_report(motion, POINTS)
    assert report.position_jump.max() < tol
    assert report.tangent_jump.max() < tol
    return report


def _assert_passes_keyframes(motion, times, positions, quat_xyzw, tol=1e-12):
    pos, quat = motion.evaluate(times)
    assert np.max(np.abs(pos - positions)) < tol * max(1.0, np.max(np.abs(positions)))
    unit = quat_xyzw / np.linalg.norm(quat_xyzw, axis=1, keepdims=True)
    assert np.max(1.0 - np.abs(np.sum(quat * unit, axis=1))) < tol


def _unit(x):
    return x / np.linalg.norm(x, axis=-1, keepdims=True)


def _random_data(rng, count):
    q0, q1 = _unit(rng.normal(size=(count, 4))), _unit(rng.normal(size=(count, 4)))
    q1 *= np.sign(np.sum(q0 * q1, axis=1))[:, None]
    return q0, q1, 0.5 * rng.normal(size=(count, 4)), 0.5 * rng.normal(size=(count, 4))


def _random_intervals(rng, count):
    """Random interval data with an inserted point near the middle, and their ratios."""
    q0, q1, u0, u1 = _random_data(rng, count)
    qa = _unit(q0 + q1 + 0.3 * rng.normal(size=q0.shape))
    return q0, qa, q1, u0, u1, theorem2_ratios(q0, qa, q1, u0, u1)


def test_theorem2_pair_meets_the_g1_conditions():
    rng = np.random.default_rng(1)
    q0, qa, q1, u0, u1, ratios = _random_intervals(rng, 200)
    d, degenerate = ratios.d, ratios.degenerate
    keep = ~degenerate & (d[:, 3] > 0.0)
    assert 20 < keep.sum() < 200
    q0, qa, q1, u0, u1, d = q0[keep], qa[keep], q1[keep], u0[keep], u1[keep], d[keep]
    phi = rng.uniform(0.2, 3.0, size=(len(d), 2))
    ctrl, phi_a, lam = theorem2_pair(q0, qa, q1, u0, u1, phi, d)
    (p0, b0, pa), (pa1, b1, p1) = ctrl[:, 0].transpose(1, 0, 2), ctrl[:, 1].transpose(1, 0, 2)
    assert np.array_equal(p0, q0) and np.array_equal(pa, qa) and np.array_equal(pa1, qa)
    assert np.array_equal(p1, q1)
    l0, la, l1 = lam[:, :1], lam[:, 1:2], lam[:, 2:]
    assert np.allclose(2 * (b0 - q0), l0 * q0 + phi[:, :1] * u0, atol=1e-10)
    assert np.allclose(2 * (q1 - b1), l1 * q1 + phi[:, 1:] * u1, atol=1e-10)
    assert np.allclose(2 * (qa - b0), la * qa + phi_a[:, None] * 2 * (b1 - qa), atol=1e-9)
    assert np.all(phi_a > 0.0)


def test_each_shape_parameter_moves_only_its_own_parabola():
    q0, qa, q1, u0, u1, ratios = _random_intervals(np.random.default_rng(2), 50)
    d, degenerate = ratios.d, ratios.degenerate
    assert not degenerate.any()
    base = np.ones((50, 2))
    ctrl, _, _ = theorem2_pair(q0, qa, q1, u0, u1, base, d)
    other1, _, _ = theorem2_pair(q0, qa, q1, u0, u1, base * [1.0, 4.0], d)
    other0, _, _ = theorem2_pair(q0, qa, q1, u0, u1, base * [4.0, 1.0], d)
    assert np.allclose(other1[:, 0], ctrl[:, 0]) and not np.allclose(other1[:, 1], ctrl[:, 1])
    assert np.allclose(other0[:, 1], ctrl[:, 1]) and not np.allclose(other0[:, 0], ctrl[:, 0])


def test_remark4_gives_d4_equal_to_t_over_one_minus_t():
    rng = np.random.default_rng(3)
    q0, q1, u0, u1 = _random_data(rng, 100)
    t_star = rng.uniform(0.05, 0.95, 100)
    r = c1_cubic_ctrl(q0, q1, u0, u1)
    qa = np.einsum('sj,sjd->sd', bernstein_basis(3, t_star), r)
    # Any scale of Q_A: the ratio does not depend on it, so the core may normalise.
    for scale in (1.0, 1.0 / np.linalg.norm(qa, axis=1, keepdims=True)):
        ratios = theorem2_ratios(q0, scale * qa, q1, u0, u1)
        d, degenerate = ratios.d, ratios.degenerate
        assert not degenerate.any()
        assert np.allclose(d[:, 3], t_star / (1.0 - t_star), rtol=1e-9)


def test_remark4_parameter_is_the_nearest_point_of_r():
    rng = np.random.default_rng(4)
    q0, q1, u0, u1 = _random_data(rng, 40)
    r = c1_cubic_ctrl(q0, q1, u0, u1)
    target = _unit(rng.normal(size=(40, 4)))
    t = remark4_parameter(r, target)
    dense = np.linspace(0.05, 0.95, 20001)
    dist = np.linalg.norm(np.einsum('kj,sjd->skd', bernstein_basis(3, dense), r)
                          - target[:, None], axis=-1)
    at_t = np.linalg.norm(np.einsum('sj,sjd->sd', bernstein_basis(3, t), r) - target, axis=1)
    assert np.all(at_t <= dist.min(axis=1) + 1e-12)
    assert np.all((t >= 0.05) & (t <= 0.95))


def test_collinear_pair_is_g1_and_keeps_planar_rotations():
    # Rotation about z: every quaternion in the (w, z) plane, A singular.
    angles = np.array([[0.0, 0.5, 1.1], [0.2, 0.25, 0.4]])
    q = np.stack([np.cos(angles / 2), 0 * angles, 0 * angles, np.sin(angles / 2)], axis=-1)
    u = 0.5 * np.stack([-np.sin(angles / 2), 0 * angles, 0 * angles, np.cos(angles / 2)], -1)
    u0, u1 = u[:, 0] * 0.5, u[:, 2] * 0.6
    degenerate = theorem2_ratios(q[:, 0], q[:, 1], q[:, 2], u0, u1).degenerate
    assert degenerate.all()
    ctrl, phi_a = collinear_pair(q[:, 0], q[:, 2], u0, u1, np.ones((2, 2)), q[:, 1])
    d0_end = 2 * (ctrl[:, 0, 2] - ctrl[:, 0, 1])
    d1_start = 2 * (ctrl[:, 1, 1] - ctrl[:, 1, 0])
    assert np.allclose(d0_end, phi_a[:, None] * d1_start, atol=1e-14) and np.all(phi_a > 0)
    qa = _unit(ctrl[:, 0, 2])
    assert np.allclose(np.abs(np.sum(qa * q[:, 1], axis=1)), 1.0, atol=1e-14)


@pytest.mark.parametrize('inserted', ['auto', 'keyframes'])
def test_paper_example_interpolates_is_g1_and_has_degree_4(inserted):
    times, c, q, herm = paper_example.keyframes(1.0)
    motion = interpolate_motion(c, q, times=times, hermite=herm, scheme='g1',
                                g1_inserted=inserted)
    n = len(times) - 1
    if inserted == 'auto':
        assert len(motion.segments) == 2 * n
        assert np.array_equal(motion.knots[::2], times)
        assert np.all(np.isnan(motion.knot_data.dq[1::2]))
    else:
        assert len(motion.segments) == n and np.array_equal(motion.knots, times)
    assert not motion.report.warnings and not len(motion.report.fallback_segments)
    _assert_passes_keyframes(motion, times, c, q)
    report = _assert_g1(motion)
    # G1, not G2: the curvature vector does jump, so the checks above are not vacuous.
    assert report.curvature_jump.max() > 1e-3
    seg = motion.segments
    assert set(seg.scheme) == {'g1'} and set(seg.degree) == {4}
    assert np.all(seg.phi[::2, 0] == 1.0) and np.all(seg.phi[1::2, :2] == 1.0)
    assert np.all(seg.phi[::2, 1] > 0.0)
    assert_point_bezier(motion, POINTS[1], 4, np.linspace(0.0, 1.0, 9), 1e-12)


def test_auto_inserted_points_follow_remark4_with_the_geodesic_midpoint():
    times, c, q, herm = paper_example.keyframes(0.5)
    motion = interpolate_motion(c, q, times=times, hermite=herm, scheme='g1')
    kd = motion.knot_data
    q0, q1, qa = kd.q[:-1:2], kd.q[2::2], kd.q[1::2]
    h = kd.knots[2::2] - kd.knots[:-1:2]
    r = c1_cubic_ctrl(q0, q1, h[:, None] * kd.dq[:-1:2], h[:, None] * kd.dq[2::2])
    t_star = (kd.knots[1::2] - kd.knots[:-1:2]) / h
    assert np.allclose(t_star, remark4_parameter(r, _unit(q0 + q1)))
    on_r = _unit(np.einsum('sj,sjd->sd', bernstein_basis(3, t_star), r))
    assert np.allclose(qa, on_r, atol=1e-14)


def test_remark4_replaces_an_inserted_keyframe_with_d4_below_zero():
    times, c, q, herm = paper_example.keyframes(1.0)
    c, q = c[:3], q[:3]
    u = np.array(herm.U[:3])
    # Reversing the end velocity reverses the sign of D_4 = det(..U0) / det(..U1).
    u[2] = -u[2]
    herm = HermiteData(T=herm.T[:3], F=herm.F[:3], U=u, V=herm.V[:3])
    kwargs = {'times': times[:3], 'hermite': herm, 'scheme': 'g1', 'g1_inserted': 'keyframes'}
    motion = interpolate_motion(c, q, **kwargs)
    (warning,) = motion.report.warnings
    assert warning.startswith('keyframe 1:') and 'Remark 4' in warning
    kd = motion.knot_data
    u0, u1 = kd.dq[0] * (times[1] - times[0]), kd.dq[2] * (times[2] - times[1])
    keyframe = _unit(xyzw_to_wxyz(q[1]))
    d_keyframe = theorem2_ratios(kd.q[:1], keyframe[None], kd.q[2:], u0[None], u1[None]).d
    d_used = theorem2_ratios(kd.q[:1], kd.q[1:2], kd.q[2:], u0[None], u1[None]).d
    assert d_keyframe[0, 3] < 0.0 < d_used[0, 3]
    _assert_g1(motion)
    pos, _ = motion.evaluate(times[:3])
    assert np.allclose(pos, c, atol=1e-12)


def test_timed_nonuniform_knots():
    rng = np.random.default_rng(5)
    times, c, q, herm = paper_example.keyframes(0.5)
    inner = np.r_[0, np.ones(len(times) - 2), 0]
    jitter = times + rng.uniform(-0.15, 0.15, len(times)) * inner
    for inserted in ('auto', 'keyframes'):
        motion = interpolate_motion(c, q, times=jitter, hermite=herm, scheme='g1',
                                    g1_inserted=inserted)
        _assert_passes_keyframes(motion, jitter, c, q)
        _assert_g1(motion)


def test_rotation_walks_with_estimated_data():
    rng = np.random.default_rng(11)
    warned = shaped = 0
    for _ in range(8):
        quat, pos = rotation_walk(rng, 21)
        for inserted in ('auto', 'keyframes'):
            motion = interpolate_motion(pos, quat, scheme='g1', g1_inserted=inserted,
                                        estimation='quartic')
            _, p, r = motion.sample(8)
            assert np.all(np.isfinite(p)) and np.all(np.isfinite(r))
            _assert_g1(motion, tol=1e-8)
            seg = motion.segments
            if inserted == 'auto':
                _assert_passes_keyframes(motion, np.arange(21.0), pos, quat, tol=1e-10)
                assert np.all(seg.excursion <= seg.excursion_bound)
            else:
                warned += len(motion.report.warnings)
                shaped += np.sum(seg.fallback_reason == 'shape')
    # Rough data: Remark 4's replacement and the shape remedy were both exercised.
    assert warned > 0 and shaped > 0


def _yaw_cases():
    s = np.linspace(0.0, 2.0, 9)
    rng = np.random.default_rng(6)
    pos = np.stack([s, np.sin(s), 0.2 * s], axis=1)
    yaw = Rotation.from_euler('z', 1.3 * s[:, None]).as_quat()
    constant = np.tile([0.1, 0.2, 0.3, 0.9], (9, 1))
    return {'yaw': (pos, yaw), 'constant': (pos, constant),
            'yaw_noise': (pos + 1e-9 * rng.normal(size=pos.shape),
                          yaw + 1e-9 * rng.normal(size=yaw.shape))}


@pytest.mark.parametrize('name', sorted(_yaw_cases()))
@pytest.mark.parametrize('inserted', ['auto', 'keyframes'])
def test_degenerate_motions(name, inserted):
    pos, quat = _yaw_cases()[name]
    motion = interpolate_motion(pos, quat, scheme='g1', g1_inserted=inserted)
    _, p, r = motion.sample(16)
    assert np.all(np.isfinite(p)) and np.all(np.isfinite(r))
    assert set(motion.segments.fallback_reason) == {'degenerate'}
    # On one fixed axis the inserted keyframes keep their rotations; noise moves them by
    # about its own size.
    _assert_passes_keyframes(motion, np.arange(9.0), pos, quat, tol=1e-12)
    assert all('degenerate' in w for w in motion.report.warnings)
    _assert_g1(motion, tol=1e-8)


def test_shape_parameters_per_interval():
    times, c, q, herm = paper_example.keyframes(1.0)
    base = interpolate_motion(c, q, times=times, hermite=herm, scheme='g1')
    phi = np.tile([2.0, 0.5], (8, 1))
    phi[3] = [1.0, 1.0]
    motion = interpolate_motion(c, q, times=times, hermite=herm, scheme='g1', g1_phi=phi)
    assert np.array_equal(motion.segments.phi[::2, 0], phi[:, 0])
    assert np.array_equal(motion.segments.phi[1::2, 1], phi[:, 1])
    u = np.linspace(3.0, 4.0, 11)
    assert np.allclose(motion.evaluate(u)[0], base.evaluate(u)[0], atol=1e-12)
    assert not np.allclose(motion.evaluate(times[:3] + 0.5)[0], base.evaluate(times[:3] + 0.5)[0])
    _assert_g1(motion)
    both = interpolate_motion(c, q, times=times, hermite=herm, scheme='g1', g1_phi=[2.0, 0.5])
    assert np.allclose(both.segments.phi[::2, 0], 2.0)


POS = paper_example.keyframes(1.0)[1]
QUAT = paper_example.keyframes(1.0)[2]


@pytest.mark.parametrize('kwargs, match', [
    ({'scheme': 'g2', 'g1_phi': [1.0, 1.0]}, "g1_phi applies to scheme='g1' only"),
    ({'scheme': 'c2', 'g1_inserted': 'auto'}, "g1_inserted applies to scheme='g1' only"),
    ({'scheme': 'g1', 'g1_inserted': 'every_other'}, 'g1_inserted must be one of'),
    ({'scheme': 'g1', 'g1_phi': 'ab'}, 'g1_phi must be a numeric array'),
    ({'scheme': 'g1', 'g1_phi': [1.0, 2.0, 3.0]}, r'g1_phi must have shape \(2,\) or \(8, 2\)'),
    ({'scheme': 'g1', 'g1_phi': np.ones((4, 2)), 'g1_inserted': 'auto'},
     r'g1_phi must have shape \(2,\) or \(8, 2\)'),
    ({'scheme': 'g1', 'g1_phi': [1.0, 0.0]}, 'g1_phi must be finite and positive'),
    ({'scheme': 'g1', 'g1_phi': [np.nan, 1.0]}, 'g1_phi must be finite and positive'),
])
def test_rejected_g1_options(kwargs, match):
    with pytest.raises(MotionInputError, match=match):
        interpolate_motion(POS, QUAT, **kwargs)


def test_keyframe_insertion_needs_an_odd_number_of_keyframes():
    with pytest.raises(MotionInputError, match=r"g1_inserted='keyframes' needs an odd number"):
        interpolate_motion(POS[:4], QUAT[:4], scheme='g1', g1_inserted='keyframes')
    # Four intervals of the paper's nine keyframes: phi per interval has that many rows.
    motion = interpolate_motion(POS, QUAT, scheme='g1', g1_inserted='keyframes',
                                g1_phi=np.ones((4, 2)))
    assert len(motion.segments) == 8
