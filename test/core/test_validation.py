"""Every validation branch of the core's public boundary, and its independence from ROS."""

import re
import subprocess
import sys

from core_checks import assert_only_middle_entry_fails
import numpy as np
import pytest

from ratmotion_ros.core import HermiteData, interpolate_motion, interpolate_motions
from ratmotion_ros.core import MotionInputError, sample_motions
from ratmotion_ros.core.constants import MAX_G1_PHI, MAX_POSITION, MAX_QUAT_RATE, MAX_SAMPLES
from ratmotion_ros.core.constants import MAX_TIME_SPAN, MIN_GAP_RATIO, MIN_TIME_GAP
from ratmotion_ros.core.validation import validate_motion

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
    ({'times': [0.0, 1.0, np.nan, 3.0]}, r'^times contains NaN or inf: times\[2\] = nan$'),
    ({'times': ['a', 'b', 'c', 'd']}, 'times must be a numeric array'),
    ({'scheme': 'g3'}, 'scheme must be one of'),
    ({'hermite': {'T': None}}, 'hermite must be a HermiteData'),
    ({'scheme': 'g1', 'g1_phi': np.ones((3, 2)) - np.eye(3, 2)},
     r'^g1_phi must be finite and positive \(at most 1e\+06\), got g1_phi\[0, 0\] = 0.0$'),
    ({'scheme': 'g1', 'g1_phi': [1.0, 1.1e6]}, r'got g1_phi\[1\] = 1100000.0$'),
    ({'scheme': 'g1', 'g1_phi': [np.inf, 1.0]}, r'got g1_phi\[0\] = inf$'),
    ({'hermite': HermiteData(T=np.zeros((3, 3)))}, r'hermite.T must have shape \(4, 3\)'),
    ({'hermite': HermiteData(F=np.full((4, 3), np.inf))}, r'hermite.F\[0\] contains NaN'),
    ({'hermite': HermiteData(U=np.zeros((4, 3)))}, r'hermite.U must have shape \(4, 4\)'),
    ({'hermite': HermiteData(V=_with(np.zeros((4, 4)), (3, 1), np.nan))},
     r'hermite.V\[3\] contains NaN'),
])
def test_rejected_input(changes, match):
    with pytest.raises(MotionInputError, match=match):
        _call(**changes)


_NOT_REAL = {
    'complex': lambda a: np.asarray(a, dtype=float) + 0j,
    'datetime': lambda a: np.asarray(a, dtype=float).astype('datetime64[s]'),
    'timedelta': lambda a: np.asarray(a, dtype=float).astype('timedelta64[s]'),
    'object': lambda a: np.asarray(a, dtype=float).astype(object),
    'bool': lambda a: np.asarray(a, dtype=float) != 0.0,
    'string': lambda a: np.asarray(a, dtype=float).astype(str),
}
_ARGUMENTS = {
    'positions': lambda f: {'positions': f(POS)},
    'quat_xyzw': lambda f: {'quat_xyzw': f(QUAT)},
    'times': lambda f: {'times': f([0.0, 1.0, 2.0, 3.0])},
    'hermite.T': lambda f: {'hermite': HermiteData(T=f(np.ones((4, 3))))},
    'hermite.F': lambda f: {'hermite': HermiteData(F=f(np.ones((4, 3))))},
    'hermite.U': lambda f: {'hermite': HermiteData(U=f(np.ones((4, 4))))},
    'hermite.V': lambda f: {'hermite': HermiteData(V=f(np.ones((4, 4))))},
    'g1_phi': lambda f: {'scheme': 'g1', 'g1_phi': f([1.0, 2.0])},
}


@pytest.mark.parametrize('kind', _NOT_REAL)
@pytest.mark.parametrize('name', _ARGUMENTS)
def test_arrays_not_of_real_numbers_are_rejected(kind, name):
    with pytest.raises(MotionInputError, match=rf'^{name} must be a numeric array of real '
                                               r'numbers \(int or float\), got dtype '):
        _call(**_ARGUMENTS[name](_NOT_REAL[kind]))


