"""Analysis tools: third derivatives, curvature and torsion, the continuity report."""

import numpy as np
import pytest

from ratmotion_ros.core import interpolate_motion, MotionInputError, paper_example
from ratmotion_ros.tools.analysis import continuity_report, ContinuityReport, curvature_torsion
from ratmotion_ros.tools.analysis import parametric_distance

P_HAT = np.array([0.3, -0.2, 0.5])


def _g2(h=1.0):
    times, c, q, herm = paper_example.keyframes(h)
    return interpolate_motion(c, q, times=times, hermite=herm)


def test_derivatives_up_to_order_3_match_finite_differences():
    motion = _g2()
    u = np.array([0.3, 2.7, 5.5, 7.9])
    step = 1e-4
    for order in (1, 2, 3):
        exact = motion.point(P_HAT, u, order)
        fd = (motion.point(P_HAT, u + step, order - 1)
              - motion.point(P_HAT, u - step, order - 1)) / (2 * step)
        assert np.max(np.abs(exact - fd)) < 1e-6 * max(1.0, np.abs(exact).max()), order


def test_point_rejects_order_4():
    with pytest.raises(MotionInputError, match='order must be 0, 1, 2 or 3'):
        _g2().point(P_HAT, [0.5], order=4)


def test_curvature_and_torsion_match_dense_samples():
    motion = _g2()
    seg = np.array([0, 3, 6])
    t = np.array([0.4, 0.5, 0.7])
    kappa, tau = curvature_torsion(motion, P_HAT, seg, t)
    # Independent route: the Frenet formulas on central differences of positions in u.
    u = motion.knots[seg] + t * np.diff(motion.knots)[seg]
    step = 1e-3
    p = [motion.point(P_HAT, u + k * step) for k in (-2, -1, 0, 1, 2)]
    d1 = (p[3] - p[1]) / (2 * step)
    d2 = (p[3] - 2 * p[2] + p[1]) / step ** 2
    d3 = (p[4] - 2 * p[3] + 2 * p[1] - p[0]) / (2 * step ** 3)
    cross = np.cross(d1, d2)
    assert np.allclose(kappa, np.linalg.norm(cross, axis=1) / np.linalg.norm(d1, axis=1) ** 3,
                       rtol=1e-5)
    assert np.allclose(tau, np.sum(cross * d3, axis=1) / np.sum(cross ** 2, axis=1), rtol=1e-3)


def test_g2_curvature_is_continuous_and_torsion_is_not():
    motion = _g2()
    knots = np.arange(1, len(motion.segments))
    left = curvature_torsion(motion, P_HAT, knots - 1, np.ones(len(knots)))
    right = curvature_torsion(motion, P_HAT, knots, np.zeros(len(knots)))
    assert np.max(np.abs(left[0] - right[0])) < 1e-12 * left[0].max()
    assert np.max(np.abs(left[1] - right[1])) > 1e-3


def test_straight_trajectory_has_zero_curvature_and_no_torsion():
    s = np.linspace(0.0, 3.0, 6)
    positions = np.stack([s ** 2, 0 * s, 0 * s], axis=1)
    quat = np.tile([0.0, 0.0, 0.0, 1.0], (6, 1))
    motion = interpolate_motion(positions, quat)
    kappa, tau = curvature_torsion(motion, np.zeros(3), np.arange(5), np.full(5, 0.5))
    assert np.all(kappa == 0.0) and np.all(np.isnan(tau))


def test_continuity_report_fields_and_schemes():
    times, c, q, herm = paper_example.keyframes(1.0)
    points = [[0.0, 0.0, 0.0], P_HAT]
    reports = {scheme: continuity_report(
        interpolate_motion(c, q, times=times, hermite=herm, scheme=scheme, time_law=False),
        points) for scheme in ('g1', 'g2')}
    g1, g2 = reports['g1'], reports['g2']
    assert isinstance(g2, ContinuityReport)
    assert np.array_equal(g2.knots, np.arange(1, 8)) and g2.position_jump.shape == (2, 7)
    assert np.array_equal(g1.knots, np.arange(1, 16)) and g1.tangent_jump.shape == (2, 15)
    assert np.array_equal(g2.points, np.array(points))
    for report in (g1, g2):
        assert report.position_jump.max() < 1e-12 and report.tangent_jump.max() < 1e-12
        # Geometric, not parametric, continuity: the u-derivatives do jump.
        assert report.velocity_jump.max() > 1e-2
    assert g2.curvature_jump.max() < 1e-12 < 1e-3 < g1.curvature_jump.max()
    assert g2.acceleration_jump.max() > 1e-2
    # Through the time law the G2 motion is C2 in the knot parameter.
    timed = continuity_report(interpolate_motion(c, q, times=times, hermite=herm), points)
    assert timed.velocity_jump.max() < 1e-9 and timed.acceleration_jump.max() < 1e-9


def test_continuity_report_of_a_single_segment_is_empty():
    motion = interpolate_motion([[0.0, 0.0, 0.0], [1.0, 0.0, 0.0]],
                                [[0.0, 0.0, 0.0, 1.0], [0.0, 0.0, 0.3, 0.95]])
    report = continuity_report(motion, [P_HAT])
    assert report.knots.shape == (0,) and report.curvature_jump.shape == (1, 0)


@pytest.mark.parametrize('points, match', [
    ([[0.0, 0.0]], r'points must be a finite \(P, 3\) array, got shape \(1, 2\)'),
    ([0.0, 0.0, 0.0], r'points must be a finite \(P, 3\) array, got shape \(3,\)'),
    ([[0.0, np.nan, 0.0]], r'points must be a finite \(P, 3\) array'),
    ([['a', 'b', 'c']], 'points must be a numeric array'),
])
def test_continuity_report_rejects_bad_points(points, match):
    with pytest.raises(MotionInputError, match=match):
        continuity_report(_g2(), points)


def test_parametric_distance_reports_a_foot_point_search_that_does_not_settle():
    times, c, q, herm = paper_example.keyframes(1.0)
    motion = interpolate_motion(c, q, times=times, hermite=herm)

    def oscillating(s):
        positions, quat_xyzw = paper_example.pose(s)
        return positions + np.stack([50.0 * np.sin(700.0 * s), 0 * s, 0 * s], axis=-1), quat_xyzw

    assert parametric_distance(motion, paper_example.pose, [0.0, 0.0, 0.0], 8) < 1e-2
    with pytest.raises(MotionInputError, match='foot-point iteration did not converge'):
        parametric_distance(motion, oscillating, [0.0, 0.0, 0.0], 8)
