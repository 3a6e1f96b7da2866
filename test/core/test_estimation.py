"""
Keyframes alone: derivative estimation by local quartic fits, timed keyframes, input sanity.

Accuracy is measured as in the paper's Section 8 (doc/theory.md, section 14) on the paper's
example sampled from keyframes only.
"""

from core_checks import assert_g2, assert_interpolates, rotation_walk
import numpy as np
import pytest
from ratmotion_ros.core import HermiteData, interpolate_motion
from ratmotion_ros.core import paper_example
from ratmotion_ros.core.estimation.quartic import local_polynomial_derivatives
from ratmotion_ros.core.maths.quaternion import unit_curve_derivatives
from ratmotion_ros.tools.analysis import parametric_distance
from scipy.interpolate import CubicSpline
from scipy.spatial.transform import Rotation, RotationSpline

P_HAT = np.array([0.05, -0.05, 0.05])


class _ScipyMotion:
    """RotationSpline plus CubicSpline through the same keyframes, sampled like a motion."""

    def __init__(self, times, positions, quat_xyzw):
        self.knots = times
        self._rot = RotationSpline(times, Rotation.from_quat(quat_xyzw))
        self._pos = CubicSpline(times, positions)

    def sample(self, samples_per_segment):
        u = np.linspace(self.knots[0], self.knots[-1],
                        (len(self.knots) - 1) * samples_per_segment + 1)
        return u, self._pos(u), self._rot(u).as_quat()


def _distance(h, jitter=None):
    times, c, q, _ = paper_example.keyframes(h)
    if jitter is not None:
        times = times + jitter * h
        c, q = paper_example.position(times)[0], paper_example.quaternion(times)[0]
    motion = interpolate_motion(c, q, times=times)
    return parametric_distance(motion, paper_example.pose, P_HAT, 16), (times, c, q)


@pytest.mark.parametrize('uniform', [False, True])
@pytest.mark.parametrize('n_pts', [2, 3, 4, 5, 9])
def test_local_fits_are_exact_on_polynomials_they_can_hold(n_pts, uniform):
    rng = np.random.default_rng(n_pts)
    knots = 0.5 * np.arange(n_pts) if uniform else np.cumsum(rng.uniform(0.2, 1.5, n_pts))
    degree = min(4, n_pts - 1)
    coeffs = rng.normal(size=(degree + 1, 2))
    values = np.stack([np.polyval(coeffs[:, j], knots) for j in range(2)], axis=1)
    first, second = local_polynomial_derivatives(knots, values)
    d1 = np.stack([np.polyval(np.polyder(coeffs[:, j]), knots) for j in range(2)], axis=1)
    d2 = np.stack([np.polyval(np.polyder(coeffs[:, j], 2), knots) for j in range(2)], axis=1)
    assert np.allclose(first, d1, atol=1e-9)
    assert np.allclose(second, d2, atol=1e-8)


def test_decay_exponent_at_least_4_from_keyframes_alone():
    hs = np.array([1 / 8, 1 / 16, 1 / 32])
    d = np.array([_distance(h)[0] for h in hs])
    slope = np.polyfit(np.log2(hs), np.log2(d), 1)[0]
    assert slope >= 4.0, (d, slope)
    assert np.all(np.log2(d[:-1] / d[1:]) >= 4.0), d


def test_fifty_times_closer_than_scipy_splines():
    d, (times, c, q) = _distance(1 / 16)
    baseline = parametric_distance(_ScipyMotion(times, c, q), paper_example.pose, P_HAT, 16)
    assert baseline / d >= 50.0, (d, baseline)


def test_jittered_knots_keep_accuracy():
    rng = np.random.default_rng(2)
    for h in (1 / 8, 1 / 16):
        uniform = _distance(h)[0]
        n = len(paper_example.keyframes(h)[0])
        jitter = np.r_[0.0, rng.uniform(-0.3, 0.3, n - 2), 0.0]
        jittered, (times, _, _) = _distance(h, jitter)
        assert np.min(np.diff(times)) < 0.8 * h
        assert jittered < 10.0 * uniform, (h, uniform, jittered)


