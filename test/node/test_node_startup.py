# Copyright 2026 ratmotion_ros developers
#
# Licensed under the Apache License, Version 2.0 (the "License").

"""Start-up and shutdown of the node process: namespaces, bad parameter files, signals."""

import signal
import time

from geometry_msgs.msg import PoseArray
from msg_adapters import cdr
from msg_adapters import Header
from msg_adapters import rclpy_msgs
import numpy as np
import pytest
from ratmotion_ros.core import SCHEMES
from rclpy.qos import DurabilityPolicy
from rclpy.qos import QoSProfile
from rclpy.qos import ReliabilityPolicy
import ros_env

LATCHED = QoSProfile(depth=1, reliability=ReliabilityPolicy.RELIABLE,
                     durability=DurabilityPolicy.TRANSIENT_LOCAL)


def test_namespace_and_remapping_apply_and_ctrl_c_exits_cleanly(node_env, tmp_path):
    process = ros_env.start_ratmotion_node(
        node_env, tmp_path, ['-r', '__ns:=/robot', '-r', 'keyframes:=planner/keyframes'])
    context = ros_env.init_rclpy()
    try:
        node, executor = ros_env.probe_node(context, 'startup_probe')
        received = []
        subscription = node.create_subscription(
            PoseArray, '/robot/trajectory', received.append, LATCHED)
        publisher = node.create_publisher(PoseArray, '/robot/planner/keyframes', 10)
        assert ros_env.spin_until(
            executor, lambda: publisher.get_subscription_count()
            and subscription.get_publisher_count(), 10.0, process), process.log_text()
        message = rclpy_msgs.numpy_to_pose_array(
            np.array([[0.0, 0, 0], [1, 0, 0], [1, 2, 0]]),
            np.array([[0.0, 0, 0, 1], [0, 0, 0.6, 0.8], [0.6, 0, 0, 0.8]]))
        for _ in range(10):
            publisher.publish(message)
            if ros_env.spin_until(executor, lambda: received, 1.0, process):
                break
        assert received, process.log_text()
        assert len(received[0].poses) == 2 * 20 + 1
        executor.shutdown()
        node.destroy_node()
    finally:
        context.try_shutdown()
        code = process.stop()
    assert code == 0, process.log_text()


@pytest.mark.parametrize('line, reason', [
    ('scheme: g7', "scheme must be one of %s, got 'g7'" % ', '.join(SCHEMES)),
    ('samples_per_segment: 0', 'samples_per_segment'),
])
def test_a_bad_parameter_file_stops_start_up_with_the_reason(node_env, tmp_path, line, reason):
    params = tmp_path / 'bad.yaml'
    params.write_text('ratmotion:\n  ros__parameters:\n    %s\n' % line)
    process = ros_env.start_ratmotion_node(node_env, tmp_path, ['--params-file', str(params)])
    try:
        code = process.process.wait(20)
    finally:
        process.stop()
    assert code == 1
    log = process.log_text()
    assert 'cannot start: ' in log and reason in log, log
    assert 'Traceback' not in log, log


def _wait_for(condition, process, what, timeout=60.0):
    """Poll ``condition()`` (an event outside this process) while the node lives."""
    deadline = time.monotonic() + timeout
    while not condition():
        if process.process.poll() is not None or time.monotonic() > deadline:
            pytest.fail('no %s; node log:\n%s' % (what, process.log_text()))
        time.sleep(0.005)


def _caught_signals(process):
    """Return the signals the process has handlers for (``SigCgt`` of /proc)."""
    with open('/proc/%d/status' % process.process.pid) as status:
        mask = next(line for line in status if line.startswith('SigCgt:')).split()[1]
    return {number for number in signal.Signals if int(mask, 16) >> (number - 1) & 1}


def _assert_stops_cleanly(process, signum):
    """Send ``signum``; the node must exit 0 without a traceback."""
    process.process.send_signal(signum)
    try:
        code = process.process.wait(60)
    finally:
        process.stop()
    log = process.log_text()
    assert code == 0, log
    assert 'Traceback' not in log and 'Error' not in log, log


