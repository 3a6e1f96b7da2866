"""The C2 Hermite motion of degree 10 (the paper's Fig. 6 baseline): continuity, degree, order."""

from core_checks import assert_point_bezier, rotation_walk
import numpy as np
from ratmotion_ros.core import interpolate_motion, paper_example
from ratmotion_ros.core.knot_data import KnotData
from ratmotion_ros.core.maths.bezier import end_derivatives
from ratmotion_ros.core.schemes.c2_quintic import build_c2
from ratmotion_ros.tools.analysis import continuity_report, parametric_distance

# The origin and the unit axes: C2 trajectories of these make c and R, hence the motion, C2.
POINTS = np.vstack([np.zeros(3), np.eye(3), [[0.3, -0.2, 0.5]]])


def _assert_c2(motion, rtol=1e-11):
    report = continuity_report(motion, POINTS)
    _, pos, _ = motion.sample(4)
    size = max(1.0, np.abs(pos).max())
    assert report.position_jump.max() < rtol * size
    # Derivative scales of the motion itself, from the right-hand limits at the knots.
    for jump, order in ((report.velocity_jump, 1), (report.acceleration_jump, 2)):
        scale = max(1.0, max(np.abs(motion.point(p, motion.knots[1:-1], order)).max()
                             for p in POINTS))
        assert jump.max() < rtol * scale, (order, jump.max(), scale)
    assert report.tangent_jump.max() < rtol * 10 and report.curvature_jump.max() < 1e-9
    return report


def test_paper_example_is_c2_at_every_knot():
    times, c, q, herm = paper_example.keyframes(0.5)
    motion = interpolate_motion(c, q, times=times, hermite=herm, scheme='c2')
    report = _assert_c2(motion)
    assert np.array_equal(report.knots, np.arange(1, len(times) - 1))
    assert set(motion.segments.scheme) == {'c2'} and set(motion.segments.degree) == {10}
    pos, _ = motion.evaluate(times)
    assert np.allclose(pos, c, atol=1e-12)


def test_estimated_data_on_rotation_walks_is_c2():
    rng = np.random.default_rng(8)
    for _ in range(4):
        quat, pos = rotation_walk(rng, 15)
        motion = interpolate_motion(pos, quat, times=np.cumsum(rng.uniform(0.5, 2.0, 15)),
                                    scheme='c2')
        _assert_c2(motion, rtol=1e-10)


def test_quaternion_is_c2_and_meets_the_data():
    rng = np.random.default_rng(9)
    n = 7
    knots = np.cumsum(rng.uniform(0.3, 1.5, n))
    q = rng.normal(size=(n, 4))
    q /= np.linalg.norm(q, axis=1, keepdims=True)
    kd = KnotData(knots=knots, c=rng.normal(size=(n, 3)), dc=rng.normal(size=(n, 3)),
                  ddc=rng.normal(size=(n, 3)), q=q, dq=rng.normal(size=(n, 4)),
                  ddq=rng.normal(size=(n, 4)), active=np.ones(n - 1, dtype=bool))
    build = build_c2(kd)
    (group,), table = build.groups, build.table
    assert np.array_equal(group.index, np.arange(n - 1)) and group.q_ctrl.shape[1:] == (6, 4)
    h = np.diff(knots)[:, None, None]
    # Derivatives in u: the local parameter's by h^k.
    ends = end_derivatives(group.q_ctrl) / h[..., None] ** np.arange(3)[:, None]
    data = np.stack([q, kd.dq, kd.ddq], axis=1)
    assert np.allclose(ends[:, 0], data[:-1], atol=1e-12)
    assert np.allclose(ends[:, 1], data[1:], atol=1e-12)
    assert np.all(table.degree == 10) and np.all(table.phi[:, :2] == 1.0)


def test_point_bezier_has_degree_10():
    times, c, q, herm = paper_example.keyframes(1.0)
    motion = interpolate_motion(c, q, times=times, hermite=herm, scheme='c2')
    assert_point_bezier(motion, POINTS[4], 10, np.linspace(0.0, 1.0, 7), 1e-11)


def test_order_six_on_derivatives_of_the_unit_curve():
    distances = []
    for h in (0.5, 0.25, 0.125):
        times, c, q, herm = paper_example.keyframes(h)
        # Raw derivatives of the non-unit q: the core converts them to the unit curve's.
        motion = interpolate_motion(c, q, times=times, scheme='c2', hermite=herm)
        distances.append(parametric_distance(motion, paper_example.pose,
                                             [0.05, -0.05, 0.05], 16))
    exponents = np.log2(np.array(distances[:-1]) / distances[1:])
    # Measured 4.82 and 5.47 (approaching 6 as for G2's Table 1).
    assert np.all(exponents > 4.5), exponents
