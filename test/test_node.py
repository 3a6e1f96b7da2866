# Copyright 2026 ratmotion_ros developers
#
# Licensed under the Apache License, Version 2.0 (the "License").

"""
The ratmotion node in its own process, driven through its topics and parameter services.

One node process serves the whole module; it is started from the colcon install the way
``ros2 run ratmotion_ros ratmotion_node`` starts it, with the installed parameter file.
"""

from diagnostic_msgs.msg import DiagnosticArray
from diagnostic_msgs.msg import DiagnosticStatus
from geometry_msgs.msg import PoseArray
from msg_adapters import cdr
from msg_adapters import Header
from msg_adapters import rclpy_msgs
from nav_msgs.msg import Path
import numpy as np
import pytest
from ratmotion_ros.core import interpolate_motion
from rclpy.parameter import Parameter
from rclpy.parameter import parameter_value_to_python
from rclpy.parameter_client import AsyncParameterClient
from rclpy.qos import DurabilityPolicy
from rclpy.qos import QoSProfile
from rclpy.qos import ReliabilityPolicy
import ros_env
from scipy.spatial.transform import Rotation

SAMPLES = 6
MAX_POSES = 5000
TIMEOUT = 10.0
LATCHED = QoSProfile(depth=1, reliability=ReliabilityPolicy.RELIABLE,
                     durability=DurabilityPolicy.TRANSIENT_LOCAL)
HEADER = Header(12, 345, 'map')


def keyframes(count=5, seed=0):
    """Return generic keyframes: positions ``(count, 3)`` and unit ``quat_xyzw (count, 4)``."""
    rng = np.random.default_rng(seed)
    positions = np.cumsum(rng.normal(size=(count, 3)), axis=0)
    rotations = Rotation.from_rotvec(np.cumsum(rng.normal(scale=0.4, size=(count, 3)), axis=0))
    return positions, rotations.as_quat()


def pose_array(positions, quat_xyzw, header=HEADER):
    return rclpy_msgs.numpy_to_pose_array(positions, quat_xyzw, header)


def trajectory_of(message):
    """Return ``(positions, quat_xyzw)`` of a PoseArray message object."""
    data = rclpy_msgs.pose_array_to_numpy(message)
    return data.positions, data.quat_xyzw


