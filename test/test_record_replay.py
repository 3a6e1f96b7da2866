# Copyright 2026 ratmotion_ros developers
#
# Licensed under the Apache License, Version 2.0 (the "License").

"""
Replay a sample bag into the running node, record its answers, compare with ``ratmotion_bag``.

The node is started from the colcon install as the node tests start it (loopback DDS through
``ros_env``). Every keyframe message of ``bags/sample_keyframes`` is published as raw CDR, one
at a time; the node's answer is recorded into a new bag with the rosbags writer under the
input's receive timestamp, as a recorder replaying with the bag's clock would. That bag must
equal the batch tool's output for the same input, values within 1e-12.
"""

from diagnostic_msgs.msg import DiagnosticArray
from diagnostic_msgs.msg import DiagnosticStatus
from geometry_msgs.msg import PoseArray
from msg_adapters import cdr
from msg_adapters import Header
from msg_adapters.rosbags_msgs import TYPESTORE
from nav_msgs.msg import Path
import numpy as np
import pytest
from ratmotion_ros.bag_tool.options import BagOptions
from ratmotion_ros.bag_tool.processing import process_bag
from ratmotion_ros.tools import sample_bags as bag_tool_samples
from rclpy.qos import DurabilityPolicy
from rclpy.qos import QoSProfile
from rclpy.qos import ReliabilityPolicy
import ros_env
from rosbags.rosbag2 import Reader
from rosbags.rosbag2 import Writer

SAMPLES = 20
TIMEOUT = 10.0
SOURCE = bag_tool_samples.SOURCE_BAGS / 'sample_keyframes'
LATCHED = QoSProfile(depth=100, reliability=ReliabilityPolicy.RELIABLE,
                     durability=DurabilityPolicy.TRANSIENT_LOCAL)
# Input topic in the bag -> (node input, node output answering it, its type, output topic).
ROUTES = {
    '/keyframes': ('keyframes', 'trajectory', 'geometry_msgs/msg/PoseArray', '/trajectory'),
    '/keyframes_path': ('keyframes_path', 'trajectory_path', 'nav_msgs/msg/Path',
                        '/trajectory_path'),
}


class Recorder:
    """The test's node: replays keyframes into the ratmotion node and keeps its answers."""

    def __init__(self, context, process):
        self.process = process
        self.node, self.executor = ros_env.probe_node(context, 'ratmotion_record_replay')
        self.publishers = {
            'keyframes': self.node.create_publisher(PoseArray, 'keyframes', 10),
            'keyframes_path': self.node.create_publisher(Path, 'keyframes_path', 10),
        }
        self.received = {'trajectory': [], 'trajectory_path': [], 'diagnostics': []}
        self.subscriptions = [
            self.node.create_subscription(PoseArray, 'trajectory',
                                          self.received['trajectory'].append, LATCHED, raw=True),
            self.node.create_subscription(Path, 'trajectory_path',
                                          self.received['trajectory_path'].append, LATCHED,
                                          raw=True),
            self.node.create_subscription(DiagnosticArray, '/diagnostics',
                                          self.received['diagnostics'].append, 10),
        ]

    def wait(self, condition, what):
        if not ros_env.spin_until(self.executor, condition, TIMEOUT, self.process):
            pytest.fail(f'timed out waiting for {what}; node log:\n{self.process.log_text()}')

    def status(self, node_input):
        """Return the last diagnostic status of ``node_input``, or None."""
        for array in reversed(self.received['diagnostics']):
            for status in array.status:
                if status.name == f'ratmotion: {node_input}':
                    return status
        return None

    def answered(self, node_input):
        """Return how many inputs on ``node_input`` the node served or rejected, by its status."""
        status = self.status(node_input)
        values = {} if status is None else {item.key: item.value for item in status.values}
        return int(values.get('served', 0)) + int(values.get('rejected', 0))

    def handshake(self):
        """
        Match every endpoint, then resend keyframes until the node answers, and wait for all.

        Resent inputs carry their attempt as stamp: once one is answered, the later ones
        follow in order on the same writer, so the last attempt's answer is the last answer.
        """
        self.wait(lambda: all(p.get_subscription_count() for p in self.publishers.values())
                  and all(s.get_publisher_count() for s in self.subscriptions)
                  and self.status('keyframes'), 'endpoints')
        positions = np.array([[0.0, 0, 0], [1, 0, 0], [1, 2, 0]])
        quat_xyzw = np.array([[0.0, 0, 0, 1], [0, 0, 0.6, 0.8], [0.6, 0, 0, 0.8]])
        for attempt in range(1, 11):
            self.publishers['keyframes'].publish(
                cdr.numpy_to_pose_array(positions, quat_xyzw, Header(attempt, 0, 'handshake')))
            if ros_env.spin_until(self.executor, lambda: self.answered('keyframes'), 1.0,
                                  self.process):
                break
        else:
            pytest.fail(f'the node never answered; its log:\n{self.process.log_text()}')

        def stamps():
            return [cdr.pose_array_to_numpy(raw).header.sec
                    for raw in self.received['trajectory']]

        self.wait(lambda: attempt in stamps(), 'the last handshake answer')
        self.wait(lambda: self.answered('keyframes') == len(stamps())
                  and len(self.received['trajectory_path']) == len(stamps()),
                  'every handshake answer')

    def send(self, node_input, output, data):
        """Publish one input; return the node's answer on ``output``, or None if rejected."""
        before = {key: len(values) for key, values in self.received.items()}
        answered = self.answered(node_input)
        self.publishers[node_input].publish(data)
        self.wait(lambda: self.answered(node_input) > answered,
                  f'diagnostics for an input on {node_input}')
        if self.status(node_input).level == DiagnosticStatus.ERROR:
            return None
        self.wait(lambda: len(self.received[output]) > before[output], f'an answer on {output}')
        return bytes(self.received[output][-1])

    def close(self):
        self.executor.shutdown()
        self.node.destroy_node()


