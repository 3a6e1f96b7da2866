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
from msg_adapters.rosbags_msgs import TYPESTORE
from nav_msgs.msg import Path
import numpy as np
import pytest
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
LATCHED = QoSProfile(depth=10, reliability=ReliabilityPolicy.RELIABLE,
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

    def handshake(self, data):
        """Match every endpoint, then resend ``data`` until the node answers it."""
        self.wait(lambda: all(p.get_subscription_count() for p in self.publishers.values())
                  and all(s.get_publisher_count() for s in self.subscriptions), 'endpoints')
        for _ in range(10):
            before = len(self.received['diagnostics'])
            self.publishers['keyframes'].publish(data)
            if ros_env.spin_until(self.executor,
                                  lambda: len(self.received['diagnostics']) > before, 1.0):
                break
        else:
            pytest.fail(f'the node never answered; its log:\n{self.process.log_text()}')
        # Let the answers to the handshake arrive before anything is counted.
        ros_env.spin_until(self.executor, lambda: False, 0.3)

    def send(self, node_input, output, data):
        """Publish one input; return the node's answer on ``output``, or None if rejected."""
        before = {key: len(values) for key, values in self.received.items()}
        self.publishers[node_input].publish(data)
        self.wait(lambda: len(self.received['diagnostics']) > before['diagnostics'],
                  f'diagnostics for an input on {node_input}')
        if self.received['diagnostics'][-1].status[0].level == DiagnosticStatus.ERROR:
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
    with Reader(SOURCE) as reader:
        first = next(data for connection, _, data in reader.messages()
                     if connection.topic == '/keyframes')
    recorder.handshake(first)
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
        process_bag(SOURCE, batch, topic=topic, output_topic=output_topic,
                    samples_per_segment=SAMPLES)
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