def test_int_and_float32_arrays_are_taken_as_floats():
    plain = _call(times=[0.0, 1.0, 2.0, 3.0])
    converted = _call(positions=POS.astype(np.float32).astype(float),
                      quat_xyzw=QUAT.astype(np.float32).astype(float))
    other = _call(positions=POS.astype(np.float32), quat_xyzw=QUAT.astype(np.float32),
                  times=np.arange(4))
    assert np.array_equal(converted.sample(3)[1], other.sample(3)[1])
    assert np.array_equal(plain.knots, other.knots)


@pytest.mark.parametrize('row', [[1e200, 0.0, 0.0, 1e200], [0.0, 0.0, 0.0, 1e308],
                                 [1e308, -1e308, 1e308, 1e308], [-1e-11, 0.0, 0.0, 0.0]])
def test_quaternions_of_any_finite_size_give_unit_quaternions(row):
    quat = _with(QUAT, 1, row)
    _, pos, quat_out = _call(quat_xyzw=quat).sample(7)
    assert np.all(np.isfinite(pos))
    assert np.max(np.abs(np.linalg.norm(quat_out, axis=1) - 1.0)) < 1e-15
    unit = np.array(row) / np.max(np.abs(row))
    assert abs(abs(np.dot(quat_out[7], unit / np.linalg.norm(unit))) - 1.0) < 1e-15


@pytest.mark.parametrize('changes, match', [
    ({'positions': _with(POS, (1, 2), -1e308)},
     r'^positions must be at most 1e\+150 in absolute value \(larger ones overflow\), got '
     r'positions\[1\] = \[1.0, 0.0, -1e\+308\]$'),
    ({'positions': _with(POS, 3, MAX_POSITION * 1.0000001)}, r'positions\[3\] = '),
    ({'times': [0.0, 5e-324, 1.0, 2.0]},
     r'^consecutive times must be at least 1e-30 apart, and at least 1e-05 of the time the '
     r'keyframes around them span; got times\[0\] = 0.0 and times\[1\] = 5e-324, while '
     r'times\[0\] to times\[3\] span 2$'),
    ({'times': [0.0, 1.0, 2.0, 1e300]},
     r'^times must span at most 1e\+30 \(times\[-1\] - times\[0\]\), got 1e\+300$'),
    ({'times': [0.0, 1e-31, 2e-31, 3e-31]}, r'at least 1e-30 apart, .* got times\[0\] = 0.0'),
    ({'times': [-1e308, 0.0, 1.0, 1e308]}, r'times must span at most .* got inf$'),
    ({'times': [0.0, 1.0, 1.0 + 1e-5, 2.0]}, r'got times\[1\] = 1.0 and times\[2\]'),
    ({'hermite': HermiteData(T=_with(np.zeros((4, 3)), (2, 0), 1e150))},
     r'^\|hermite.T\| \(times\[-1\] - times\[0\]\) must be at most 1e\+150, got 3e\+150 '
     r'at hermite.T\[2\] = \[1e\+150, 0.0, 0.0\]$'),
    ({'hermite': HermiteData(F=np.full((4, 3), 2e149))},
     r'^\|hermite.F\| \(times\[-1\] - times\[0\]\)\^2 must be at most 1e\+150, got 1.8e\+150'),
    ({'hermite': HermiteData(U=np.full((4, 4), 1e9))},
     r'^\|hermite.U\| \(times\[-1\] - times\[0\]\) / \|quat_xyzw\| must be at most '
     r'1e\+09, got 3e\+09 at hermite.U\[0\]'),
    ({'hermite': HermiteData(V=np.full((4, 4), 1e8)), 'quat_xyzw': QUAT * 0.1},
     r'hermite.V\| \(times\[-1\] - times\[0\]\)\^2 / \|quat_xyzw\| .* got 9e\+09 at .*V\[0\]'),
])
def test_input_past_the_limits_is_rejected(changes, match):
    with pytest.raises(MotionInputError, match=match):
        _call(**changes)


