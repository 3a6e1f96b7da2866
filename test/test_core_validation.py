"""Every validation branch of the core's public boundary, and its independence from ROS."""

import subprocess
import sys

import numpy as np
import pytest

from ratmotion_ros.core import HermiteData, interpolate_motion, MotionInputError

POS = np.array([[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [2.0, 1.0, 0.0], [3.0, 1.0, 1.0]])
QUAT = np.array([[0.0, 0.0, 0.0, 1.0], [0.0, 0.0, 0.2, 0.98], [0.1, 0.0, 0.4, 0.9],
                 [0.2, 0.1, 0.5, 0.85]])


def _call(**changes):
    args = {'positions': POS, 'quat_xyzw': QUAT}
    args.update(changes)
    positions, quat = args.pop('positions'), args.pop('quat_xyzw')
    return interpolate_motion(positions, quat, **args)


def _with(array, index, value):
    out = np.array(array, dtype=float)
    out[index] = value
    return out


@pytest.mark.parametrize('changes, match', [
    ({'positions': POS[:, :2]}, r'positions must have shape \(N \+ 1, 3\)'),
    ({'positions': POS[0]}, 'positions must have shape'),
    ({'positions': [['a', 'b', 'c']] * 4}, 'positions must be a numeric array'),
    ({'positions': POS[:1], 'quat_xyzw': QUAT[:1]}, 'at least 2 keyframes'),
    ({'positions': _with(POS, (1, 0), np.nan)}, r'positions\[1\] contains NaN or inf'),
    ({'positions': _with(POS, (2, 2), np.inf)}, r'positions\[2\] contains NaN or inf'),
    ({'quat_xyzw': QUAT[:3]}, r'quat_xyzw must have shape \(4, 4\)'),
    ({'quat_xyzw': QUAT[:, :3]}, 'quat_xyzw must have shape'),
    ({'quat_xyzw': _with(QUAT, (0, 3), np.nan)}, r'quat_xyzw\[0\] contains NaN'),
    ({'quat_xyzw': _with(QUAT, 2, 0.0)}, r'quat_xyzw\[2\] is a zero quaternion'),
    ({'times': [0.0, 1.0, 2.0]}, r'times must have shape \(4,\)'),
    ({'times': [0.0, 1.0, 1.0, 2.0]}, r'strictly increasing: times\[1\] = 1.0'),
    ({'times': [0.0, 2.0, 1.0, 3.0]}, 'strictly increasing'),
    ({'times': [0.0, 1.0, np.nan, 3.0]}, 'times contains NaN or inf'),
    ({'times': ['a', 'b', 'c', 'd']}, 'times must be a numeric array'),
    ({'scheme': 'g3'}, 'scheme must be one of'),
    ({'hermite': {'T': None}}, 'hermite must be a HermiteData'),
    ({'hermite': HermiteData(T=np.zeros((3, 3)))}, r'hermite.T must have shape \(4, 3\)'),
    ({'hermite': HermiteData(F=np.full((4, 3), np.inf))}, r'hermite.F\[0\] contains NaN'),
    ({'hermite': HermiteData(U=np.zeros((4, 3)))}, r'hermite.U must have shape \(4, 4\)'),
    ({'hermite': HermiteData(V=_with(np.zeros((4, 4)), (3, 1), np.nan))},
     r'hermite.V\[3\] contains NaN'),
    ({'positions': _with(POS, 1, POS[0]), 'quat_xyzw': _with(QUAT, 1, -QUAT[0])},
     'keyframes 0 and 1 of positions/quat_xyzw are identical'),
])
def test_rejected_input(changes, match):
    with pytest.raises(MotionInputError, match=match):
        _call(**changes)


def test_error_type_is_a_value_error():
    assert issubclass(MotionInputError, ValueError)


def test_non_unit_quaternions_are_normalised_and_sign_free():
    plain = _call()
    scaled = _call(quat_xyzw=QUAT * np.array([[3.0], [-0.5], [2.0], [-7.0]]))
    _, p0, q0 = plain.sample(5)
    _, p1, q1 = scaled.sample(5)
    assert np.allclose(p0, p1, atol=1e-12)
    assert np.allclose(q0, q1, atol=1e-12)
    assert np.allclose(np.linalg.norm(q1, axis=1), 1.0)


def test_near_half_turn_neighbours_warn_but_do_not_fail():
    quat = QUAT.copy()
    quat[2] = [0.0, 0.0, 0.98, -0.199]
    motion = _call(quat_xyzw=quat)
    assert any('keyframes 1 and 2' in w and 'ambiguous' in w for w in motion.report.warnings)
    assert not _call().report.warnings


@pytest.mark.parametrize('call, match', [
    (lambda m: m.evaluate([[0.0]]), 'u must be a 1-D array'),
    (lambda m: m.evaluate([np.nan]), 'u contains NaN or inf'),
    (lambda m: m.evaluate([-0.1]), r'u must lie in \[0.0, 3.0\]'),
    (lambda m: m.evaluate([3.5]), 'u must lie in'),
    (lambda m: m.sample(0), 'samples_per_segment must be an integer >= 1'),
    (lambda m: m.sample(2.5), 'samples_per_segment must be an integer'),
    (lambda m: m.sample(True), 'samples_per_segment must be an integer'),
    (lambda m: m.point([0.0, 0.0], [0.5]), r'p_hat must be a finite \(3,\) vector'),
    (lambda m: m.point([0.0, 0.0, np.nan], [0.5]), 'p_hat must be a finite'),
    (lambda m: m.point([0.0, 0.0, 0.0], [0.5], order=4), 'order must be 0, 1, 2 or 3'),
    (lambda m: m.point_on_segment([0.0, 0.0, 0.0], [3], [0.5]), r'segment indices .*\[0, 2\]'),
    (lambda m: m.point_on_segment([0.0, 0.0, 0.0], [0], [1.5]), r't must lie in \[0, 1\]'),
    (lambda m: m.point_bezier([1.0]), 'p_hat must be a finite'),
])
def test_rejected_evaluation(call, match):
    with pytest.raises(MotionInputError, match=match):
        call(_call())


def test_evaluation_shapes_and_sample_layout():
    motion = _call(times=[0.0, 0.5, 2.0, 2.25])
    u, pos, quat = motion.sample(4)
    assert u.shape == (13,) and pos.shape == (13, 3) and quat.shape == (13, 4)
    assert np.array_equal(u[::4], motion.knots)
    assert np.all(np.diff(u) > 0.0)
    p2, q2 = motion.evaluate(u)
    assert np.allclose(p2, pos, atol=1e-12) and np.allclose(q2, quat, atol=1e-12)
    assert np.allclose(motion.point([0.0, 0.0, 0.0], u), pos, atol=1e-12)
    assert len(motion.segments) == 3 and motion.segments[-1].index == 2
    assert [s.index for s in motion.segments] == [0, 1, 2]


def test_core_imports_no_ros_module():
    code = ('import sys; import ratmotion_ros.core; import ratmotion_ros.core.analysis; '
            'import ratmotion_ros.core.paper_example; '
            "bad = [m for m in sys.modules if m.split('.')[0] in "
            "('rclpy', 'rosbags', 'geometry_msgs', 'nav_msgs', 'std_msgs', 'builtin_interfaces',"
            " 'rosidl_runtime_py', 'rpyutils', 'diagnostic_msgs', 'msg_adapters')]; "
            'print(bad); sys.exit(1 if bad else 0)')
    result = subprocess.run([sys.executable, '-c', code], capture_output=True, text=True)
    assert result.returncode == 0, result.stdout + result.stderr