def test_quaternion_signs_do_not_matter():
    times, c, q, _ = paper_example.keyframes(0.5)
    signs = np.where(np.random.default_rng(1).random(len(q)) < 0.5, -1.0, 1.0)
    a = interpolate_motion(c, q, times=times).sample(9)
    b = interpolate_motion(c, q * signs[:, None], times=times).sample(9)
    for x, y in zip(a, b):
        assert np.allclose(x, y, atol=1e-12)


@pytest.mark.parametrize('n_knots', [2, 3, 4, 5])
def test_few_keyframes(n_knots):
    times, c, q, _ = paper_example.keyframes(1.0, t_end=n_knots - 1.0)
    motion = interpolate_motion(c, q, times=times)
    u, p, r = motion.sample(10)
    assert np.all(np.isfinite(p)) and np.all(np.isfinite(r))
    assert_interpolates(motion, c, q)
    if n_knots > 2:
        assert_g2(motion, tol=1e-6)


def test_partial_hermite_data_is_completed_by_estimation():
    times, c, q, herm = paper_example.keyframes(0.5)
    t_est, f_est = local_polynomial_derivatives(times, c)
    partial = interpolate_motion(c, q, times=times, hermite=HermiteData(U=herm.U, V=herm.V))
    full = interpolate_motion(c, q, times=times,
                              hermite=HermiteData(T=t_est, F=f_est, U=herm.U, V=herm.V))
    only_t = interpolate_motion(c, q, times=times, hermite=HermiteData(T=t_est, U=herm.U,
                                                                       V=herm.V))
    for x, y, z in zip(partial.sample(5), full.sample(5), only_t.sample(5)):
        assert np.array_equal(x, y) and np.array_equal(x, z)
    assert not np.allclose(partial.sample(5)[2], interpolate_motion(c, q, times=times)
                           .sample(5)[2], atol=1e-9)


def test_timed_keyframes_use_the_time_parameter():
    times, c, q, _ = paper_example.keyframes(0.25)
    stamps = 100.0 + 0.5 * times
    motion = interpolate_motion(c, q, times=stamps)
    assert np.array_equal(motion.knots, stamps)
    # Same geometry as the untimed knots 0..N: estimation and scaling are affine-invariant.
    _, p0, q0 = interpolate_motion(c, q).sample(6)
    _, p1, q1 = motion.sample(6)
    assert np.allclose(p0, p1, atol=1e-9) and np.allclose(q0, q1, atol=1e-12)


def test_rotation_walks_from_keyframes_alone_pass_every_keyframe():
    rng = np.random.default_rng(21)
    for _ in range(5):
        quat, pos = rotation_walk(rng, 40)
        times = np.cumsum(rng.uniform(0.5, 1.5, 40))
        motion = interpolate_motion(pos, quat, times=times)
        assert np.all(np.isfinite(motion.sample(6)[1]))
        assert_interpolates(motion, pos, quat)


def test_quaternion_derivatives_of_any_representative_curve_give_one_motion():
    times, c, q, herm = paper_example.keyframes(0.5)
    unit, d_unit, dd_unit = unit_curve_derivatives(q, herm.U, herm.V)
    for fields in ({'U': herm.U}, {'U': herm.U, 'V': herm.V}):
        raw = interpolate_motion(c, q, times=times, hermite=HermiteData(**fields))
        unit_fields = {'U': d_unit, 'V': dd_unit}
        converted = interpolate_motion(c, unit, times=times, hermite=HermiteData(
            **{name: unit_fields[name] for name in fields}))
        for x, y in zip(raw.sample(5), converted.sample(5)):
            assert np.allclose(x, y, atol=1e-12)
    # V alone cannot be converted without U: it is scaled with its quaternion.
    scaled = interpolate_motion(c, 3.0 * q, times=times, hermite=HermiteData(V=3.0 * herm.V))
    plain = interpolate_motion(c, q, times=times, hermite=HermiteData(V=herm.V))
    for x, y in zip(scaled.sample(5), plain.sample(5)):
        assert np.allclose(x, y, atol=1e-12)
