"""The G2 sextic scheme: the paper's Table 1, continuity, closed form, export, robustness."""

from math import comb

from core_checks import assert_g2, assert_interpolates, g2_parameters, rotation_walk
from core_checks import solved_segments
from kernel_references import theorem5_holds
import numpy as np
import pytest
from ratmotion_ros.core import HermiteData, interpolate_motion
from ratmotion_ros.core import paper_example
from ratmotion_ros.core.schemes.g2.cubic import g2_cubic_ctrl
from ratmotion_ros.core.schemes.g2.perturbation import RULES
from ratmotion_ros.tools.analysis import parametric_distance
from scipy.optimize import root
from scipy.spatial.transform import Rotation, Slerp

P_HAT = np.array([0.05, -0.05, 0.05])


def _table1(times_scale=1.0):
    rows = []
    for h, published in paper_example.TABLE1:
        times, c, q, herm = paper_example.keyframes(h)
        # Knots in another unit (e.g. seconds at another rate): derivatives by the chain rule.
        s = times_scale
        herm = HermiteData(T=herm.T / s, F=herm.F / s ** 2, U=herm.U / s, V=herm.V / s ** 2)
        motion = interpolate_motion(c, q, times=times * s, hermite=herm)

        def reference(u):
            return paper_example.pose(u / s)

        rows.append((h, published, parametric_distance(motion, reference, P_HAT, 24)))
    return rows


@pytest.mark.parametrize('times_scale', [1.0, 2.5])
def test_table1(times_scale):
    rows = _table1(times_scale)
    for h, published, measured in rows:
        assert abs(measured / published - 1.0) < 0.15, (h, published, measured)
    for (h0, p0, m0), (h1, p1, m1) in zip(rows, rows[1:]):
        expected = np.log2(p0 / p1)
        assert abs(np.log2(m0 / m1) - expected) < 0.15, (h1, expected, np.log2(m0 / m1))


def test_default_knots_with_derivatives_in_index():
    """Untimed input: derivatives are with respect to the keyframe index (h = 1/4 here)."""
    h = 0.25
    times, c, q, herm = paper_example.keyframes(h)
    herm_index = HermiteData(T=herm.T * h, F=herm.F * h ** 2, U=herm.U * h, V=herm.V * h ** 2)
    timed = interpolate_motion(c, q, times=times, hermite=herm)
    index = interpolate_motion(c, q, hermite=herm_index)
    _, p_timed, q_timed = timed.sample(7)
    _, p_index, q_index = index.sample(7)
    assert np.allclose(p_timed, p_index, atol=1e-10)
    assert np.allclose(q_timed, q_index, atol=1e-12)


def _random_solvable(rng, count):
    found = []
    while len(found) < count:
        q0, q1 = rng.normal(size=(2, 4))
        q0, q1 = q0 / np.linalg.norm(q0), q1 / np.linalg.norm(q1)
        u0, u1, v0, v1 = rng.normal(size=(4, 4))
        data = [x[None] for x in (q0, q1, u0, u1, v0, v1)]
        ratios = solved_segments(*data).ratios
        if theorem5_holds(ratios.degenerate, ratios.d)[0]:
            found.append(data)
    return found


def test_closed_form_matches_direct_solve_of_22():
    rng = np.random.default_rng(7)
    for q0, q1, u0, u1, v0, v1 in _random_solvable(rng, 20):
        phi1, lam1, phi2, lam2 = g2_parameters(solved_segments(q0, q1, u0, u1, v0, v1))
        ctrl = g2_cubic_ctrl(q0, q1, u0, u1, phi1, lam1)[0]

        def equations(x):
            b1, b2 = x[:4], x[4:8]
            p1, l1, p2, l2 = x[8:10], x[10:12], x[12:14], x[14:16]
            b = [q0[0], b1, b2, q1[0]]
            q, u, v = (q0[0], q1[0]), (u0[0], u1[0]), (v0[0], v1[0])
            res = [3 * (b[1] - b[0]) - l1[0] * q[0] - p1[0] * u[0],
                   3 * (b[3] - b[2]) - l1[1] * q[1] - p1[1] * u[1]]
            for i in (0, 1):
                second = 6 * (b[i + 2] - 2 * b[i + 1] + b[i])
                res.append(second - l2[i] * q[i] - (2 * l1[i] * p1[i] + p2[i]) * u[i]
                           - p1[i] ** 2 * v[i])
            return np.concatenate(res)

        # Start from the closed form moved away, so the solver has work to do; (22) also has
        # solutions with phi' = 0 (no regular reparameterization), which are not wanted.
        x0 = np.concatenate([ctrl[1], ctrl[2], phi1[0], lam1[0], phi2[0], lam2[0]])
        sol = root(equations, x0 * (1.0 + 0.05 * rng.normal(size=16)), tol=1e-12)
        assert sol.success and np.max(np.abs(equations(sol.x))) < 1e-10
        assert np.all(sol.x[8:10] > 0.0), sol.x[8:10]
        assert np.allclose(sol.x, x0, atol=1e-8 * max(1.0, np.abs(x0).max()))
        assert np.max(np.abs(equations(x0))) < 1e-10