def test_input_at_the_limits_is_accepted():
    span = MIN_TIME_GAP / MIN_GAP_RATIO
    times = np.array([0.0, MIN_TIME_GAP * 1.01, 0.5 * span, span])
    motion = _call(positions=POS / 3.0 * MAX_POSITION, times=times,
                   hermite=HermiteData(U=np.full((4, 4), MAX_QUAT_RATE / 4 / span)))
    _, pos, quat = motion.sample(5)
    assert np.all(np.isfinite(pos)) and np.all(np.isfinite(quat))
    _call(times=np.array([0.0, 0.25, 0.5, 1.0]) * MAX_TIME_SPAN)
    # Relative to |q|: the V rejected for quat_xyzw / 10.
    _call(hermite=HermiteData(V=np.full((4, 4), 1e8)))
    # Each row against its own |q|: the largest V on the longest quaternion passes, though
    # against the shortest quaternion it would not.
    _call(hermite=HermiteData(V=_with(np.full((4, 4), 1e8), 0, 5e8)),
          quat_xyzw=_with(QUAT, 0, QUAT[0] * 10.0))
    _call(scheme='g1', g1_phi=[MAX_G1_PHI, 1e-300])


def test_evenly_spaced_keyframes_pass_however_many():
    # Each gap is 1 / (n - 1) of the span, far less than MIN_GAP_RATIO.
    n = int(3 / MIN_GAP_RATIO)
    positions = np.column_stack([np.arange(n), np.zeros((n, 2))])
    validate_motion(positions, np.tile(QUAT[1], (n, 1)), np.arange(n) * 0.01, 'g2')


@pytest.mark.parametrize('ratio, rejected', [(0.99, True), (1.01, False)])
def test_a_gap_is_compared_with_the_keyframes_around_it(ratio, rejected):
    # Gap 9 against the 3 gaps of 1 before and after it, whatever the rest.
    times = np.arange(20.0)
    times[10:] -= 1.0 - ratio * MIN_GAP_RATIO * 6.0
    positions = np.column_stack([np.arange(20.0), np.zeros((20, 2))])
    quat = np.tile(QUAT[1], (20, 1))
    if not rejected:
        validate_motion(positions, quat, times, 'g2')
        return
    with pytest.raises(MotionInputError, match=r'got times\[9\] = 9.0 and times\[10\] = '
                                               r'9.0000.*, while times\[6\] to times\[13\]'):
        validate_motion(positions, quat, times, 'g2')


@pytest.mark.parametrize('spoil', [
    lambda p, q, k: p.__setitem__((1, 0), -2.0 * MAX_POSITION),
    lambda p, q, k: k.__setitem__(slice(None), k * 1e31),
    lambda p, q, k: k.__setitem__(slice(None), k * 1e-31),
    lambda p, q, k: k.__setitem__(1, k[0] + MIN_GAP_RATIO * (k[-1] - k[0]) / 2.0),
])
def test_limits_mark_only_their_entry_with_the_error_of_one_motion(spoil):
    entries = [(POS.copy(), QUAT.copy(), np.array([0.0, 1.0, 2.5, 3.0])) for _ in range(3)]
    spoil(*entries[1])
    assert_only_middle_entry_fails(entries)