class Probe:
    """The test's own node: publishes keyframes, records everything the node publishes."""

    def __init__(self, context, process):
        self.process = process
        self.node, self.executor = ros_env.probe_node(context, 'ratmotion_test_probe')
        self.inputs = {
            'keyframes': self.node.create_publisher(PoseArray, 'keyframes', 10),
            'keyframes_path': self.node.create_publisher(Path, 'keyframes_path', 10),
        }
        self.received = {}
        self.subscriptions = [
            self._record('trajectory', PoseArray, LATCHED, False),
            self._record('trajectory_raw', PoseArray, LATCHED, True, 'trajectory'),
            self._record('path', Path, LATCHED, False, 'trajectory_path'),
            self._record('path_raw', Path, LATCHED, True, 'trajectory_path'),
            self._record('diagnostics', DiagnosticArray, 10, False, '/diagnostics'),
        ]
        self.parameters = AsyncParameterClient(self.node, 'ratmotion')

    def _record(self, key, msg_type, qos, raw, topic=None):
        self.received[key] = []
        return self.node.create_subscription(
            msg_type, topic or key, self.received[key].append, qos, raw=raw)

    def wait(self, condition, what, timeout=TIMEOUT):
        """Spin until ``condition()``; fail with the node's log otherwise."""
        if not ros_env.spin_until(self.executor, condition, timeout, self.process):
            pytest.fail('timed out waiting for %s; node log:\n%s'
                        % (what, self.process.log_text()))

    def counts(self):
        return {key: len(values) for key, values in self.received.items()}

    def handshake(self):
        """Wait until both sides of every topic have matched, then until inputs are answered."""
        self.wait(lambda: all(p.get_subscription_count() for p in self.inputs.values())
                  and all(s.get_publisher_count() for s in self.subscriptions),
                  "the node's endpoints")
        # Our side having matched does not mean the node's has: resend until answered.
        positions, quat_xyzw = keyframes()
        stamps = np.arange(len(positions), dtype=np.int64) * 10 ** 9
        for topic, message in (
                ('keyframes', pose_array(positions, quat_xyzw)),
                ('keyframes_path', rclpy_msgs.numpy_to_path(positions, quat_xyzw, stamps))):
            for _ in range(10):
                before = self.counts()['diagnostics']
                self.inputs[topic].publish(message)
                if ros_env.spin_until(self.executor,
                                      lambda: self.counts()['diagnostics'] > before, 1.0):
                    break
            else:
                pytest.fail('no answer on %s; node log:\n%s' % (topic, self.process.log_text()))
        self.settle()

    def settle(self, seconds=0.2):
        """Spin for a while so that stray messages arrive before counts are compared."""
        ros_env.spin_until(self.executor, lambda: False, seconds)

    def send(self, message, topic='keyframes', path=True):
        """
        Publish one input and wait for the node's answer.

        :param message: message object or CDR bytes.
        :param topic: ``'keyframes'`` or ``'keyframes_path'``.
        :param path: whether a served input must also be answered on ``trajectory_path``.
        :return: the diagnostic status and what arrived on the other topics, keyed as
            ``received`` (``None`` where nothing arrived).
        """
        before = self.counts()
        self.inputs[topic].publish(message)
        self.wait(lambda: self.counts()['diagnostics'] > before['diagnostics'], 'diagnostics')
        status = self.received['diagnostics'][-1].status[0]
        if status.level != DiagnosticStatus.ERROR:
            wanted = ['trajectory', 'trajectory_raw'] + (['path', 'path_raw'] if path else [])
            self.wait(lambda: all(self.counts()[key] > before[key] for key in wanted),
                      'the trajectory')
        answers = {key: self.received[key][-1] if self.counts()[key] > before[key] else None
                   for key in self.received}
        answers['diagnostics'] = status
        return answers

    def set_parameters(self, **values):
        future = self.parameters.set_parameters(
            [Parameter(name, value=value) for name, value in values.items()])
        self.executor.spin_until_future_complete(future, timeout_sec=TIMEOUT)
        assert future.done(), 'no answer from the parameter service'
        return future.result().results

    def get_parameter(self, name):
        future = self.parameters.get_parameters([name])
        self.executor.spin_until_future_complete(future, timeout_sec=TIMEOUT)
        assert future.done(), 'no answer from the parameter service'
        return parameter_value_to_python(future.result().values[0])

    def set_qos_depth(self, depth):
        """Set ``qos_depth``; wait until the recreated publishers have republished."""
        keys = ('trajectory', 'trajectory_raw', 'path', 'path_raw')
        before = self.counts()
        assert self.set_parameters(qos_depth=depth)[0].successful
        self.wait(lambda: all(self.counts()[key] > before[key] for key in keys),
                  'the trajectory republished on the new publishers')

    def close(self):
        self.executor.shutdown()
        self.node.destroy_node()


@pytest.fixture(scope='module')
def node_process(node_env, colcon_install, tmp_path_factory):
    process = ros_env.start_ratmotion_node(
        node_env, tmp_path_factory.mktemp('ratmotion_node'),
        ['--params-file', ros_env.installed_params_file(colcon_install),
         '-p', 'samples_per_segment:=%d' % SAMPLES, '-p', 'max_output_poses:=%d' % MAX_POSES])
    yield process
    assert process.stop() == 0, process.log_text()


@pytest.fixture(scope='module')
def probe(node_process):
    context = ros_env.init_rclpy()
    probe = Probe(context, node_process)
    assert probe.parameters.wait_for_services(timeout_sec=TIMEOUT)
    probe.handshake()
    yield probe
    probe.close()
    context.try_shutdown()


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


