# Copyright 2026 ratmotion_ros developers
#
# Licensed under the Apache License, Version 2.0 (the "License").

"""
Replay a sample bag into the running node, record its answers, compare with ``ratmotion_bag``.

The node is started from the colcon install as the node tests start it (loopback DDS, the
probe of ``conftest.py``). Every keyframe message of ``bags/sample_keyframes`` is published
as raw CDR, one at a time; the node's answer is recorded into a new bag with the rosbags
writer under the input's receive timestamp, as a recorder replaying with the bag's clock
would. That bag must
equal the batch tool's output for the same input, values within 1e-12.
"""

from msg_adapters import cdr
from msg_adapters.rosbags_msgs import TYPESTORE
import numpy as np
from ratmotion_ros.bag_tool.options import BagOptions
from ratmotion_ros.bag_tool.processing import process_bag
from ratmotion_ros.tools import sample_bags as bag_tool_samples
from rosbags.rosbag2 import Reader
from rosbags.rosbag2 import Writer

SAMPLES = 20
SOURCE = bag_tool_samples.SOURCE_BAGS / 'sample_keyframes'
# Input topic in the bag -> (node input, the probe's key of the answer, its type, output topic).
ROUTES = {
    '/keyframes': ('keyframes', 'trajectory_raw', 'geometry_msgs/msg/PoseArray', '/trajectory'),
    '/keyframes_path': ('keyframes_path', 'path_raw', 'nav_msgs/msg/Path', '/trajectory_path'),
}
NODE_PARAMETERS = {'samples_per_segment': SAMPLES, 'scheme': 'g2', 'publish_path': 'true'}


def _replay_and_record(probe, recorded_bag):
    writer = Writer(recorded_bag, version=9)
    writer.open()
    outputs = {topic: writer.add_connection(output_topic, msgtype, typestore=TYPESTORE)
               for topic, (_, _, msgtype, output_topic) in ROUTES.items()}
    with Reader(SOURCE) as reader:
        inputs = [c for c in reader.connections if c.topic in ROUTES]
        for connection, timestamp, data in reader.messages(inputs):
            node_input, answer_key, _, _ = ROUTES[connection.topic]
            answer = probe.send(bytes(data), node_input)[answer_key]
            if answer is not None:
                writer.write(outputs[connection.topic], timestamp, bytes(answer))
    writer.close()


def _messages(bag, topic):
    with Reader(bag) as reader:
        connections = [c for c in reader.connections if c.topic == topic]
        return [(timestamp, bytes(data)) for _, timestamp, data in reader.messages(connections)]


def test_recorded_node_output_equals_the_batch_tool_output(probe, tmp_path):
    _replay_and_record(probe, tmp_path / 'recorded')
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
