# Copyright 2026 ratmotion_ros developers
#
# Licensed under the Apache License, Version 2.0 (the "License").

"""
The ratmotion node in its own process, driven through its topics and parameter services.

One node process serves the whole module; it is started from the colcon install the way
``ros2 run ratmotion_ros ratmotion_node`` starts it, with the installed parameter file.
"""

import struct
import time

from diagnostic_msgs.msg import DiagnosticStatus
from geometry_msgs.msg import PoseArray
from msg_adapters import cdr
from msg_adapters import Header
from msg_adapters import rclpy_msgs
from msg_adapters import stream_encoders
from nav_msgs.msg import Path
from node_client import HEADER
from node_client import keyframes
from node_client import pose_array
from node_client import timed_of
from node_client import trajectory_of
from node_client import values_of
import numpy as np
import pytest
from ratmotion_ros.core import interpolate_motion
from ratmotion_ros.limits import MAX_OUTPUT_BYTES
from ratmotion_ros.node.node import LOG_PERIOD_S
from ratmotion_ros.node.params import MAX_OUTPUT_BYTES_LIMIT
from ratmotion_ros.node.params import MAX_OUTPUT_POSES_LIMIT
from rclpy.qos import DurabilityPolicy
from rclpy.qos import QoSProfile
from rclpy.qos import ReliabilityPolicy
from scipy.spatial.transform import Rotation
from trajectory_msgs.msg import MultiDOFJointTrajectory

SAMPLES = 6
BURST = 2000
MAX_POSES = 5000
NODE_PARAMETERS = {'samples_per_segment': SAMPLES, 'max_output_poses': MAX_POSES}
LATCHED = QoSProfile(depth=1, reliability=ReliabilityPolicy.RELIABLE,
                     durability=DurabilityPolicy.TRANSIENT_LOCAL)


def planar(count):
    """Return keyframes of a mobile robot: in the plane z = 0, turning about z only."""
    steps = np.arange(count, dtype=float)
    positions = np.c_[steps, np.sin(steps), np.zeros(count)]
    return positions, Rotation.from_euler('z', np.linspace(0.0, 2.0, count)[:, None]).as_quat()


def peak_memory(process):
    """Peak resident memory (VmHWM) of a ``RosProcess`` so far, in bytes."""
    with open('/proc/%d/status' % process.process.pid) as status:
        line = next(line for line in status if line.startswith('VmHWM:'))
    return int(line.split()[1]) * 1024


def assert_same_motion(message, expected_positions, expected_quat, atol=1e-12):
    positions, quat_xyzw = trajectory_of(message)
    assert positions.shape == expected_positions.shape
    np.testing.assert_allclose(positions, expected_positions, rtol=0, atol=atol)
    np.testing.assert_allclose(quat_xyzw, expected_quat, rtol=0, atol=atol)


def assert_through_keyframes(positions, quat_xyzw, key_positions, key_quat, samples):
    np.testing.assert_allclose(positions[::samples], key_positions, rtol=0, atol=1e-9)
    # q and -q are the same rotation: compare |<q, q_k>| with 1.
    dots = np.abs(np.einsum('ij,ij->i', quat_xyzw[::samples], key_quat))
    np.testing.assert_allclose(dots, 1.0, rtol=0, atol=1e-9)


def test_trajectory_passes_through_keyframes_and_equals_the_library(probe):
    positions, quat_xyzw = keyframes(seed=1)
    answers = probe.send(pose_array(positions, quat_xyzw))
    _, want_positions, want_quat = interpolate_motion(positions, quat_xyzw).sample(SAMPLES)
    trajectory = answers['trajectory']
    assert_same_motion(trajectory, want_positions, want_quat)
    got_positions, got_quat = trajectory_of(trajectory)
    assert len(got_positions) == (len(positions) - 1) * SAMPLES + 1
    assert_through_keyframes(got_positions, got_quat, positions, quat_xyzw, SAMPLES)
    assert (trajectory.header.stamp.sec, trajectory.header.stamp.nanosec,
            trajectory.header.frame_id) == (HEADER.sec, HEADER.nanosec, HEADER.frame_id)
    assert answers['diagnostics'].level == DiagnosticStatus.OK