def test_diagnostics_report_what_the_library_reports(probe):
    # Constant orientation: the library falls back on every segment (WARN).
    straight = (np.array([[0, 0, 0], [1, 1, 0], [2, 4, 0], [3, 9, 0.0]]),
                np.tile([0, 0, 0, 1.0], (4, 1)))
    levels = set()
    for positions, quat_xyzw in (straight, keyframes(seed=5)):
        report = interpolate_motion(positions, quat_xyzw).report
        status = probe.send(pose_array(positions, quat_xyzw))['diagnostics']
        values = {item.key: item.value for item in status.values}
        assert values['keyframes'] == str(len(positions))
        assert values['segments'] == str(len(positions) - 1)
        assert values['output poses'] == str((len(positions) - 1) * SAMPLES + 1)
        assert values['perturbed knots'] == ', '.join(map(str, report.perturbed_knots))
        assert values['fallback segments'] == ', '.join(map(str, report.fallback_segments))
        assert float(values['processing time ms']) > 0.0
        adjusted = len(report.perturbed_knots) or len(report.fallback_segments)
        assert status.level == (DiagnosticStatus.WARN if adjusted else DiagnosticStatus.OK)
        levels.add(status.level)
    assert levels == {DiagnosticStatus.OK, DiagnosticStatus.WARN}


def _with(index, value, array):
    array = np.array(array)
    array[index] = value
    return array


