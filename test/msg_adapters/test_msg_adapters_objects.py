# Copyright 2026 ratmotion_ros developers
#
# Licensed under the Apache License, Version 2.0 (the "License").

"""Message-object adapters (rclpy and rosbags) agree with the CDR path, array for array."""

from types import SimpleNamespace

from geometry_msgs.msg import Pose
from geometry_msgs.msg import PoseArray
from geometry_msgs.msg import PoseStamped
from msg_adapters import AdapterError
from msg_adapters import cdr
from msg_adapters import Header
from msg_adapters import rclpy_msgs
from msg_adapters import rosbags_msgs
from msg_adapters.rosbags_msgs import TYPESTORE
from nav_msgs.msg import Path
import numpy as np
import pytest
from rclpy.serialization import deserialize_message
from rclpy.serialization import serialize_message
from std_msgs.msg import Header as HeaderMsg

RNG = np.random.default_rng(7)
HEADER = Header(1_700_000_000, 123_456_789, 'base_link')


def _rclpy_roundtrip(message, cls):
    return deserialize_message(serialize_message(message), cls)


def _rosbags_roundtrip(message, typename):
    return TYPESTORE.deserialize_cdr(TYPESTORE.serialize_cdr(message, typename), typename)


def _assert_same(first, second, fields):
    for name in fields:
        a, b = getattr(first, name), getattr(second, name)
        if isinstance(a, np.ndarray):
            np.testing.assert_array_equal(a, b)
            assert a.dtype == b.dtype and a.shape == b.shape
        else:
            assert a == b


@pytest.mark.parametrize('count', [0, 1, 6])
def test_pose_array_object_and_cdr_paths_agree(count):
    positions, quat_xyzw = RNG.normal(size=(count, 3)), RNG.normal(size=(count, 4))
    data = cdr.numpy_to_pose_array(positions, quat_xyzw, HEADER)
    via_cdr = cdr.pose_array_to_numpy(data)
    fields = ('header', 'positions', 'quat_xyzw')
    _assert_same(via_cdr, rclpy_msgs.pose_array_to_numpy(deserialize_message(data, PoseArray)),
                 fields)
    _assert_same(via_cdr, rosbags_msgs.pose_array_to_numpy(
        TYPESTORE.deserialize_cdr(data, 'geometry_msgs/msg/PoseArray')), fields)
    _assert_same(via_cdr, rclpy_msgs.pose_array_to_numpy(_rclpy_roundtrip(
        rclpy_msgs.numpy_to_pose_array(positions, quat_xyzw, HEADER), PoseArray)), fields)
    _assert_same(via_cdr, rosbags_msgs.pose_array_to_numpy(_rosbags_roundtrip(
        rosbags_msgs.numpy_to_pose_array(positions, quat_xyzw, HEADER),
        'geometry_msgs/msg/PoseArray')), fields)


@pytest.mark.parametrize('count', [0, 1, 6])
def test_path_object_and_cdr_paths_agree(count):
    positions, quat_xyzw = RNG.normal(size=(count, 3)), RNG.normal(size=(count, 4))
    stamps = 10 ** 9 * np.arange(count) + 17
    frame_ids = tuple('frame%d' % (i % 2 * 10) for i in range(count))
    data = cdr.numpy_to_path(positions, quat_xyzw, stamps, HEADER, frame_ids)
    via_cdr = cdr.path_to_numpy(data)
    fields = ('header', 'positions', 'quat_xyzw', 'stamps_ns', 'frame_ids')
    _assert_same(via_cdr, rclpy_msgs.path_to_numpy(deserialize_message(data, Path)), fields)
    _assert_same(via_cdr, rosbags_msgs.path_to_numpy(
        TYPESTORE.deserialize_cdr(data, 'nav_msgs/msg/Path')), fields)
    _assert_same(via_cdr, rclpy_msgs.path_to_numpy(_rclpy_roundtrip(
        rclpy_msgs.numpy_to_path(positions, quat_xyzw, stamps, HEADER, frame_ids), Path)),
        fields)
    _assert_same(via_cdr, rosbags_msgs.path_to_numpy(_rosbags_roundtrip(
        rosbags_msgs.numpy_to_path(positions, quat_xyzw, stamps, HEADER, frame_ids),
        'nav_msgs/msg/Path')), fields)