def _random_hermite(rng, n_knots):
    quat, pos = rotation_walk(rng, n_knots, step=0.3)
    herm = HermiteData(T=rng.normal(size=(n_knots, 3)), F=rng.normal(size=(n_knots, 3)),
                       U=0.3 * rng.normal(size=(n_knots, 4)),
                       V=0.3 * rng.normal(size=(n_knots, 4)))
    return pos, quat, herm


def test_interpolation_and_g2_on_random_data():
    rng = np.random.default_rng(3)
    perturbed = 0
    for _ in range(10):
        pos, quat, herm = _random_hermite(rng, 12)
        motion = interpolate_motion(pos, quat, hermite=herm)
        perturbed += len(motion.perturbed_knots)
        assert_interpolates(motion, pos, quat)
        assert_g2(motion)
    # Random data violate Theorem 5's conditions often: the perturbed path was exercised.
    assert perturbed > 0


def test_g2_with_timed_nonuniform_knots():
    rng = np.random.default_rng(4)
    times, c, q, herm = paper_example.keyframes(0.5)
    jitter = times + rng.uniform(-0.15, 0.15, len(times)) * np.r_[0, np.ones(len(times) - 2), 0]
    motion = interpolate_motion(c, q, times=jitter, hermite=herm)
    assert_interpolates(motion, c, q)
    assert_g2(motion)


def test_point_bezier_matches_point_and_has_degree_6():
    times, c, q, herm = paper_example.keyframes(0.5)
    # point_bezier is in the raw parameter, as the motion without its time law.
    motion = interpolate_motion(c, q, times=times, hermite=herm, time_law=False)
    t = np.linspace(0.0, 1.0, 11)
    basis = np.array([[comb(6, j) * x ** j * (1 - x) ** (6 - j) for j in range(7)] for x in t])
    for p_hat in ([0.0, 0.0, 0.0], [1.0, -2.0, 0.5]):
        pieces = motion.point_bezier(p_hat)
        assert len(pieces) == len(motion.segments)
        for i, ctrl in enumerate(pieces):
            assert ctrl.shape == (7, 4)
            hom = basis @ ctrl
            u = motion.knots[i] + t * (motion.knots[i + 1] - motion.knots[i])
            expected = motion.point_on_segment(p_hat, np.full(len(t), i), t)
            assert np.max(np.abs(hom[:, :3] / hom[:, 3:] - expected)) < 1e-12
            assert np.allclose(motion.point(p_hat, u[:-1]), expected[:-1], atol=1e-12)


def test_rotation_walks_stay_solvable_and_unspun():
    rng = np.random.default_rng(11)
    perturbed = guarded = 0
    rules = set()
    for _ in range(30):
        quat, pos = rotation_walk(rng, 34)
        # Local quartic fits on rough walks: the data that need Remark 6 and the guards.
        motion = interpolate_motion(pos, quat, estimation='quartic')
        seg = motion.segments
        assert set(seg.scheme) <= {'g2', 'c2_fallback'}
        # Every segment ends solvable: no cubic segment was given up for unsolvable data.
        assert 'unsolvable' not in set(seg.fallback_reason)
        assert np.all(seg.excursion <= seg.excursion_bound)
        assert np.all(seg.phi[:, :2] > 0.0)
        perturbed += len(motion.perturbed_knots)
        guarded += len(motion.report.shape_guard_segments)
        assert np.array_equal(motion.report.perturbed_knots, motion.perturbations.knots)
        rules.update(motion.perturbations.rules)
        changed = np.any(motion.perturbations.v_old_wxyz != motion.perturbations.v_new_wxyz, 1)
        assert np.all(changed)
        u, p, r = motion.sample(8)
        assert np.all(np.isfinite(p)) and np.all(np.isfinite(r))
        assert_interpolates(motion, pos, quat)
        assert_g2(motion, tol=1e-6)
        # The guard's own measure, checked independently on dense samples of the motion.
        _assert_no_spin(motion)
    assert perturbed > 0 and guarded > 0
    # Every construction of Remark 6 (and the end-knot C1 cubic) was needed on these walks.
    assert rules == set(RULES)