def test_raw_bytes_and_message_objects_give_the_same_values(probe):
    positions, quat_xyzw = keyframes(seed=2)
    answers = probe.send(cdr.numpy_to_pose_array(positions, quat_xyzw, HEADER))
    from_bytes = cdr.pose_array_to_numpy(answers['trajectory_raw'])
    from_objects = rclpy_msgs.pose_array_to_numpy(answers['trajectory'])
    assert from_bytes.header == from_objects.header == HEADER
    np.testing.assert_array_equal(from_bytes.positions, from_objects.positions)
    np.testing.assert_array_equal(from_bytes.quat_xyzw, from_objects.quat_xyzw)
    path_bytes = cdr.path_to_numpy(answers['path_raw'])
    path_objects = rclpy_msgs.path_to_numpy(answers['path'])
    assert path_bytes.header == path_objects.header == HEADER
    np.testing.assert_array_equal(path_bytes.positions, path_objects.positions)
    np.testing.assert_array_equal(path_bytes.quat_xyzw, path_objects.quat_xyzw)
    np.testing.assert_array_equal(path_bytes.stamps_ns, path_objects.stamps_ns)
    assert path_bytes.frame_ids == path_objects.frame_ids


def test_untimed_trajectory_path_repeats_the_input_stamp(probe):
    positions, quat_xyzw = keyframes(seed=3)
    answers = probe.send(pose_array(positions, quat_xyzw))
    path = rclpy_msgs.path_to_numpy(answers['path'])
    want_positions, want_quat = trajectory_of(answers['trajectory'])
    np.testing.assert_array_equal(path.positions, want_positions)
    np.testing.assert_array_equal(path.quat_xyzw, want_quat)
    assert path.header == HEADER
    assert set(path.stamps_ns.tolist()) == {HEADER.stamp_ns}
    assert set(path.frame_ids) == {HEADER.frame_id}


def test_timed_keyframes_from_a_path(probe):
    positions, quat_xyzw = keyframes(seed=4)
    stamps = np.array([100.0, 100.5, 101.75, 102.0, 103.25]) * 1e9
    stamps = stamps.astype(np.int64) + 7
    header = Header(99, 5, 'odom')
    answers = probe.send(rclpy_msgs.numpy_to_path(positions, quat_xyzw, stamps, header),
                         topic='keyframes_path')
    times = (stamps - stamps[0]) / 1e9
    u, want_positions, want_quat = interpolate_motion(
        positions, quat_xyzw, times=times).sample(SAMPLES)
    assert_same_motion(answers['trajectory'], want_positions, want_quat)
    assert_through_keyframes(want_positions, want_quat, positions, quat_xyzw, SAMPLES)
    assert rclpy_msgs.pose_array_to_numpy(answers['trajectory']).header == header
    path = rclpy_msgs.path_to_numpy(answers['path'])
    # Knots are the input stamps, and the samples between them are stamped in between.
    np.testing.assert_array_equal(path.stamps_ns[::SAMPLES], stamps)
    np.testing.assert_array_equal(path.stamps_ns, stamps[0] + np.rint(u * 1e9).astype(np.int64))
    assert np.all(np.diff(path.stamps_ns) > 0)
    assert path.header == header


def _expected_level(report, reasons):
    others = set(reasons.tolist()) - {'', 'degenerate'}
    adjusted = len(report.perturbed_knots) or others
    return DiagnosticStatus.WARN if adjusted else DiagnosticStatus.OK