STOP_SIGNALS = [signal.SIGINT, signal.SIGTERM]


@pytest.mark.parametrize('signum', STOP_SIGNALS)
def test_a_stop_signal_during_start_up_exits_0(node_env, tmp_path, signum):
    process = ros_env.start_ratmotion_node(node_env, tmp_path, [])
    # From the moment the node handles SIGTERM (Python itself handles only SIGINT).
    _wait_for(lambda: signal.SIGTERM in _caught_signals(process), process, 'SIGTERM handler')
    _assert_stops_cleanly(process, signum)


@pytest.mark.parametrize('signum', STOP_SIGNALS)
def test_a_stop_signal_during_the_kernel_warm_up_exits_0(node_env, tmp_path, signum):
    # An empty numba cache: the node compiles, writing each kernel there once compiled.
    cache = tmp_path / 'numba_cache'
    cache.mkdir()
    process = ros_env.start_ratmotion_node(dict(node_env, NUMBA_CACHE_DIR=str(cache)),
                                           tmp_path, [])
    _wait_for(lambda: any(cache.rglob('*.nbi')), process, 'first compiled kernel',
              timeout=300.0)
    _assert_stops_cleanly(process, signum)
    assert 'serving keyframes' not in process.log_text()


class _Sender:
    """The test's node: publishes keyframes to the node and subscribes its trajectory."""

    def __init__(self, process):
        self.process = process
        self.context = ros_env.init_rclpy()
        self.node, self.executor = ros_env.probe_node(self.context, 'signal_probe')
        self.publisher = self.node.create_publisher(PoseArray, 'keyframes', 10)
        self.subscription = self.node.create_subscription(
            PoseArray, 'trajectory', lambda raw: None, LATCHED, raw=True)

    def handshake(self):
        """Resend a small input until the node logs that it serves it."""
        assert ros_env.spin_until(
            self.executor, lambda: self.publisher.get_subscription_count()
            and self.subscription.get_publisher_count(), 30.0, self.process), \
            self.process.log_text()
        small = cdr.numpy_to_pose_array(*_walk(3), Header(1, 0, 'map'))
        for _ in range(10):
            self.publisher.publish(small)
            if self.process.wait_for_log('serving 3 keyframes', 1.0):
                return
        pytest.fail('the node never served; its log:\n' + self.process.log_text())

    def close(self):
        self.executor.shutdown()
        self.node.destroy_node()
        self.context.try_shutdown()


def _walk(count):
    rng = np.random.default_rng(0)
    positions = np.cumsum(rng.normal(size=(count, 3)), axis=0)
    angles = np.cumsum(rng.normal(scale=0.1, size=count))
    quat_xyzw = np.c_[np.zeros((count, 2)), np.sin(angles / 2), np.cos(angles / 2)]
    return positions, quat_xyzw


@pytest.mark.parametrize('signum, line', [
    (signal.SIGTERM, 'serving 30000 keyframes'),
    (signal.SIGINT, 'publishing 2999901 poses'),
    (signal.SIGTERM, 'publishing 2999901 poses'),
])
def test_a_stop_signal_while_serving_3m_poses_exits_0(node_env, tmp_path, signum, line):
    # The debug lines mark the start of the computation and of publishing. The timed output
    # of 30000 s at 0.01 s would pass max_output_bytes.
    process = ros_env.start_ratmotion_node(
        node_env, tmp_path, ['--log-level', 'ratmotion:=debug',
                             '-p', 'samples_per_segment:=100', '-p', 'publish_timed:=false'])
    sender = _Sender(process)
    try:
        sender.handshake()
        sender.publisher.publish(
            cdr.numpy_to_pose_array(*_walk(30000), Header(2, 0, 'map')))
        assert process.wait_for_log(line, 60.0), process.log_text()
        _assert_stops_cleanly(process, signum)
    finally:
        sender.close()
        process.stop()