@pytest.mark.parametrize('entry, found', [
    (None, 'NoneType'),
    ((POS, QUAT), 'a tuple of length 2'),
    ((POS, QUAT, None, None), 'a tuple of length 4'),
    (POS, 'ndarray'),
    ('motion', 'str'),
])
def test_malformed_entries_get_their_own_error(entry, found):
    good = (POS, QUAT, None)
    expected = ('each entry must be a tuple (positions, quat_xyzw, times or None), got '
                + found)
    for results in (interpolate_motions([good, entry, good]),
                    sample_motions([good, entry, good], 2)):
        assert not isinstance(results[0], MotionInputError)
        assert not isinstance(results[2], MotionInputError)
        assert isinstance(results[1], MotionInputError) and str(results[1]) == expected


@pytest.mark.parametrize('entry, match', [
    ((np.array(1.0), QUAT, None), r'^positions must have shape \(N \+ 1, 3\), got \(\)$'),
    ((POS, np.array(1.0), None), r'^quat_xyzw must have shape \(4, 4\), got \(\)$'),
    ((POS, QUAT, np.array(1.0)), r'^times must have shape \(4,\), got \(\)$'),
    ((np.zeros((0, 3)), np.zeros((0, 4)), None), 'at least 2 keyframes, got 0'),
])
def test_entries_of_scalar_or_empty_arrays_get_their_own_error(entry, match):
    results = sample_motions([entry, (POS, QUAT, None)], 2)
    assert not isinstance(results[1], MotionInputError)
    with pytest.raises(MotionInputError, match=match):
        raise results[0]


def test_entries_as_lists_and_a_non_sequence():
    results = sample_motions([[POS, QUAT, None]], 2)
    assert not isinstance(results[0], MotionInputError)
    with pytest.raises(MotionInputError, match=r'^keyframes must be a sequence of a tuple '
                                               r'\(positions, quat_xyzw, times or None\) per '
                                               'motion, got NoneType$'):
        sample_motions(None, 2)


def _assert_both_reject(k, match):
    """Check that ``sample`` and ``sample_motions`` reject ``samples_per_segment=k`` alike."""
    with pytest.raises(MotionInputError, match=match):
        _call().sample(k)
    with pytest.raises(MotionInputError, match=match):
        sample_motions([(POS, QUAT, None)], k)


@pytest.mark.parametrize('k', [float('inf'), float('nan'), None, '3', 2.5, True, 0, -1,
                               np.float64(1.5), [3]])
def test_samples_per_segment_must_be_an_integer(k):
    match = rf'^samples_per_segment must be an integer >= 1, got {re.escape(repr(k))}$'
    _assert_both_reject(k, match)


