"""``estimation=``: quartic fits, spline data, and the per-motion choice of ``'auto'``."""

import numpy as np
import pytest
from ratmotion_ros.core import interpolate_motion, interpolate_motions, MotionInputError
from ratmotion_ros.core import paper_example, sample_motions
from scipy.interpolate import CubicSpline
from scipy.spatial.transform import Rotation, RotationSpline

P_HAT = np.array([0.05, -0.05, 0.05])


@pytest.mark.parametrize('options, match', [
    ({'estimation': 'cubic'}, "estimation must be one of .*got 'cubic'"),
    ({'estimation': None}, 'estimation must be one of'),
    ({'time_law': 'yes'}, "time_law must be True or False, got 'yes'"),
    ({'time_law': 1}, 'time_law must be True or False'),
])
def test_rejected_options(options, match):
    times, c, q, _ = paper_example.keyframes(1.0)
    with pytest.raises(MotionInputError, match=match):
        interpolate_motion(c, q, times=times, **options)
    with pytest.raises(MotionInputError, match=match):
        interpolate_motions([(c, q, times)], **options)
    with pytest.raises(MotionInputError, match=match):
        sample_motions([(c, q, times)], 4, **options)


def _point_error(h, estimation):
    """Largest error of a body point's trajectory from keyframes alone, and scipy's."""
    times, c, q, _ = paper_example.keyframes(h)
    motion = interpolate_motion(c, q, times=times, estimation=estimation)
    u = np.linspace(0.0, 8.0, 4001)
    position, quat_xyzw = paper_example.pose(u)
    truth = position + Rotation.from_quat(quat_xyzw).apply(P_HAT)
    ours = np.max(np.linalg.norm(motion.point(P_HAT, u) - truth, axis=1))
    scipy = (CubicSpline(times, c)(u)
             + RotationSpline(times, Rotation.from_quat(q))(u).apply(P_HAT))
    return ours, np.max(np.linalg.norm(scipy - truth, axis=1)), motion


def test_auto_keeps_the_quartic_fits_on_smooth_keyframes():
    hs = np.array([1 / 8, 1 / 16, 1 / 32])
    errors = []
    for h in hs:
        ours, scipy, motion = _point_error(h, 'auto')
        assert set(motion.report.estimation) == {'quartic'}
        quartic, _, _ = _point_error(h, 'quartic')
        assert ours == quartic
        errors.append(ours)
        if h == 1 / 16:
            assert scipy / ours >= 50.0, (ours, scipy)
    assert np.all(np.log2(np.array(errors[:-1]) / errors[1:]) >= 4.0), errors


def test_auto_takes_spline_data_where_the_quartic_fits_disagree():
    # At h = 1 the fits are too coarse for the G2 solve to keep phi near the identity.
    _, _, motion = _point_error(1.0, 'auto')
    assert set(motion.report.estimation) == {'spline'}
    spline = interpolate_motion(*paper_example.keyframes(1.0)[1:3],
                                times=paper_example.keyframes(1.0)[0], estimation='spline')
    u = np.linspace(0.0, 8.0, 101)
    for a, b in zip(motion.evaluate(u), spline.evaluate(u)):
        assert np.array_equal(a, b)


def test_spline_positions_are_scipy_cubic_spline():
    rng = np.random.default_rng(4)
    times = np.cumsum(rng.uniform(0.1, 1.0, 30))
    c = rng.normal(size=(30, 3))
    q = Rotation.from_rotvec(np.cumsum(rng.normal(0.0, 0.1, (30, 3)), axis=0)).as_quat()
    motion = interpolate_motion(c, q, times=times, estimation='spline', scheme='c2')
    spline = CubicSpline(times, c)
    for order in (1, 2):
        derivatives = motion.point(np.zeros(3), times, order)
        assert np.allclose(derivatives, spline(times, order), rtol=0.0, atol=1e-9)
    v, omega = motion.velocity(times)
    assert np.allclose(v, spline(times, 1), rtol=0.0, atol=1e-9)
    rates = RotationSpline(times, Rotation.from_quat(q))(times, 1)
    # scipy's rates are in the body frame; ours in the world frame.
    assert np.allclose(omega, Rotation.from_quat(q).apply(rates), rtol=0.0, atol=1e-8)