@pytest.fixture(scope='module')
def node_process(node_env, colcon_install, tmp_path_factory):
    process = ros_env.start_ratmotion_node(
        node_env, tmp_path_factory.mktemp('ratmotion_record_replay'),
        ['--params-file', ros_env.installed_params_file(colcon_install),
         '-p', f'samples_per_segment:={SAMPLES}', '-p', 'scheme:=g2', '-p', 'publish_path:=true'])
    yield process
    assert process.stop() == 0, process.log_text()


@pytest.fixture(scope='module')
def recorder(node_process):
    context = ros_env.init_rclpy()
    recorder = Recorder(context, node_process)
    recorder.handshake()
    yield recorder
    recorder.close()
    context.try_shutdown()


def _replay_and_record(recorder, recorded_bag):
    writer = Writer(recorded_bag, version=9)
    writer.open()
    outputs = {topic: writer.add_connection(output_topic, msgtype, typestore=TYPESTORE)
               for topic, (_, _, msgtype, output_topic) in ROUTES.items()}
    with Reader(SOURCE) as reader:
        inputs = [c for c in reader.connections if c.topic in ROUTES]
        for connection, timestamp, data in reader.messages(inputs):
            node_input, output, _, _ = ROUTES[connection.topic]
            answer = recorder.send(node_input, output, data)
            if answer is not None:
                writer.write(outputs[connection.topic], timestamp, answer)
    writer.close()


def _messages(bag, topic):
    with Reader(bag) as reader:
        connections = [c for c in reader.connections if c.topic == topic]
        return [(timestamp, bytes(data)) for _, timestamp, data in reader.messages(connections)]


def test_recorded_node_output_equals_the_batch_tool_output(recorder, tmp_path):
    _replay_and_record(recorder, tmp_path / 'recorded')
    for topic, (_, _, msgtype, output_topic) in ROUTES.items():
        batch = tmp_path / f'batch{output_topic.replace("/", "_")}'
        process_bag(SOURCE, batch, BagOptions.of(topic=topic, output_topic=output_topic,
                                                 samples_per_segment=SAMPLES))
        recorded, expected = _messages(tmp_path / 'recorded', output_topic), \
            _messages(batch, output_topic)
        assert [t for t, _ in recorded] == [t for t, _ in expected]
        assert len(expected) >= 2
        decode = cdr.path_to_numpy if msgtype.endswith('Path') else cdr.pose_array_to_numpy
        for (_, got), (_, want) in zip(recorded, expected):
            got, want = decode(got), decode(want)
            assert got.header == want.header
            np.testing.assert_allclose(got.positions, want.positions, rtol=0, atol=1e-12)
            np.testing.assert_allclose(got.quat_xyzw, want.quat_xyzw, rtol=0, atol=1e-12)
            if msgtype.endswith('Path'):
                np.testing.assert_array_equal(got.stamps_ns, want.stamps_ns)
                assert got.frame_ids == want.frame_ids