def test_sample_evaluate_and_point_agree_across_groups_and_blocks():
    # A rough walk gives shape-guard fallbacks (quintic segments next to cubic ones), and
    # 600 samples per segment span several evaluation blocks.
    quat, pos = rotation_walk(np.random.default_rng(3), 34)
    motion = interpolate_motion(pos, quat)
    assert 0 < len(motion.report.fallback_segments) < len(motion.segments)
    u, p, r = motion.sample(600)
    p2, r2 = motion.evaluate(u)
    assert np.allclose(p2, p, rtol=0.0, atol=1e-10)
    assert np.allclose(r2, r, rtol=0.0, atol=1e-12)
    assert np.allclose(motion.point([0.0, 0.0, 0.0], u), p, rtol=0.0, atol=1e-10)
    # Unsorted parameters give the same poses.
    order = np.random.default_rng(4).permutation(len(u))
    p3, r3 = motion.evaluate(u[order])
    assert np.array_equal(p3, p2[order]) and np.array_equal(r3, r2[order])


def test_strided_and_fortran_inputs_give_the_same_motion():
    quat, pos = rotation_walk(np.random.default_rng(6), 12)
    times = np.cumsum(np.random.default_rng(7).uniform(0.5, 1.5, len(pos)))
    motion = interpolate_motion(pos, quat, times=times)
    # Views into one pose buffer, as decoded messages give them, and column-major copies.
    poses = np.concatenate([pos, quat, times[:, None]], axis=1)
    for p, q, t in ((poses[:, :3], poses[:, 3:7], poses[:, 7]),
                    (np.asfortranarray(pos), np.asfortranarray(quat), times[::-1][::-1])):
        other = interpolate_motion(p, q, times=t)
        u = np.linspace(times[0], times[-1], 50)[::2]
        for a, b in zip(other.evaluate(u), motion.evaluate(np.ascontiguousarray(u))):
            assert np.array_equal(a, b)


def _assert_no_spin(motion):
    """Dense check of the guard: every segment stays near the slerp between its keyframes."""
    k = 64
    _, _, quat = motion.sample(k)
    quat = quat[:-1].reshape(len(motion.segments), k, 4)
    ends = motion.knot_data.q[:, [1, 2, 3, 0]]
    slerp_t = np.linspace(0.0, 1.0, 401)
    for i in range(len(motion.segments)):
        # Slerp may return either sign; the motion's sign is continuous from the start.
        path = Slerp([0.0, 1.0], Rotation.from_quat(ends[i:i + 2]))(slerp_t).as_quat()
        path *= np.sign(path @ ends[i])[:, None]
        arc = 2.0 * np.arccos(min(1.0, ends[i] @ ends[i + 1]))
        dist = 2.0 * np.arccos(np.clip(quat[i] @ path.T, -1.0, 1.0).max(axis=1)).max()
        assert dist <= max(0.5, arc) + 0.05, (i, dist, arc)


def _degenerate_cases():
    n = 9
    s = np.linspace(0.0, 2.0, n)
    rng = np.random.default_rng(5)
    pos = np.stack([s, np.sin(s), 0.2 * s], axis=1)
    yaw = Rotation.from_euler('z', 1.3 * s[:, None]).as_quat()
    general = Rotation.from_rotvec(np.stack([0.3 * s, -0.5 * s ** 2, 0.8 * s], 1)).as_quat()
    constant = np.tile([0.1, 0.2, 0.3, 0.9], (n, 1))
    cases = {'constant': (pos, constant), 'yaw': (pos, yaw),
             'in_place': (np.zeros((n, 3)) + [1.0, 2.0, 3.0], general),
             'in_place_yaw': (np.zeros((n, 3)), yaw)}
    noisy = {name + '_noise': (p + 1e-9 * rng.normal(size=p.shape),
                               q + 1e-9 * rng.normal(size=q.shape))
             for name, (p, q) in cases.items()}
    return {**cases, **noisy}


@pytest.mark.parametrize('name', sorted(_degenerate_cases()))
def test_degenerate_motions(name):
    pos, quat = _degenerate_cases()[name]
    motion = interpolate_motion(pos, quat)
    u, p, r = motion.sample(16)
    assert np.all(np.isfinite(p)) and np.all(np.isfinite(r))
    assert_interpolates(motion, pos, quat)
    seg = motion.segments
    assert np.all(seg.excursion <= seg.excursion_bound)
    if name.startswith(('constant', 'yaw', 'in_place_yaw')):
        # One fixed axis: Q, U, V span a plane, so no cubic exists; every segment says so.
        assert set(seg.fallback_reason) == {'degenerate'}
        assert set(seg.scheme) == {'c2_fallback'}
    points = [[0.5, 0.2, -0.3], [-1.0, 0.7, 0.4]]
    assert_g2(motion, points=points, tol=1e-6)


def test_c2_fallback_segments_export_degree_10():
    pos, quat = _degenerate_cases()['yaw']
    motion = interpolate_motion(pos, quat)
    pieces = motion.point_bezier([0.1, 0.2, 0.3])
    assert {c.shape for c in pieces} == {(11, 4)}
    assert motion.segments[0].degree == 10