def _bad_inputs():
    positions, quat_xyzw = keyframes()
    stamps = np.arange(len(positions), dtype=np.int64) * 10 ** 9
    many = keyframes(count=MAX_POSES // SAMPLES + 2)
    return {
        'empty': ('keyframes', pose_array(positions[:0], quat_xyzw[:0]),
                  'at least 2 keyframes'),
        'one pose': ('keyframes', pose_array(positions[:1], quat_xyzw[:1]),
                     'at least 2 keyframes'),
        'nan position': ('keyframes', pose_array(_with((2, 1), np.nan, positions), quat_xyzw),
                         'positions[2] contains NaN or inf'),
        'zero quaternion': ('keyframes', pose_array(positions, _with(3, 0.0, quat_xyzw)),
                            'quat_xyzw[3] is a zero quaternion'),
        'duplicate keyframes': ('keyframes',
                                pose_array(np.repeat(positions, 2, axis=0),
                                           np.repeat(quat_xyzw, 2, axis=0)),
                                'keyframes 0 and 1 of positions/quat_xyzw are identical'),
        'too many poses': ('keyframes', pose_array(*many), 'max_output_poses=%d' % MAX_POSES),
        'duplicate stamps': ('keyframes_path',
                             rclpy_msgs.numpy_to_path(positions, quat_xyzw,
                                                      _with(2, stamps[1], stamps)),
                             'times must be strictly increasing'),
        'decreasing stamps': ('keyframes_path',
                              rclpy_msgs.numpy_to_path(positions, quat_xyzw, stamps[::-1]),
                              'times must be strictly increasing'),
        'truncated bytes': ('keyframes',
                            cdr.numpy_to_pose_array(positions, quat_xyzw, HEADER)[:-9],
                            'truncated'),
        'truncated path bytes': ('keyframes_path',
                                 cdr.numpy_to_path(positions, quat_xyzw, stamps, HEADER)[:-9],
                                 'truncated'),
    }


BAD_INPUTS = _bad_inputs()


@pytest.mark.parametrize('case', sorted(BAD_INPUTS))
def test_bad_input_is_rejected_and_the_next_input_served(probe, case):
    topic, message, reason = BAD_INPUTS[case]
    before = probe.counts()
    status = probe.send(message, topic)['diagnostics']
    assert status.level == DiagnosticStatus.ERROR
    assert reason in status.message, status.message
    assert probe.process.wait_for_log('rejected input on %s: ' % topic), probe.process.log_text()
    assert reason in probe.process.log_text()

    positions, quat_xyzw = keyframes(seed=6)
    answers = probe.send(pose_array(positions, quat_xyzw))
    assert answers['diagnostics'].level != DiagnosticStatus.ERROR
    probe.settle()
    # The valid input after it arrived; had the rejected one published, there would be two.
    assert probe.counts()['trajectory'] == before['trajectory'] + 1
    _, want_positions, want_quat = interpolate_motion(positions, quat_xyzw).sample(SAMPLES)
    assert_same_motion(answers['trajectory'], want_positions, want_quat)


def test_too_many_poses_are_rejected_before_computing(probe):
    positions, quat_xyzw = keyframes(count=50)
    try:
        assert probe.set_parameters(samples_per_segment=1_000_000)[0].successful
        status = probe.send(pose_array(positions, quat_xyzw))['diagnostics']
    finally:
        assert probe.set_parameters(samples_per_segment=SAMPLES)[0].successful
    assert status.level == DiagnosticStatus.ERROR
    assert '49000001 poses' in status.message
    # Building 49 million poses would take seconds and gigabytes; the check takes none.
    values = {item.key: item.value for item in status.values}
    assert float(values['processing time ms']) < 500.0


def test_a_repeated_cause_is_logged_once_per_period(probe):
    positions, quat_xyzw = keyframes()
    line = 'quat_xyzw[1] contains NaN or inf'
    for _ in range(3):
        status = probe.send(pose_array(positions, _with((1, 2), np.inf, quat_xyzw)))
        assert status['diagnostics'].level == DiagnosticStatus.ERROR
        assert line in status['diagnostics'].message
    assert probe.process.wait_for_log(line)
    probe.settle()
    assert probe.process.log_text().count(line) == 1


def test_a_late_subscriber_gets_the_last_trajectory(probe):
    positions, quat_xyzw = keyframes(seed=7)
    answers = probe.send(pose_array(positions, quat_xyzw))
    late = []
    late_path = []
    subscriptions = [
        probe.node.create_subscription(PoseArray, 'trajectory', late.append, LATCHED),
        probe.node.create_subscription(Path, 'trajectory_path', late_path.append, LATCHED)]
    probe.wait(lambda: late and late_path, 'the latched trajectory')
    assert_same_motion(late[0], *trajectory_of(answers['trajectory']), atol=0)
    assert len(late_path[0].poses) == len(late[0].poses)
    for subscription in subscriptions:
        probe.node.destroy_subscription(subscription)


def test_a_parameter_change_applies_to_the_next_input(probe):
    positions, quat_xyzw = keyframes(seed=8)
    try:
        results = probe.set_parameters(samples_per_segment=3, scheme='c2')
        assert all(result.successful for result in results)
        answers = probe.send(pose_array(positions, quat_xyzw))
    finally:
        probe.set_parameters(samples_per_segment=SAMPLES, scheme='g2')
    _, want_positions, want_quat = interpolate_motion(
        positions, quat_xyzw, scheme='c2').sample(3)
    assert_same_motion(answers['trajectory'], want_positions, want_quat)


@pytest.mark.parametrize('name, value, reason', [
    ('scheme', 'g7', "scheme 'g7' is not one of"),
    ('samples_per_segment', 0, 'out of range'),
    ('samples_per_segment', 'ten', 'Wrong parameter type'),
    ('qos_depth', 0, 'out of range'),
    ('max_output_poses', 1, 'out of range'),
    ('publish_path', 1, 'Wrong parameter type'),
])
def test_a_rejected_parameter_keeps_the_old_value(probe, name, value, reason):
    old = probe.get_parameter(name)
    (result,) = probe.set_parameters(**{name: value})
    assert not result.successful
    assert reason in result.reason
    assert probe.get_parameter(name) == old


def test_publish_path_false_stops_the_path(probe):
    positions, quat_xyzw = keyframes(seed=9)
    try:
        assert probe.set_parameters(publish_path=False)[0].successful
        before = probe.counts()['path']
        answers = probe.send(pose_array(positions, quat_xyzw), path=False)
        probe.settle()
        assert answers['trajectory'] is not None
        assert probe.counts()['path'] == before
    finally:
        assert probe.set_parameters(publish_path=True)[0].successful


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