@pytest.mark.parametrize('k', [10 ** 30, 1e30, MAX_SAMPLES // 3 + 1])
def test_samples_per_segment_too_many_to_allocate(k):
    match = (rf'^samples_per_segment must give at most {MAX_SAMPLES} poses, got {int(k)}: '
             rf'3 segments x {int(k)} \+ 1 poses$')
    _assert_both_reject(k, match)


def test_samples_per_segment_beyond_memory():
    # Addressable, but 7 PiB for the sample parameters alone: more than the address space of
    # a 64-bit process (128 TiB), so no overcommitting allocator can grant it either.
    k = 10 ** 15
    match = (rf'^samples_per_segment must give poses that fit in memory, got {k}: '
             rf'{3 * k + 1} poses \(1.56e\+08 GiB\)$')
    _assert_both_reject(k, match)


def test_integral_samples_per_segment_of_any_type_are_taken():
    u, pos, _ = _call().sample(3)
    for k in (np.int64(3), 3.0, np.float64(3.0), np.uint8(3)):
        u2, pos2, _ = _call().sample(k)
        assert np.array_equal(u, u2) and np.array_equal(pos, pos2)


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
    (lambda m: m.evaluate([0.5, np.inf]), r'^u contains NaN or inf: u\[1\] = inf$'),
    (lambda m: m.evaluate([-0.1]), r'u must lie in \[0.0, 3.0\]'),
    (lambda m: m.evaluate([3.5]), 'u must lie in'),
    (lambda m: m.sample(0), 'samples_per_segment must be an integer >= 1'),
    (lambda m: m.sample(2.5), 'samples_per_segment must be an integer'),
    (lambda m: m.sample(True), 'samples_per_segment must be an integer'),
    (lambda m: m.point([0.0, 0.0], [0.5]), r'p_hat must be a finite \(3,\) vector'),
    (lambda m: m.point([0.0, 0.0, np.nan], [0.5]), 'p_hat must be a finite'),
    (lambda m: m.point([0.0, 0.0, 0.0], [0.5], order=4), 'order must be 0, 1, 2 or 3'),
    (lambda m: m.point_on_segment([0.0, 0.0, 0.0], [3], [0.5]),
     r'^segment indices must lie in \[0, 2\], got segment\[0\] = 3$'),
    (lambda m: m.point_on_segment([0.0, 0.0, 0.0], [0], [1.5]),
     r'^t must lie in \[0, 1\], got t\[0\] = 1.5$'),
    (lambda m: m.point_bezier([1.0]), 'p_hat must be a finite'),
    (lambda m: m.evaluate([0.5j]), r'^u must be a numeric array of real numbers'),
    (lambda m: m.evaluate(np.array([1], dtype='datetime64[s]')), 'u must be a numeric array'),
    (lambda m: m.evaluate(['1']), 'u must be a numeric array'),
    (lambda m: m.point([0.0, 0.0, 0.0], [True]), 'u must be a numeric array'),
    (lambda m: m.point([0.0, 0.0, 0.0j], [0.5]), 'p_hat must be a numeric array'),
    (lambda m: m.point([0.0, 0.0, 0.0], [0.5], order=True), r'order must be .*got True$'),
    (lambda m: m.point([0.0, 0.0, 0.0], [0.5], order=1.0), r'order must be .*got 1.0$'),
    (lambda m: m.point([0.0, 0.0, 0.0], [0.5], order='1'), 'order must be 0, 1, 2 or 3'),
    (lambda m: m.point([0.0, 0.0, 0.0], [0.5], order=None), 'order must be 0, 1, 2 or 3'),
    (lambda m: m.derivative([0.5], 0), r'^order must be 1 or 2 \(an int\), got 0$'),
    (lambda m: m.derivative([0.5], 2.0), r'^order must be 1 or 2 \(an int\), got 2.0$'),
    (lambda m: m.point_on_segment([0.0, 0.0, 0.0], [0.0], [0.5]),
     r'^segment must be a 1-D array of integers, got dtype float64 and shape \(1,\)$'),
    (lambda m: m.point_on_segment([0.0, 0.0, 0.0], 0, 0.5), 'segment must be a 1-D array'),
    (lambda m: m.point_on_segment([0.0, 0.0, 0.0], [0, 1], [0.5]),
     r'^t must have the shape of segment, \(2,\), got \(1,\)$'),
    (lambda m: m.point_on_segment([0.0, 0.0, 0.0], [0], [0.5j]), 't must be a numeric array'),
    (lambda m: m.point_on_segment([0.0, 0.0, 0.0], [0], [np.nan]), 't must lie in'),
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
    # Every module of the core, its subpackages' included.
    code = ('import importlib, pkgutil, sys; import ratmotion_ros.core as core; '
            '[importlib.import_module(m.name) for m in pkgutil.walk_packages(core.__path__, '
            "'ratmotion_ros.core.')]; "
            "bad = [m for m in sys.modules if m.split('.')[0] in "
            "('rclpy', 'rosbags', 'geometry_msgs', 'nav_msgs', 'std_msgs', 'builtin_interfaces',"
            " 'rosidl_runtime_py', 'rpyutils', 'diagnostic_msgs', 'msg_adapters')]; "
            'print(bad); sys.exit(1 if bad else 0)')
    result = subprocess.run([sys.executable, '-c', code], capture_output=True, text=True)
    assert result.returncode == 0, result.stdout + result.stderr