def test_diagnostics_report_what_the_library_reports(probe):
    # Planar keyframes fall back on every (degenerate) segment: OK. With quartic fits, seed 11
    # perturbs a knot: WARN.
    levels = set()
    assert probe.set_parameters(estimation='quartic')[0].successful
    try:
        served = [(positions, quat_xyzw, probe.send(pose_array(positions, quat_xyzw)))
                  for positions, quat_xyzw in (planar(6), keyframes(seed=5), keyframes(seed=11))]
    finally:
        probe.set_parameters(estimation='auto')
    for positions, quat_xyzw, answers in served:
        motion = interpolate_motion(positions, quat_xyzw, estimation='quartic')
        reasons = motion.segments.fallback_reason
        status = answers['diagnostics']
        values = values_of(status)
        assert status.name == 'ratmotion: keyframes'
        assert values['last input'] == 'served'
        assert values['keyframes'] == str(len(positions))
        assert values['segments'] == str(len(positions) - 1)
        assert values['output poses'] == str((len(positions) - 1) * SAMPLES + 1)
        assert values['perturbed knots'] == ', '.join(map(str, motion.report.perturbed_knots))
        assert values['degenerate segments'] == ', '.join(
            map(str, np.flatnonzero(reasons == 'degenerate')))
        assert float(values['processing time ms']) > 0.0
        assert status.level == _expected_level(motion.report, reasons)
        levels.add(status.level)
    assert levels == {DiagnosticStatus.OK, DiagnosticStatus.WARN}


def test_long_index_lists_are_cut_to_ten_and_counted(probe):
    positions, quat_xyzw = planar(500)
    # 500 timed points: within max_output_poses.
    with probe.changed(keyframe_interval=0.01):
        status = probe.send(pose_array(positions, quat_xyzw))['diagnostics']
    assert status.level == DiagnosticStatus.OK
    assert values_of(status)['degenerate segments'] == (
        '0, 1, 2, 3, 4, 5, 6, 7, 8, 9 ... (499 in all)')
    assert status.message == 'served: 499 degenerate segments'


def test_each_input_topic_has_its_status_republished_every_second(probe):
    probe.send(pose_array(*keyframes(seed=12)))
    first = len(probe.received['diagnostics'])

    def age():
        return float(values_of(probe.status('keyframes'))['last input age s'])

    # Without input, every later status comes from the timer, and ages the last input.
    probe.wait(lambda: len(probe.received['diagnostics']) > first, 'a status from the timer')
    start = age()
    probe.wait(lambda: age() > start, 'a status a period later')
    for array in probe.received['diagnostics'][first:]:
        statuses = {status.name: status for status in array.status}
        assert set(statuses) == {'ratmotion: keyframes', 'ratmotion: keyframes_path'}
        assert values_of(statuses['ratmotion: keyframes'])['last input'] == 'served'
        assert values_of(statuses['ratmotion: keyframes_path'])['topic'] == 'keyframes_path'


def _with(index, value, array):
    array = np.array(array)
    array[index] = value
    return array