def test_pose_stamped_object_and_cdr_paths_agree():
    position, quat_xyzw = RNG.normal(size=3), RNG.normal(size=4)
    data = cdr.numpy_to_pose_stamped(position, quat_xyzw, HEADER)
    via_cdr = cdr.pose_stamped_to_numpy(data)
    fields = ('header', 'position', 'quat_xyzw')
    _assert_same(via_cdr, rclpy_msgs.pose_stamped_to_numpy(
        deserialize_message(data, PoseStamped)), fields)
    _assert_same(via_cdr, rosbags_msgs.pose_stamped_to_numpy(
        TYPESTORE.deserialize_cdr(data, 'geometry_msgs/msg/PoseStamped')), fields)
    _assert_same(via_cdr, rclpy_msgs.pose_stamped_to_numpy(
        rclpy_msgs.numpy_to_pose_stamped(position, quat_xyzw, HEADER)), fields)
    _assert_same(via_cdr, rosbags_msgs.pose_stamped_to_numpy(
        rosbags_msgs.numpy_to_pose_stamped(position, quat_xyzw, HEADER)), fields)


def test_pose_object_and_cdr_paths_agree():
    position, quat_xyzw = RNG.normal(size=3), RNG.normal(size=4)
    data = cdr.numpy_to_pose(position, quat_xyzw)
    expected = cdr.pose_to_numpy(data)
    for module, message in ((rclpy_msgs, deserialize_message(data, Pose)),
                            (rosbags_msgs, TYPESTORE.deserialize_cdr(
                                data, 'geometry_msgs/msg/Pose'))):
        for got, want in zip(module.pose_to_numpy(message), expected):
            np.testing.assert_array_equal(got, want)
        for got, want in zip(module.pose_to_numpy(module.numpy_to_pose(position, quat_xyzw)),
                             expected):
            np.testing.assert_array_equal(got, want)


def test_header_conversions():
    for module, cls in ((rclpy_msgs, HeaderMsg),
                        (rosbags_msgs, TYPESTORE.types['std_msgs/msg/Header'])):
        message = module.header_to_msg(HEADER)
        assert isinstance(message, cls)
        assert module.msg_to_header(message) == HEADER


def test_builders_default_to_an_empty_header():
    assert rclpy_msgs.msg_to_header(
        rclpy_msgs.numpy_to_pose_array(np.zeros((1, 3)), np.ones((1, 4))).header) == Header()
    assert rosbags_msgs.msg_to_header(rosbags_msgs.numpy_to_pose_stamped(
        np.zeros(3), np.ones(4)).header) == Header()
    path = rclpy_msgs.numpy_to_path(np.zeros((2, 3)), np.ones((2, 4)), [0, 1])
    assert rclpy_msgs.path_to_numpy(path).header == Header()


@pytest.mark.parametrize('module', [rclpy_msgs, rosbags_msgs])
def test_builders_reject_a_header_that_is_not_a_header(module):
    with pytest.raises(AdapterError, match='header must be a Header, got dict'):
        module.header_to_msg({'frame_id': 'map'})
    with pytest.raises(AdapterError, match='header must be a Header, got str'):
        module.numpy_to_path(np.zeros((1, 3)), np.ones((1, 4)), [0], 'map')


@pytest.mark.parametrize('reader, typename', [
    (rclpy_msgs.msg_to_header, 'std_msgs/msg/Header'),
    (rclpy_msgs.pose_to_numpy, 'geometry_msgs/msg/Pose'),
    (rclpy_msgs.pose_stamped_to_numpy, 'geometry_msgs/msg/PoseStamped'),
    (rclpy_msgs.pose_array_to_numpy, 'geometry_msgs/msg/PoseArray'),
    (rclpy_msgs.path_to_numpy, 'nav_msgs/msg/Path'),
])
def test_readers_name_the_expected_type(reader, typename):
    with pytest.raises(AdapterError, match=f'expected a {typename} message object, got '
                                           'SimpleNamespace'):
        reader(SimpleNamespace(poses=[]))
