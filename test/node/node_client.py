# Copyright 2026 ratmotion_ros developers
#
# Licensed under the Apache License, Version 2.0 (the "License").

"""
The tests' own node beside the ratmotion node: it publishes inputs and records every output.

One :class:`Probe` serves a test module (the ``probe`` fixture of ``conftest.py``); its node
and the ratmotion node meet over loopback DDS (``ros_env``).
"""

from contextlib import contextmanager

from diagnostic_msgs.msg import DiagnosticArray
from diagnostic_msgs.msg import DiagnosticStatus
from geometry_msgs.msg import PoseArray
from message_types import MULTI_DOF
from msg_adapters import Header
from msg_adapters import rclpy_msgs
from msg_adapters.rosbags_msgs import TYPESTORE
from nav_msgs.msg import Path
import numpy as np
import pytest
from rclpy.parameter import Parameter
from rclpy.parameter import parameter_value_to_python
from rclpy.parameter_client import AsyncParameterClient
from rclpy.qos import DurabilityPolicy
from rclpy.qos import QoSProfile
from rclpy.qos import ReliabilityPolicy
import ros_env
from scipy.spatial.transform import Rotation
from trajectory_msgs.msg import MultiDOFJointTrajectory

TIMEOUT = 10.0
# Deep enough that no answer the test waits for is replaced unread, a burst's included.
DEEP = QoSProfile(depth=5000, reliability=ReliabilityPolicy.RELIABLE,
                  durability=DurabilityPolicy.TRANSIENT_LOCAL)
HEADER = Header(12, 345, 'map')
INPUT_TOPICS = ('keyframes', 'keyframes_path')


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


def timed_of(data):
    """Decode ``trajectory_timed`` CDR bytes with rosbags."""
    return TYPESTORE.deserialize_cdr(data, MULTI_DOF)


def values_of(status):
    return {item.key: item.value for item in status.values}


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
            self._record('trajectory', PoseArray, DEEP, False),
            self._record('trajectory_raw', PoseArray, DEEP, True, 'trajectory'),
            self._record('path', Path, DEEP, False, 'trajectory_path'),
            self._record('path_raw', Path, DEEP, True, 'trajectory_path'),
            self._record('timed_raw', MultiDOFJointTrajectory, DEEP, True, 'trajectory_timed'),
            self._record('diagnostics', DiagnosticArray, 100, False, '/diagnostics'),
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

    def status(self, topic):
        """Return the last diagnostic status of input ``topic``, or None."""
        for array in reversed(self.received['diagnostics']):
            for status in array.status:
                if status.name == 'ratmotion: ' + topic:
                    return status
        return None

    def counter(self, topic, *keys):
        """Sum of the counters ``keys`` in the last status of ``topic`` (0 before any)."""
        status = self.status(topic)
        values = {} if status is None else values_of(status)
        return sum(int(values.get(key, 0)) for key in keys)

    def answered(self, topic):
        return self.counter(topic, 'served', 'rejected')

    def handshake(self):
        """
        Wait until both sides of every topic have matched and every answer has arrived.

        Our side having matched does not mean the node's has, so each input is resent until
        answered. Resent inputs are told apart by their stamp; once one is answered, the later
        ones follow in order on the same writer, and the wait lasts until the last one's.
        """
        self.wait(lambda: all(p.get_subscription_count() for p in self.inputs.values())
                  and all(s.get_publisher_count() for s in self.subscriptions)
                  and self.status('keyframes') and self.status('keyframes_path'),
                  "the node's endpoints and first statuses")
        positions, quat_xyzw = keyframes()
        stamps = np.arange(len(positions), dtype=np.int64) * 10 ** 9
        for topic in INPUT_TOPICS:
            before = self.answered(topic)
            for attempt in range(1, 11):
                header = Header(attempt, 0, 'handshake ' + topic)
                self.inputs[topic].publish(
                    pose_array(positions, quat_xyzw, header) if topic == 'keyframes' else
                    rclpy_msgs.numpy_to_path(positions, quat_xyzw, stamps, header))
                if ros_env.spin_until(self.executor, lambda: self.answered(topic) > before,
                                      1.0, self.process):
                    break
            else:
                pytest.fail('no answer on %s; node log:\n%s' % (topic, self.process.log_text()))
            frame_id = header.frame_id
            self.wait(lambda: all(attempt in self.stamps_of(key, frame_id)
                                  for key in ('trajectory', 'path', 'timed_raw')),
                      'the last handshake answer on %s' % topic)
            self.wait(lambda: self.answered(topic) - before
                      == len(self.stamps_of('trajectory', frame_id)),
                      'the diagnostics of every handshake answer on %s' % topic)

    def stamps_of(self, key, frame_id):
        """Header seconds of the messages received on ``key`` with header ``frame_id``."""
        messages = self.received[key]
        if key == 'timed_raw':
            messages = map(timed_of, messages)
        return [m.header.stamp.sec for m in messages if m.header.frame_id == frame_id]

    def send(self, message, topic='keyframes', path=True, timed=True):
        """
        Publish one input and wait for the node's answer.

        :param message: message object or CDR bytes.
        :param topic: ``'keyframes'`` or ``'keyframes_path'``.
        :param path: whether a served input must also be answered on ``trajectory_path``.
        :param timed: whether a served input must also be answered on ``trajectory_timed``.
        :return: the diagnostic status and what arrived on the other topics, keyed as
            ``received`` (``None`` where nothing arrived).
        """
        before = self.counts()
        answered = self.answered(topic)
        self.inputs[topic].publish(message)
        self.wait(lambda: self.answered(topic) > answered, 'diagnostics')
        status = self.status(topic)
        if status.level != DiagnosticStatus.ERROR:
            wanted = (['trajectory', 'trajectory_raw'] + (['path', 'path_raw'] if path else [])
                      + (['timed_raw'] if timed else []))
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

    @contextmanager
    def changed(self, **values):
        """Set parameters for the ``with`` block, then set their old values back."""
        old = {name: self.get_parameter(name) for name in values}
        assert all(result.successful for result in self.set_parameters(**values))
        try:
            yield
        finally:
            assert all(result.successful for result in self.set_parameters(**old))

    def get_parameter(self, name):
        future = self.parameters.get_parameters([name])
        self.executor.spin_until_future_complete(future, timeout_sec=TIMEOUT)
        assert future.done(), 'no answer from the parameter service'
        return parameter_value_to_python(future.result().values[0])

    def set_qos_depth(self, depth):
        """Set ``qos_depth``; wait until the recreated publishers have republished."""
        keys = ('trajectory', 'trajectory_raw', 'path', 'path_raw', 'timed_raw')
        before = self.counts()
        assert self.set_parameters(qos_depth=depth)[0].successful
        self.wait(lambda: all(self.counts()[key] > before[key] for key in keys),
                  'the trajectory republished on the new publishers')

    def close(self):
        self.executor.shutdown()
        self.node.destroy_node()