def _bad_inputs():
    positions, quat_xyzw = keyframes()
    stamps = np.arange(len(positions), dtype=np.int64) * 10 ** 9
    many = keyframes(count=MAX_POSES // SAMPLES + 2)
    # The last output stamp would round 1 ns past the int32 seconds of builtin_interfaces/Time.
    last = (2 ** 31 - 1) * 10 ** 9 + 999_999_999
    late = np.array([0, last // 2, last])
    return {
        'empty': ('keyframes', pose_array(positions[:0], quat_xyzw[:0]),
                  'at least 2 keyframes'),
        'one pose': ('keyframes', pose_array(positions[:1], quat_xyzw[:1]),
                     'at least 2 keyframes'),
        'nan position': ('keyframes', pose_array(_with((2, 1), np.nan, positions), quat_xyzw),
                         'positions[2] contains NaN or inf'),
        'zero quaternion': ('keyframes', pose_array(positions, _with(3, 0.0, quat_xyzw)),
                            'quat_xyzw[3] is a zero quaternion'),
        'too many poses': ('keyframes', pose_array(*many), 'max_output_poses=%d' % MAX_POSES),
        'duplicate stamps': ('keyframes_path',
                             rclpy_msgs.numpy_to_path(positions, quat_xyzw,
                                                      _with(2, stamps[1], stamps)),
                             'times must be strictly increasing'),
        'decreasing stamps': ('keyframes_path',
                              rclpy_msgs.numpy_to_path(positions, quat_xyzw, stamps[::-1]),
                              'times must be strictly increasing'),
        'output stamps past int32': ('keyframes_path',
                                     cdr.numpy_to_path(positions[:3], quat_xyzw[:3], late,
                                                       HEADER),
                                     'cannot be encoded'),
        'truncated bytes': ('keyframes',
                            cdr.numpy_to_pose_array(positions, quat_xyzw, HEADER)[:-9],
                            'truncated'),
        'truncated path bytes': ('keyframes_path',
                                 cdr.numpy_to_path(positions, quat_xyzw, stamps, HEADER)[:-9],
                                 'truncated'),
        'random bytes': ('keyframes', np.random.default_rng(15).bytes(400),
                         'geometry_msgs/msg/PoseArray'),
        'pose count 2**31': ('keyframes', _declared_count(
            cdr.numpy_to_pose_array(positions, quat_xyzw, HEADER), 2 ** 31), 'truncated'),
        'path pose count 2**31': ('keyframes_path', _declared_count(
            cdr.numpy_to_path(positions, quat_xyzw, stamps, HEADER), 2 ** 31), 'truncated'),
        'frame_id not UTF-8': ('keyframes', cdr.numpy_to_pose_array(
            positions, quat_xyzw, Header(1, 0, 'mXX')).replace(b'mXX', b'm\xff\xfe'),
            'expected UTF-8 text'),
    }


def _declared_count(data, count):
    """Return PoseArray or Path CDR ``data`` (frame id 'map'), pose count set to ``count``."""
    data = bytearray(data)
    struct.pack_into('<I', data, 20, count)
    return bytes(data)


BAD_INPUTS = _bad_inputs()


def test_repeated_poses_with_increasing_stamps_are_a_pause_and_served(probe):
    positions, quat_xyzw = keyframes(seed=19)
    # Keyframes 2 to 4 are one pose: the robot stands still from 2 s to 4 s.
    positions = np.insert(positions, [2, 2], positions[2], axis=0)
    quat_xyzw = np.insert(quat_xyzw, [2, 2], quat_xyzw[2], axis=0)
    stamps = np.arange(len(positions), dtype=np.int64) * 10 ** 9
    answers = probe.send(rclpy_msgs.numpy_to_path(positions, quat_xyzw, stamps),
                         topic='keyframes_path')
    assert answers['diagnostics'].level != DiagnosticStatus.ERROR
    motion = interpolate_motion(positions, quat_xyzw, times=stamps / 1e9)
    _, want_positions, want_quat = motion.sample(SAMPLES)
    assert_same_motion(answers['trajectory'], want_positions, want_quat)
    got = assert_timed_equal(timed_of(answers['timed_raw']), expected_timed(motion, 0.01))
    still = (got['times_ns'] >= 2 * 10 ** 9) & (got['times_ns'] <= 4 * 10 ** 9)
    np.testing.assert_array_equal(got['positions'][still], positions[[2] * still.sum()])
    assert np.all(got['velocity'][still] == 0.0)


@pytest.mark.parametrize('case', sorted(BAD_INPUTS))
def test_bad_input_is_rejected_and_the_next_input_served(probe, case):
    topic, message, reason = BAD_INPUTS[case]
    before = probe.counts()
    rejected = probe.counter(topic, 'rejected')
    status = probe.send(message, topic)['diagnostics']
    assert status.level == DiagnosticStatus.ERROR
    assert reason in status.message, status.message
    values = values_of(status)
    assert values['last input'] == 'rejected'
    assert reason in values['rejection']
    assert int(values['rejected']) == rejected + 1
    assert probe.process.wait_for_log('rejected input on %s: ' % topic), probe.process.log_text()
    assert reason in probe.process.log_text()

    positions, quat_xyzw = keyframes(seed=6)
    answers = probe.send(pose_array(positions, quat_xyzw))
    assert answers['diagnostics'].level != DiagnosticStatus.ERROR
    # Each output has one writer, which delivers in order: had the rejected input published
    # anything, it would have arrived before this answer.
    for key in ('trajectory', 'trajectory_raw', 'path', 'path_raw', 'timed_raw'):
        assert probe.counts()[key] == before[key] + 1, key
    _, want_positions, want_quat = interpolate_motion(positions, quat_xyzw).sample(SAMPLES)
    assert_same_motion(answers['trajectory'], want_positions, want_quat)


def test_too_many_poses_or_bytes_are_rejected_before_computing(probe):
    positions, quat_xyzw = keyframes(count=50)
    peak = peak_memory(probe.process)
    try:
        assert probe.set_parameters(samples_per_segment=1_000_000)[0].successful
        by_poses = probe.send(pose_array(positions, quat_xyzw))['diagnostics']
        assert all(result.successful for result in probe.set_parameters(
            samples_per_segment=100_000, max_output_poses=MAX_OUTPUT_POSES_LIMIT))
        by_bytes = probe.send(pose_array(positions, quat_xyzw))['diagnostics']
    finally:
        assert all(result.successful for result in probe.set_parameters(
            samples_per_segment=SAMPLES, max_output_poses=MAX_POSES))
    assert by_poses.level == by_bytes.level == DiagnosticStatus.ERROR
    assert ('50 keyframes at samples_per_segment=1000000 give 49000001 poses, more than '
            'max_output_poses=%d' % MAX_POSES) in by_poses.message
    assert ('the trajectory message of 4900001 poses (frame_id of 3 bytes) would be %d bytes, '
            'more than max_output_bytes=%d' % (cdr.pose_array_size(4900001, 'map'),
                                               MAX_OUTPUT_BYTES)) in by_bytes.message
    # Computing either would take gigabytes; the node's peak memory did not move by 100 MB.
    assert peak_memory(probe.process) - peak < 100e6


def test_a_path_repeating_a_long_frame_id_is_bounded_by_max_output_bytes(probe):
    positions, quat_xyzw = keyframes(count=251, seed=13)
    header = Header(1, 2, 'f' * 100_000)
    try:
        assert all(result.successful for result in probe.set_parameters(
            max_output_bytes=50_000_000, keyframe_interval=0.01))
        status = probe.send(pose_array(positions, quat_xyzw, header))['diagnostics']
        assert status.level == DiagnosticStatus.ERROR
        assert ('the trajectory_path message of 1501 poses (frame_id of 100000 bytes) would be '
                '%d bytes, more than max_output_bytes=50000000'
                % cdr.path_size(1501, header.frame_id)) in status.message
        # Without the Path, the same input fits.
        assert probe.set_parameters(publish_path=False)[0].successful
        answers = probe.send(pose_array(positions, quat_xyzw, header), path=False)
        assert answers['diagnostics'].level != DiagnosticStatus.ERROR
        assert len(answers['trajectory_raw']) == cdr.pose_array_size(1501, header.frame_id)
    finally:
        assert all(result.successful for result in probe.set_parameters(
            max_output_bytes=MAX_OUTPUT_BYTES, publish_path=True, keyframe_interval=1.0))


def test_a_repeated_cause_is_logged_once_per_period(probe):
    positions, quat_xyzw = keyframes()
    line = 'quat_xyzw[1] contains NaN or inf'
    start = time.monotonic()
    for _ in range(3):
        status = probe.send(pose_array(positions, _with((1, 2), np.inf, quat_xyzw)))
        assert status['diagnostics'].level == DiagnosticStatus.ERROR
        assert line in status['diagnostics'].message
    elapsed = time.monotonic() - start
    # The node logs a rejection before it publishes its status, so the log is complete.
    lines = [text for text in probe.process.log_text().splitlines() if line in text]
    if elapsed < LOG_PERIOD_S:
        assert len(lines) == 1, lines
    else:
        assert all('similar suppressed' in text for text in lines[1:]), lines


def test_a_burst_is_counted_as_dropped_not_lost_silently(probe):
    # Large enough that the node cannot serve them as fast as they are published.
    header = Header(3, 0, 'burst')
    payload = cdr.numpy_to_pose_array(*keyframes(count=800, seed=14), header)
    keys = ('served', 'rejected', 'dropped')
    before = {key: probe.counter('keyframes', key) for key in keys}
    # Without timed outputs, which would take the probe's memory at this depth.
    with probe.changed(publish_timed=False):
        for _ in range(BURST):
            probe.inputs['keyframes'].publish(payload)
        probe.wait(lambda: sum(probe.counter('keyframes', key) - before[key] for key in keys)
                   == BURST, 'every message of the burst accounted for', timeout=60.0)
    counts = {key: probe.counter('keyframes', key) - before[key] for key in keys}
    assert counts['rejected'] == 0
    assert 0 < counts['served'] < BURST
    assert probe.process.wait_for_log('were replaced unread in the input history')
    # Every served one is answered, and nothing else of the burst arrives later.
    probe.wait(lambda: all(len(probe.stamps_of(key, 'burst')) == counts['served']
                           for key in ('trajectory', 'path')), 'the answers to the burst')


def test_a_late_subscriber_gets_the_last_trajectory(probe):
    positions, quat_xyzw = keyframes(seed=7)
    answers = probe.send(pose_array(positions, quat_xyzw))
    late = []
    late_path = []
    late_timed = []
    subscriptions = [
        probe.node.create_subscription(PoseArray, 'trajectory', late.append, LATCHED),
        probe.node.create_subscription(Path, 'trajectory_path', late_path.append, LATCHED),
        probe.node.create_subscription(MultiDOFJointTrajectory, 'trajectory_timed',
                                       late_timed.append, LATCHED, raw=True)]
    probe.wait(lambda: late and late_path and late_timed, 'the latched trajectory')
    assert late_timed[0] == answers['timed_raw']
    assert_same_motion(late[0], *trajectory_of(answers['trajectory']), atol=0)
    assert len(late_path[0].poses) == len(late[0].poses)
    for subscription in subscriptions:
        probe.node.destroy_subscription(subscription)


def test_a_parameter_change_applies_to_the_next_input(probe):
    positions, quat_xyzw = keyframes(seed=8)
    try:
        results = probe.set_parameters(samples_per_segment=3, scheme='c2',
                                       estimation='quartic', child_frame='tool0')
        assert all(result.successful for result in results)
        answers = probe.send(pose_array(positions, quat_xyzw))
    finally:
        probe.set_parameters(samples_per_segment=SAMPLES, scheme='g2', estimation='auto',
                             child_frame='base_link')
    _, want_positions, want_quat = interpolate_motion(
        positions, quat_xyzw, scheme='c2', estimation='quartic').sample(3)
    assert_same_motion(answers['trajectory'], want_positions, want_quat)
    assert timed_of(answers['timed_raw']).joint_names == ['tool0']


@pytest.mark.parametrize('name, value, reason', [
    ('scheme', 'g7', 'scheme must be one of g2, '),
    ('estimation', 'cubic', 'estimation must be one of '),
    ('samples_per_segment', 0, 'out of range'),
    ('samples_per_segment', 'ten', 'Wrong parameter type'),
    ('qos_depth', 0, 'out of range'),
    ('max_output_poses', 1, 'out of range'),
    ('max_output_poses', MAX_OUTPUT_POSES_LIMIT + 1, 'out of range'),
    ('max_output_bytes', 1023, 'out of range'),
    ('max_output_bytes', MAX_OUTPUT_BYTES_LIMIT + 1, 'out of range'),
    ('publish_path', 1, 'Wrong parameter type'),
    ('publish_timed', 'yes', 'Wrong parameter type'),
    ('sample_period', 0.0, 'sample_period must be a finite number of seconds >= 1e-06'),
    ('sample_period', 1e-7, 'sample_period must be a finite number of seconds >= 1e-06'),
    ('sample_period', float('inf'), 'sample_period must be a finite number of seconds'),
    ('sample_period', 'fast', 'Wrong parameter type'),
    ('keyframe_interval', -1.0, 'keyframe_interval must be a finite number of seconds'),
    ('keyframe_interval', float('nan'), 'keyframe_interval must be a finite number of seconds'),
    ('child_frame', '', 'child_frame must not be empty'),
    ('child_frame', 3, 'Wrong parameter type'),
])
def test_a_rejected_parameter_keeps_the_old_value(probe, name, value, reason):
    old = probe.get_parameter(name)
    (result,) = probe.set_parameters(**{name: value})
    assert not result.successful
    assert reason in result.reason
    assert probe.get_parameter(name) == old


def test_publish_path_false_stops_the_path(probe):
    positions, quat_xyzw = keyframes(seed=9)
    path_subscription = probe.subscriptions[2]
    try:
        assert probe.set_parameters(publish_path=False)[0].successful
        # The node destroys its Path publisher: once that is seen, no Path can come.
        probe.wait(lambda: path_subscription.get_publisher_count() == 0,
                   'the Path publisher gone')
        before = probe.counts()['path']
        answers = probe.send(pose_array(positions, quat_xyzw), path=False)
        assert answers['trajectory'] is not None
        assert probe.counts()['path'] == before
    finally:
        assert probe.set_parameters(publish_path=True)[0].successful
        probe.wait(lambda: path_subscription.get_publisher_count() == 1,
                   'the Path publisher back')


def test_a_new_qos_depth_keeps_the_latched_trajectory(probe):
    positions, quat_xyzw = keyframes(seed=10)
    answers = probe.send(pose_array(positions, quat_xyzw))
    try:
        # Existing subscribers get the last trajectory again from the recreated publishers.
        probe.set_qos_depth(5)
        assert_same_motion(probe.received['trajectory'][-1],
                           *trajectory_of(answers['trajectory']), atol=0)
        late = []
        subscription = probe.node.create_subscription(
            PoseArray, 'trajectory', late.append, LATCHED)
        probe.wait(lambda: late, 'the latched trajectory after the depth change')
        assert_same_motion(late[-1], *trajectory_of(answers['trajectory']), atol=0)
        probe.node.destroy_subscription(subscription)
        assert probe.get_parameter('qos_depth') == 5
        answers = probe.send(pose_array(*keyframes(seed=11)))
        assert answers['diagnostics'].level != DiagnosticStatus.ERROR
    finally:
        probe.set_qos_depth(1)


def timed_arrays(message):
    """Return times_from_start ns, poses, velocities and accelerations of a decoded message."""
    points = message.points
    assert all(len(point.transforms) == len(point.velocities) == len(point.accelerations) == 1
               for point in points)

    def vectors(items):
        return np.array([[v.x, v.y, v.z] for v in items])

    transforms = [point.transforms[0] for point in points]
    return {
        'times_ns': np.array([p.time_from_start.sec * 10 ** 9 + p.time_from_start.nanosec
                              for p in points]),
        'positions': vectors(t.translation for t in transforms),
        'quat_xyzw': np.array([[t.rotation.x, t.rotation.y, t.rotation.z, t.rotation.w]
                               for t in transforms]),
        'velocity': vectors(p.velocities[0].linear for p in points),
        'angular_velocity': vectors(p.velocities[0].angular for p in points),
        'acceleration': vectors(p.accelerations[0].linear for p in points),
        'angular_acceleration': vectors(p.accelerations[0].angular for p in points),
    }


def expected_timed(motion, period):
    """Return the node's answer for ``motion`` (knots in seconds from 0) at ``period``."""
    span = motion.knots[-1]
    u = np.append(np.arange(int(np.ceil(span / period - 1e-9))) * period, span)
    positions, quat_xyzw = motion.evaluate(u)
    velocity, angular_velocity = motion.velocity(u)
    acceleration, angular_acceleration = motion.acceleration(u)
    return {'times_ns': np.rint(u * 1e9).astype(np.int64), 'positions': positions,
            'quat_xyzw': quat_xyzw, 'velocity': velocity, 'angular_velocity': angular_velocity,
            'acceleration': acceleration, 'angular_acceleration': angular_acceleration}


def assert_timed_equal(message, expected):
    got = timed_arrays(message)
    np.testing.assert_array_equal(got['times_ns'], expected['times_ns'])
    for key in expected:
        np.testing.assert_allclose(got[key], expected[key], rtol=0, atol=1e-12, err_msg=key)
    return got


def test_timed_output_of_a_pose_array_is_the_core_motion_in_seconds(probe):
    positions, quat_xyzw = keyframes(seed=16)
    interval = 0.5
    with probe.changed(keyframe_interval=interval):
        answers = probe.send(pose_array(positions, quat_xyzw))
    message = timed_of(answers['timed_raw'])
    assert message.joint_names == ['base_link']
    assert (message.header.stamp.sec, message.header.stamp.nanosec,
            message.header.frame_id) == (HEADER.sec, HEADER.nanosec, HEADER.frame_id)
    motion = interpolate_motion(positions, quat_xyzw,
                                times=np.arange(len(positions)) * interval)
    got = assert_timed_equal(message, expected_timed(motion, 0.01))
    # 2 s at 0.01 s: 201 points through the keyframes, every 50th one.
    assert len(got['times_ns']) == 201
    assert_through_keyframes(got['positions'], got['quat_xyzw'], positions, quat_xyzw, 50)


@pytest.mark.parametrize('period', [0.01, 0.04])
def test_timed_output_of_a_path_follows_its_stamps(probe, period):
    positions, quat_xyzw = keyframes(seed=17)
    stamps = (np.array([100.0, 100.5, 101.75, 102.0, 103.25]) * 1e9).astype(np.int64) + 7
    header = Header(99, 5, 'odom')
    with probe.changed(sample_period=period):
        answers = probe.send(rclpy_msgs.numpy_to_path(positions, quat_xyzw, stamps, header),
                             topic='keyframes_path')
    message = timed_of(answers['timed_raw'])
    assert (message.header.stamp.sec, message.header.stamp.nanosec,
            message.header.frame_id) == (99, 5, 'odom')
    motion = interpolate_motion(positions, quat_xyzw, times=(stamps - stamps[0]) / 1e9)
    got = assert_timed_equal(message, expected_timed(motion, period))
    # The last point is the last keyframe, at its stamp, off the grid at 0.04 s.
    assert got['times_ns'][-1] == stamps[-1] - stamps[0]
    np.testing.assert_array_equal(got['positions'][-1], positions[-1])
    # Velocities are per second: the positions' central differences agree with them.
    steps = np.diff(got['times_ns'][:-1]) / 1e9
    np.testing.assert_allclose(steps, period, rtol=0, atol=1e-9)
    differences = (got['positions'][2:-1] - got['positions'][:-3]) / (2 * period)
    scale = np.abs(got['velocity']).max()
    np.testing.assert_allclose(differences, got['velocity'][1:-2], rtol=0,
                               atol=1e-2 * scale)


def test_publish_timed_false_stops_the_timed_output(probe):
    positions, quat_xyzw = keyframes(seed=18)
    timed_subscription = probe.subscriptions[4]
    with probe.changed(publish_timed=False):
        # The node destroys its timed publisher: once that is seen, nothing timed can come.
        probe.wait(lambda: timed_subscription.get_publisher_count() == 0,
                   'the timed publisher gone')
        before = probe.counts()['timed_raw']
        answers = probe.send(pose_array(positions, quat_xyzw), timed=False)
        assert answers['trajectory'] is not None and answers['path'] is not None
        assert probe.counts()['timed_raw'] == before
    probe.wait(lambda: timed_subscription.get_publisher_count() == 1,
               'the timed publisher back')
    answers = probe.send(pose_array(positions, quat_xyzw))
    assert timed_of(answers['timed_raw']).points


@pytest.mark.parametrize('values, reason', [
    ({'sample_period': 1e-4},
     '4 s at sample_period=0.0001 give up to 40002 timed points, more than '
     'max_output_poses=%d' % MAX_POSES),
    ({'sample_period': 1e-6, 'max_output_poses': MAX_OUTPUT_POSES_LIMIT},
     'the trajectory_timed message of 4000002 poses (frame_id of 3 bytes) would be %d bytes, '
     'more than max_output_bytes=%d' % (
         stream_encoders.multi_dof_joint_trajectory_size(4000002, ['base_link'], HEADER),
         MAX_OUTPUT_BYTES)),
    ({'keyframe_interval': 1e9},
     'the trajectory_timed message cannot be encoded: its time_from_start would reach 4e+09 '
     's; a Duration holds less than 2147483648 s'),
])
def test_a_timed_output_past_a_limit_rejects_the_input(probe, values, reason):
    positions, quat_xyzw = keyframes(seed=19)
    before = probe.counts()
    with probe.changed(**values):
        status = probe.send(pose_array(positions, quat_xyzw))['diagnostics']
    assert status.level == DiagnosticStatus.ERROR
    assert reason in status.message, status.message
    # Nothing of the rejected input arrives before the next answer, on any output.
    probe.send(pose_array(positions, quat_xyzw))
    for key in ('trajectory', 'trajectory_raw', 'path', 'path_raw', 'timed_raw'):
        assert probe.counts()[key] == before[key] + 1, key
