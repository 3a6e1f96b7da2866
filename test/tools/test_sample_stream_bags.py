# Copyright 2026 ratmotion_ros developers
#
# Licensed under the Apache License, Version 2.0 (the "License").

"""The committed stream sample bags: regenerable by their script, holding the analytic motions."""

import bag_tool_bags as bags
from msg_adapters import stream_decoders
from msg_adapters.rosbags_msgs import TYPESTORE
from msg_adapters.stamps import NS_PER_S
import numpy as np
import pytest
from ratmotion_ros.streams import tf_tree
from ratmotion_ros.tools import sample_bags
from scipy.spatial.transform import Rotation

SAMPLES = sample_bags.SOURCE_BAGS
START = sample_bags.STREAM_START_NS


def _topic(name, topic):
    """Return the connection, receive times (int64) and messages of one topic of a sample."""
    connection, messages = bags.read_bag(SAMPLES / name)[topic]
    return connection, np.array([t for t, _ in messages]), [data for _, data in messages]


def _offsets(rate_hz, duration, gap=None):
    """Nanoseconds after the start at ``rate_hz``, without those strictly inside ``gap``."""
    offsets = np.arange(round(duration * rate_hz) + 1, dtype=np.int64) * (NS_PER_S // rate_hz)
    if gap is None:
        return offsets
    inside = (offsets > gap[0] * NS_PER_S) & (offsets < gap[1] * NS_PER_S)
    return offsets[~inside]


def _body_twist(motion_at, seconds, step=1e-5):
    """Linear and angular velocity in the body frame by central differences, (n, 3) each."""
    before, now, after = motion_at(seconds - step), motion_at(seconds), motion_at(seconds + step)
    rotation = Rotation.from_quat(now.quat_xyzw)
    linear = rotation.inv().apply((after.positions - before.positions) / (2.0 * step))
    derivative = (Rotation.from_quat(after.quat_xyzw).as_matrix()
                  - Rotation.from_quat(before.quat_xyzw).as_matrix()) / (2.0 * step)
    skew = np.einsum('nji,njk->nik', rotation.as_matrix(), derivative)
    return linear, np.stack([skew[:, 2, 1], skew[:, 0, 2], skew[:, 1, 0]], axis=1)


@pytest.mark.parametrize('name', sorted(sample_bags.STREAMS))
def test_committed_stream_bag_is_what_the_script_writes(tmp_path, name):
    """Same topics, types, QoS, receive times and message bytes."""
    sample_bags.write_stream_bag(tmp_path / name, name)
    got, want = bags.read_bag(tmp_path / name), bags.read_bag(SAMPLES / name)
    assert sorted(got) == sorted(want)
    for topic, (connection, messages) in want.items():
        other, other_messages = got[topic]
        assert (other.msgtype, other.ext) == (connection.msgtype, connection.ext)
        assert other_messages == messages
    assert sum(f.stat().st_size for f in (SAMPLES / name).iterdir()) < 100_000


def test_circle_twist_is_the_derivative_of_its_poses_in_the_body_frame():
    seconds = np.linspace(0.0, 16.0, 41)
    linear, angular = _body_twist(sample_bags.circle, seconds)
    motion = sample_bags.circle(seconds)
    np.testing.assert_allclose(linear, motion.linear, rtol=0, atol=1e-8)
    np.testing.assert_allclose(angular, motion.angular, rtol=0, atol=1e-8)
    np.testing.assert_allclose(motion.linear, np.tile([1.0, 0.0, 0.0], (41, 1)), rtol=0, atol=0)
    np.testing.assert_allclose(np.linalg.norm(motion.positions, axis=1), 2.0, rtol=0,
                               atol=1e-15)


@pytest.mark.parametrize('twist, start', [
    (sample_bags.DRONE_TWIST, sample_bags.DRONE_START),
    (sample_bags.DRIFT_TWIST, sample_bags.DRIFT_START),
])
def test_screw_twist_is_constant_in_the_body_frame(twist, start):
    seconds = np.linspace(0.0, 6.0, 31)
    linear, angular = _body_twist(lambda s: sample_bags.screw(s, twist, start), seconds)
    np.testing.assert_allclose(linear, np.tile(twist[0], (31, 1)), rtol=0, atol=1e-8)
    np.testing.assert_allclose(angular, np.tile(twist[1], (31, 1)), rtol=0, atol=1e-8)
    first = sample_bags.screw(np.zeros(1), twist, start)
    np.testing.assert_array_equal(first.positions, [start])
    np.testing.assert_array_equal(first.quat_xyzw, [[0.0, 0.0, 0.0, 1.0]])


def test_pose_stamped_is_the_stop_and_go_circle():
    connection, received, messages = _topic('sample_pose_stamped', '/pose')
    assert connection.msgtype == 'geometry_msgs/msg/PoseStamped'
    stream = stream_decoders.pose_stamped_batch_to_numpy(messages)
    offsets = _offsets(20, 16.0, (10.0, 10.8))
    np.testing.assert_array_equal(stream.stamps_ns, START + offsets)
    np.testing.assert_array_equal(received, stream.stamps_ns + sample_bags.LATENCY_NS)
    assert set(stream.frame_ids) == {'map'}
    # One gap of 0.8 s, after the stamp at 10 s; every other step 50 ms.
    steps = np.diff(stream.stamps_ns)
    assert sorted(set(steps.tolist())) == [50_000_000, 800_000_000]
    assert stream.stamps_ns[np.flatnonzero(steps == 800_000_000)] == [START + 10 * NS_PER_S]
    # The stop: 21 identical poses at 5.0, 5.05, ..., 6.0 s, the circle at 5 s.
    stop = (offsets >= 5 * NS_PER_S) & (offsets <= 6 * NS_PER_S)
    assert stop.sum() == 21
    assert (stream.positions[stop] == stream.positions[stop][0]).all()
    assert (stream.quat_xyzw[stop] == stream.quat_xyzw[stop][0]).all()
    # The circle on the motion's clock: the clock less the stop.
    seconds = offsets / NS_PER_S
    motion_seconds = np.where(seconds > 6.0, seconds - 1.0, np.minimum(seconds, 5.0))
    angle = 0.5 * motion_seconds
    np.testing.assert_allclose(stream.positions,
                               np.stack([2 * np.cos(angle), 2 * np.sin(angle), 0 * angle], 1),
                               rtol=0, atol=1e-15)
    yaw = Rotation.from_quat(stream.quat_xyzw).as_euler('ZYX')[:, 0]
    np.testing.assert_allclose(np.cos(yaw - angle), 0.0, rtol=0, atol=1e-14)
    np.testing.assert_allclose(np.sin(yaw - angle), 1.0, rtol=0, atol=1e-14)


def test_odometry_is_the_stop_and_go_circle_with_its_twist_in_base_link():
    connection, received, messages = _topic('sample_odometry', '/odom')
    assert connection.msgtype == 'nav_msgs/msg/Odometry'
    stream = stream_decoders.odometry_batch_to_numpy(messages)
    pose_stream = stream_decoders.pose_stamped_batch_to_numpy(
        _topic('sample_pose_stamped', '/pose')[2])
    np.testing.assert_array_equal(stream.stamps_ns, pose_stream.stamps_ns)
    np.testing.assert_array_equal(received, stream.stamps_ns + sample_bags.LATENCY_NS)
    np.testing.assert_array_equal(stream.positions, pose_stream.positions)
    np.testing.assert_array_equal(stream.quat_xyzw, pose_stream.quat_xyzw)
    assert (set(stream.frame_ids), set(stream.child_frame_ids)) == ({'odom'}, {'base_link'})
    offsets = stream.stamps_ns - START
    stop = (offsets >= 5 * NS_PER_S) & (offsets <= 6 * NS_PER_S)
    moving = ~stop
    np.testing.assert_array_equal(stream.linear[moving], np.tile([1.0, 0.0, 0.0],
                                                                 (moving.sum(), 1)))
    np.testing.assert_array_equal(stream.angular[moving], np.tile([0.0, 0.0, 0.5],
                                                                  (moving.sum(), 1)))
    np.testing.assert_array_equal(stream.linear[stop], 0.0)
    np.testing.assert_array_equal(stream.angular[stop], 0.0)


def test_pose_with_covariance_is_the_circle():
    connection, received, messages = _topic('sample_pose_with_covariance', '/amcl_pose')
    assert connection.msgtype == 'geometry_msgs/msg/PoseWithCovarianceStamped'
    stream = stream_decoders.pose_with_covariance_stamped_batch_to_numpy(messages)
    offsets = _offsets(10, 16.0)
    np.testing.assert_array_equal(stream.stamps_ns, START + offsets)
    np.testing.assert_array_equal(received, stream.stamps_ns + sample_bags.LATENCY_NS)
    assert set(stream.frame_ids) == {'map'}
    angle = 0.5 * offsets / NS_PER_S
    np.testing.assert_allclose(stream.positions[:, :2],
                               np.stack([2 * np.cos(angle), 2 * np.sin(angle)], 1), rtol=0,
                               atol=1e-15)
    covariance = TYPESTORE.deserialize_cdr(messages[7], connection.msgtype).pose.covariance
    assert covariance.reshape(6, 6)[[0, 0, 1, 1, 5], [0, 1, 0, 1, 5]].tolist() == [
        0.0025, 0.0004, 0.0004, 0.0025, 0.0009]
    assert np.count_nonzero(covariance) == 5


def test_transform_stamped_is_the_drone_screw():
    connection, received, messages = _topic('sample_transform_stamped', '/mocap/drone')
    assert connection.msgtype == 'geometry_msgs/msg/TransformStamped'
    stream = stream_decoders.transform_stamped_batch_to_numpy(messages)
    offsets = _offsets(100, 3.0)
    np.testing.assert_array_equal(stream.stamps_ns, START + offsets)
    np.testing.assert_array_equal(received, stream.stamps_ns + sample_bags.LATENCY_NS)
    assert (set(stream.frame_ids), set(stream.child_frame_ids)) == ({'world'}, {'drone'})
    motion = sample_bags.screw(offsets / NS_PER_S, sample_bags.DRONE_TWIST,
                               sample_bags.DRONE_START)
    np.testing.assert_array_equal(stream.translations, motion.positions)
    np.testing.assert_array_equal(stream.quat_xyzw, motion.quat_xyzw)


def test_tf_bag_holds_the_chain_map_odom_base_link_camera():
    tf_connection, tf_received, tf_messages = _topic('sample_tf', '/tf')
    static_connection, static_received, static_messages = _topic('sample_tf', '/tf_static')
    assert tf_connection.msgtype == static_connection.msgtype == 'tf2_msgs/msg/TFMessage'
    assert static_connection.ext.offered_qos_profiles == [sample_bags._LATCHED]
    assert static_received.tolist() == [START + sample_bags.LATENCY_NS]
    assert np.all(np.diff(tf_received) >= 0)
    dynamic = stream_decoders.tf_message_batch_to_numpy(tf_messages)
    np.testing.assert_array_equal(tf_received, dynamic.stamps_ns + sample_bags.LATENCY_NS)
    edges = tf_tree.tf_edges(dynamic, stream_decoders.tf_message_batch_to_numpy(static_messages))
    chain = tf_tree.find_chain(edges, 'map', 'camera')
    assert [(s.edge.parent, s.edge.child, s.edge.static, s.inverted) for s in chain.steps] == [
        ('map', 'odom', False, False), ('odom', 'base_link', False, False),
        ('base_link', 'camera', True, False)]
    drift, driving, camera = (step.edge for step in chain.steps)
    np.testing.assert_array_equal(drift.stamps_ns, START + _offsets(10, 6.0))
    np.testing.assert_array_equal(driving.stamps_ns, START + _offsets(50, 6.0))
    want = sample_bags.screw((drift.stamps_ns - START) / NS_PER_S, sample_bags.DRIFT_TWIST,
                             sample_bags.DRIFT_START)
    np.testing.assert_array_equal(drift.translations, want.positions)
    np.testing.assert_array_equal(drift.quat_xyzw, want.quat_xyzw)
    want = sample_bags.circle((driving.stamps_ns - START) / NS_PER_S)
    np.testing.assert_array_equal(driving.translations, want.positions)
    np.testing.assert_array_equal(driving.quat_xyzw, want.quat_xyzw)
    np.testing.assert_array_equal(camera.translations, [[0.25, 0.0, 0.4]])
    np.testing.assert_allclose(
        Rotation.from_quat(camera.quat_xyzw).as_rotvec(), [[0.0, np.radians(15.0), 0.0]],
        rtol=0, atol=1e-15)
