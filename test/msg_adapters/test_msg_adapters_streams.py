# Copyright 2026 ratmotion_ros developers
#
# Licensed under the Apache License, Version 2.0 (the "License").

"""CDR of the stream types (stream_decoders, stream_encoders) against rosbags, value for value."""

import re

from message_types import MULTI_DOF
from message_types import ODOMETRY
from message_types import POINT_STAMPED
from message_types import POSE_STAMPED
from message_types import POSE_WITH_COVARIANCE
from message_types import TF_MESSAGE
from message_types import TRANSFORM_STAMPED
from msg_adapters import AdapterError
from msg_adapters import cdr
from msg_adapters import CdrError
from msg_adapters import Header
from msg_adapters import stream_decoders
from msg_adapters import stream_encoders
from msg_adapters.rosbags_msgs import TYPESTORE
from msg_adapters.stamps import NS_PER_S
from msg_adapters.stream_data import join_streams
from msg_adapters.stream_data import MalformedMessage
from msg_adapters.stream_data import OdometryData
from msg_adapters.stream_data import OdometryStream
from msg_adapters.stream_data import PoseStream
from msg_adapters.stream_data import TransformStampedData
from msg_adapters.stream_data import TransformStream
import numpy as np
import pytest

RNG = np.random.default_rng(20261215)
# Epoch stamps of 2023.
T0 = 1_700_000_000 * NS_PER_S + 123_456_789
TYPES = TYPESTORE.types
# Frame id lengths 0, 1, 3, 4, 5, 8 and 100 bytes, and multi-byte UTF-8.
FRAMES = ['', 'm', 'map', 'odom', 'odom2', 'base_lnk', 'f' * 100, 'kamera_\u00fc\u00df']


def _time(stamp_ns):
    sec, nanosec = divmod(int(stamp_ns), 10 ** 9)
    return TYPES['builtin_interfaces/msg/Time'](sec=sec, nanosec=nanosec)


def _header(stamp_ns, frame_id):
    return TYPES['std_msgs/msg/Header'](stamp=_time(stamp_ns), frame_id=frame_id)


def _vector(name, values):
    return TYPES[name](*map(float, values))


def _pose(position, quat_xyzw):
    return TYPES['geometry_msgs/msg/Pose'](
        position=_vector('geometry_msgs/msg/Point', position),
        orientation=_vector('geometry_msgs/msg/Quaternion', quat_xyzw))


def _twist(linear, angular):
    return TYPES['geometry_msgs/msg/Twist'](
        linear=_vector('geometry_msgs/msg/Vector3', linear),
        angular=_vector('geometry_msgs/msg/Vector3', angular))


def _transform(translation, quat_xyzw):
    return TYPES['geometry_msgs/msg/Transform'](
        translation=_vector('geometry_msgs/msg/Vector3', translation),
        rotation=_vector('geometry_msgs/msg/Quaternion', quat_xyzw))


def _transform_stamped(stamp, frame_id, child, translation, quat_xyzw):
    return TYPES[TRANSFORM_STAMPED](header=_header(stamp, frame_id), child_frame_id=child,
                                    transform=_transform(translation, quat_xyzw))


def _covariance():
    return RNG.normal(size=36)


def _rows(count, width):
    return RNG.normal(size=(count, width))


def _stamps(count):
    return np.sort(RNG.integers(-2 ** 31 * 10 ** 9, 2 ** 31 * 10 ** 9, count))


def _serialized(message, typename):
    """Little- and big-endian bytes of a rosbags message."""
    return tuple(bytes(TYPESTORE.serialize_cdr(message, typename, little_endian=little))
                 for little in (True, False))


def _rosbags_bytes(data, typename):
    """Bytes rosbags writes for the message it reads from ``data``: ours must equal them."""
    return bytes(TYPESTORE.serialize_cdr(TYPESTORE.deserialize_cdr(data, typename), typename))


@pytest.mark.parametrize('frame_id', FRAMES)
def test_pose_with_covariance_stamped_decodes_the_pose_part(frame_id):
    stamps, positions, quat_xyzw = _stamps(3), _rows(3, 3), _rows(3, 4)
    messages = [TYPES[POSE_WITH_COVARIANCE](header=_header(stamp, frame_id), pose=TYPES[
        'geometry_msgs/msg/PoseWithCovariance'](pose=_pose(p, q), covariance=_covariance()))
        for stamp, p, q in zip(stamps, positions, quat_xyzw)]
    for order in range(2):
        data = [_serialized(message, POSE_WITH_COVARIANCE)[order] for message in messages]
        single = stream_decoders.pose_with_covariance_stamped_to_numpy(data[1])
        assert single.header == Header.from_stamp_ns(int(stamps[1]), frame_id)
        np.testing.assert_array_equal(single.position, positions[1])
        np.testing.assert_array_equal(single.quat_xyzw, quat_xyzw[1])
        stream = stream_decoders.pose_with_covariance_stamped_batch_to_numpy(data)
        _assert_pose_stream(stream, stamps, (frame_id,) * 3, positions, quat_xyzw)


def _assert_pose_stream(stream, stamps, frame_ids, positions, quat_xyzw):
    assert isinstance(stream, PoseStream)
    np.testing.assert_array_equal(stream.stamps_ns, stamps)
    assert stream.frame_ids == frame_ids
    np.testing.assert_array_equal(stream.positions, positions)
    np.testing.assert_array_equal(stream.quat_xyzw, quat_xyzw)
    np.testing.assert_array_equal(stream.message_indices, np.arange(len(stamps)))
    assert stream.skipped == ()


@pytest.mark.parametrize('frame_id', FRAMES)
@pytest.mark.parametrize('count', [0, 1, 4])
def test_pose_stamped_batch_round_trip(frame_id, count):
    stamps, positions, quat_xyzw = _stamps(count), _rows(count, 3), _rows(count, 4)
    ours = stream_encoders.numpy_to_pose_stamped_batch(stamps, positions, quat_xyzw, frame_id)
    assert len(ours) == count
    assert ours == [_rosbags_bytes(data, POSE_STAMPED) for data in ours]
    for order in range(2):
        data = [_serialized(TYPES[POSE_STAMPED](header=_header(s, frame_id), pose=_pose(p, q)),
                            POSE_STAMPED)[order]
                for s, p, q in zip(stamps, positions, quat_xyzw)]
        stream = stream_decoders.pose_stamped_batch_to_numpy(data)
        _assert_pose_stream(stream, stamps, (frame_id,) * count, positions, quat_xyzw)
    _assert_pose_stream(stream_decoders.pose_stamped_batch_to_numpy(ours), stamps,
                        (frame_id,) * count, positions, quat_xyzw)


def _odometry(stamp, frame_id, child, position, quat_xyzw, linear, angular):
    return TYPES[ODOMETRY](
        header=_header(stamp, frame_id), child_frame_id=child,
        pose=TYPES['geometry_msgs/msg/PoseWithCovariance'](pose=_pose(position, quat_xyzw),
                                                           covariance=_covariance()),
        twist=TYPES['geometry_msgs/msg/TwistWithCovariance'](twist=_twist(linear, angular),
                                                             covariance=_covariance()))


def _assert_odometry(stream, stamps, frame_id, child, arrays):
    assert isinstance(stream, OdometryStream)
    np.testing.assert_array_equal(stream.stamps_ns, stamps)
    assert stream.frame_ids == (frame_id,) * len(stamps)
    assert stream.child_frame_ids == (child,) * len(stamps)
    for name, values in zip(('positions', 'quat_xyzw', 'linear', 'angular'), arrays):
        np.testing.assert_array_equal(getattr(stream, name), values)


@pytest.mark.parametrize('frame_id', FRAMES)
@pytest.mark.parametrize('child', ['', 'base_link', 'c' * 5])
@pytest.mark.parametrize('count', [0, 1, 3])
def test_odometry_round_trip(frame_id, child, count):
    stamps = _stamps(count)
    arrays = (_rows(count, 3), _rows(count, 4), _rows(count, 3), _rows(count, 3))
    ours = stream_encoders.numpy_to_odometry_batch(stamps, *arrays, frame_id, child)
    assert ours == [_rosbags_bytes(data, ODOMETRY) for data in ours]
    for data in ours:
        message = TYPESTORE.deserialize_cdr(data, ODOMETRY)
        assert not message.pose.covariance.any() and not message.twist.covariance.any()
    _assert_odometry(stream_decoders.odometry_batch_to_numpy(ours), stamps, frame_id, child,
                     arrays)
    messages = [_odometry(stamp, frame_id, child, *values)
                for stamp, *values in zip(stamps, *arrays)]
    for order in range(2):
        data = [_serialized(message, ODOMETRY)[order] for message in messages]
        _assert_odometry(stream_decoders.odometry_batch_to_numpy(data), stamps, frame_id, child,
                         arrays)
        for index, item in enumerate(data):
            single = stream_decoders.odometry_to_numpy(item)
            assert isinstance(single, OdometryData)
            assert single.header == Header.from_stamp_ns(int(stamps[index]), frame_id)
            assert single.child_frame_id == child
            for name, values in zip(('position', 'quat_xyzw', 'linear', 'angular'), arrays):
                np.testing.assert_array_equal(getattr(single, name), values[index])


def _assert_transforms(stream, stamps, frame_ids, children, translations, quat_xyzw, indices):
    assert isinstance(stream, TransformStream)
    np.testing.assert_array_equal(stream.stamps_ns, stamps)
    assert stream.frame_ids == tuple(frame_ids)
    assert stream.child_frame_ids == tuple(children)
    np.testing.assert_array_equal(stream.translations, translations)
    np.testing.assert_array_equal(stream.quat_xyzw, quat_xyzw)
    np.testing.assert_array_equal(stream.message_indices, indices)


@pytest.mark.parametrize('frame_id', FRAMES)
@pytest.mark.parametrize('child', ['', 'base_link', 'kind_\u00e9'])
def test_transform_stamped_decodes(frame_id, child):
    stamps, translations, quat_xyzw = _stamps(3), _rows(3, 3), _rows(3, 4)
    messages = [_transform_stamped(*values, t, q)
                for values, t, q in zip(((s, frame_id, child) for s in stamps), translations,
                                        quat_xyzw)]
    for order in range(2):
        data = [_serialized(message, TRANSFORM_STAMPED)[order] for message in messages]
        single = stream_decoders.transform_stamped_to_numpy(data[2])
        assert isinstance(single, TransformStampedData)
        assert single.header == Header.from_stamp_ns(int(stamps[2]), frame_id)
        assert single.child_frame_id == child
        np.testing.assert_array_equal(single.translation, translations[2])
        np.testing.assert_array_equal(single.quat_xyzw, quat_xyzw[2])
        _assert_transforms(stream_decoders.transform_stamped_batch_to_numpy(data), stamps,
                           (frame_id,) * 3, (child,) * 3, translations, quat_xyzw, np.arange(3))


@pytest.mark.parametrize('frame_id', FRAMES)
@pytest.mark.parametrize('count', [0, 1, 5])
def test_tf_message_batch_round_trip(frame_id, count):
    stamps, translations, quat_xyzw = _stamps(count), _rows(count, 3), _rows(count, 4)
    ours = stream_encoders.numpy_to_tf_message_batch(stamps, translations, quat_xyzw, frame_id,
                                                     'base_footprint')
    assert ours == [_rosbags_bytes(data, TF_MESSAGE) for data in ours]
    _assert_transforms(stream_decoders.tf_message_batch_to_numpy(ours), stamps,
                       (frame_id,) * count, ('base_footprint',) * count, translations, quat_xyzw,
                       np.arange(count))


# Transforms per message: none, one, equal layouts after the first, and all different.
TF_FRAMES = {
    'empty': [],
    'one': [('odom', 'base_footprint')],
    'chain': [('odom', 'base_footprint'), ('base_footprint', 'base_link'), ('a', 'b' * 9)],
    'uniform rest': [('map', 'odom'), ('w', 'abcdefgh'), ('x', 'bcdefghi'), ('y', 'cdefghij')],
    'varied': [('', 'c'), ('frame_\u00fc', 'x' * 100), ('m', ''), ('odom', 'base')],
}


@pytest.mark.parametrize('kind', sorted(TF_FRAMES))
def test_tf_messages_of_several_transforms(kind):
    pairs = TF_FRAMES[kind]
    count, messages_count = len(pairs), 4
    stamps = _stamps(count * messages_count)
    translations, quat_xyzw = _rows(len(stamps), 3), _rows(len(stamps), 4)
    messages = [TYPES[TF_MESSAGE](transforms=[
        _transform_stamped(stamps[row], *pairs[row % count], translations[row], quat_xyzw[row])
        for row in range(message * count, (message + 1) * count)])
        for message in range(messages_count)]
    frames = [pair[0] for pair in pairs] * messages_count
    children = [pair[1] for pair in pairs] * messages_count
    indices = np.repeat(np.arange(messages_count), count)
    for order in range(2):
        data = [_serialized(message, TF_MESSAGE)[order] for message in messages]
        _assert_transforms(stream_decoders.tf_message_batch_to_numpy(data), stamps, frames,
                           children, translations, quat_xyzw, indices)
        single = stream_decoders.tf_message_to_numpy(data[1])
        rows = slice(count, 2 * count)
        _assert_transforms(single, stamps[rows], frames[rows], children[rows],
                           translations[rows], quat_xyzw[rows], np.zeros(count))


def test_batches_mixing_layouts_byte_orders_and_buffer_types():
    stamps, positions, quat_xyzw = _stamps(12), _rows(12, 3), _rows(12, 4)
    frames = ['odom', 'odom', 'map', 'odom', 'x' * 9, 'odom', 'map', 'odom', '', 'a', 'b', 'c']
    data = [_serialized(TYPES[POSE_STAMPED](header=_header(s, f), pose=_pose(p, q)),
                        POSE_STAMPED)[index % 3 == 0]
            for index, (s, f, p, q) in enumerate(zip(stamps, frames, positions, quat_xyzw))]
    _assert_pose_stream(stream_decoders.pose_stamped_batch_to_numpy(data), stamps, tuple(frames),
                        positions, quat_xyzw)
    # Buffers other than bytes are decoded one by one, to the same values.
    buffers = [memoryview(item) if index % 2 else bytearray(item)
               for index, item in enumerate(data)]
    _assert_pose_stream(stream_decoders.pose_stamped_batch_to_numpy(buffers), stamps,
                        tuple(frames), positions, quat_xyzw)
    _assert_pose_stream(stream_decoders.pose_stamped_batch_to_numpy(iter(data)), stamps,
                        tuple(frames), positions, quat_xyzw)


def test_malformed_messages_raise_with_their_index_or_are_skipped():
    stamps, positions, quat_xyzw = _stamps(6), _rows(6, 3), _rows(6, 4)
    data = stream_encoders.numpy_to_pose_stamped_batch(stamps, positions, quat_xyzw, 'map')
    bad = list(data)
    bad[0] = data[0][:-1]
    bad[3] = b'\x00\x01'
    # Same size as the others, another frame id length: the block refuses it, the message
    # reader decodes it.
    bad[4] = bytearray(data[4])
    bad[4][12:16] = (2).to_bytes(4, 'little')
    bad[4][16:20] = b'm\x00\x00\x00'
    bad[4] = bytes(bad[4])
    with pytest.raises(CdrError, match=r'^messages\[0\]: geometry_msgs/msg/PoseStamped: '
                       'truncated at byte 20: expected 56 bytes of pose, found 55'):
        stream_decoders.pose_stamped_batch_to_numpy(bad)
    stream = stream_decoders.pose_stamped_batch_to_numpy(bad, skip_malformed=True)
    np.testing.assert_array_equal(stream.message_indices, [1, 2, 4, 5])
    assert stream.frame_ids == ('map', 'map', 'm', 'map')
    np.testing.assert_array_equal(stream.stamps_ns, stamps[[1, 2, 4, 5]])
    np.testing.assert_array_equal(stream.positions[2], positions[4])
    assert [s.index for s in stream.skipped] == [0, 3]
    assert stream.skipped[1] == MalformedMessage(
        3, 'geometry_msgs/msg/PoseStamped: 2 bytes is shorter than the 4-byte CDR '
           'encapsulation header')
    nothing = stream_decoders.odometry_batch_to_numpy([b'', b'\x00'], skip_malformed=True)
    assert len(nothing.stamps_ns) == 0 and [s.index for s in nothing.skipped] == [0, 1]
    assert nothing.positions.shape == (0, 3)


def test_a_block_message_with_bad_fields_is_left_to_the_message_reader():
    data = stream_encoders.numpy_to_tf_message_batch(_stamps(4), _rows(4, 3), _rows(4, 4),
                                                     'odom', 'base')
    broken = [bytearray(item) for item in data]
    broken[1][1] = 0  # big-endian claim: the lengths no longer read as the template's
    # The frame id 'odom' is bytes 20 to 23, its NUL byte 24.
    broken[2][20] = 0xff  # b'\xffdom': not UTF-8
    broken[3][24] = ord('x')
    messages = [bytes(item) for item in broken]
    stream = stream_decoders.tf_message_batch_to_numpy(messages, skip_malformed=True)
    np.testing.assert_array_equal(stream.message_indices, [0])
    reasons = [s.reason for s in stream.skipped]
    assert reasons[0] == ('tf2_msgs/msg/TFMessage: truncated or corrupt transforms length at '
                          'byte 4: expected at most 1 elements of at least 74 bytes in the 92 '
                          'bytes left, found a declared length of 16777216')
    assert 'transforms[0].header.frame_id at byte 20: expected UTF-8 text' in reasons[1]
    assert 'frame_id at byte 20: expected a NUL terminator at byte 24, found 0x78' in reasons[2]


def test_not_a_sequence_of_messages():
    with pytest.raises(CdrError, match='messages must be a sequence of bytes-like CDR data, '
                       'got int'):
        stream_decoders.odometry_batch_to_numpy(5)
    with pytest.raises(CdrError, match=r'messages\[1\]: .*expected bytes-like CDR data, got '
                       'str'):
        stream_decoders.odometry_batch_to_numpy([stream_encoders.numpy_to_odometry_batch(
            [0], np.zeros((1, 3)), np.ones((1, 4)), np.zeros((1, 3)), np.zeros((1, 3)))[0],
            'text'])


def _multi_dof_arrays(count, joints):
    return {
        'translations': RNG.normal(size=(count, joints, 3)),
        'quat_xyzw': RNG.normal(size=(count, joints, 4)),
        'linear_velocities': RNG.normal(size=(count, joints, 3)),
        'angular_velocities': RNG.normal(size=(count, joints, 3)),
        'linear_accelerations': RNG.normal(size=(count, joints, 3)),
        'angular_accelerations': RNG.normal(size=(count, joints, 3)),
    }


def _encode_multi_dof(times, arrays, joint_names, header=None):
    return stream_encoders.numpy_to_multi_dof_joint_trajectory(
        times, arrays['translations'], arrays['quat_xyzw'],
        linear_velocities=arrays['linear_velocities'],
        angular_velocities=arrays['angular_velocities'],
        linear_accelerations=arrays['linear_accelerations'],
        angular_accelerations=arrays['angular_accelerations'], joint_names=joint_names,
        header=header)


@pytest.mark.parametrize('frame_id', FRAMES)
@pytest.mark.parametrize('count', [0, 1, 2, 7])
@pytest.mark.parametrize('joint_names', [[], ['base_link'], ['a', 'bc\u00e9'], ['j'] * 3])
def test_multi_dof_joint_trajectory_matches_rosbags(frame_id, count, joint_names):
    joints = len(joint_names)
    times = np.sort(RNG.integers(0, 10 ** 12, count))
    arrays = _multi_dof_arrays(count, joints)
    header = Header(17, 5, frame_id)
    ours = _encode_multi_dof(times, arrays, joint_names, header)
    assert ours == _rosbags_bytes(ours, MULTI_DOF)
    message = TYPESTORE.deserialize_cdr(ours, MULTI_DOF)
    assert (message.header.stamp.sec, message.header.stamp.nanosec) == (17, 5)
    assert message.header.frame_id == frame_id and message.joint_names == joint_names
    assert len(message.points) == count
    for index, point in enumerate(message.points):
        sec, nanosec = divmod(int(times[index]), 10 ** 9)
        assert (point.time_from_start.sec, point.time_from_start.nanosec) == (sec, nanosec)
        for joint in range(joints):
            transform, velocity = point.transforms[joint], point.velocities[joint]
            acceleration = point.accelerations[joint]
            assert [transform.translation.x, transform.rotation.w] == [
                arrays['translations'][index, joint, 0], arrays['quat_xyzw'][index, joint, 3]]
            assert [velocity.linear.y, velocity.angular.z] == [
                arrays['linear_velocities'][index, joint, 1],
                arrays['angular_velocities'][index, joint, 2]]
            assert [acceleration.linear.z, acceleration.angular.x] == [
                arrays['linear_accelerations'][index, joint, 2],
                arrays['angular_accelerations'][index, joint, 0]]


def test_multi_dof_single_joint_arrays_may_drop_the_joint_axis():
    arrays = _multi_dof_arrays(3, 1)
    times = [0, 10 ** 7, 2 * 10 ** 7]
    flat = {name: values[:, 0] for name, values in arrays.items()}
    assert _encode_multi_dof(times, flat, ['base_link']) == \
        _encode_multi_dof(times, arrays, ['base_link'])


@pytest.mark.parametrize('change, message', [
    ({'joint_names': 'base_link'}, 'joint_names must be a sequence of str, got the str '
                                   "'base_link'"),
    ({'joint_names': 5}, 'joint_names must be a sequence of str, got int'),
    ({'joint_names': ['a', 5]}, r'joint_names\[1\] must be a str, got int 5'),
    ({'joint_names': ['a', 'b']}, r'translations must have shape \(2, 2, 3\), or \(2, 3\) for '
                                  r'one joint, got \(2, 1, 3\)'),
    ({'times': [0.0, 1.0]}, 'times_from_start_ns must hold integer nanoseconds, got dtype '
                            'float64'),
    ({'times': [0, 2 ** 31 * 10 ** 9]}, 'times_from_start_ns must fit an int32 sec field'),
    ({'angular_accelerations': [['a', 'b', 'c']] * 2}, 'angular_accelerations must be numeric'),
    ({'header': 'map'}, 'header must be a Header, got str'),
    ({'joint_names': ['\udcff']}, r'joint_names\[0\] must be encodable as UTF-8'),
])
def test_multi_dof_rejects(change, message):
    arrays = _multi_dof_arrays(2, 1)
    arguments = {'times': [0, 1], 'joint_names': ['base_link'], 'header': None}
    arguments.update(change)
    arrays.update({name: value for name, value in change.items() if name in arrays})
    with pytest.raises(AdapterError, match=message):
        _encode_multi_dof(arguments['times'], arrays, arguments['joint_names'],
                          arguments['header'])


@pytest.mark.parametrize('encode, arguments, message', [
    (stream_encoders.numpy_to_pose_stamped_batch, ([0, 1], np.zeros((2, 3)), np.ones((2, 4)), 5),
     'frame_id must be a str, got int 5'),
    (stream_encoders.numpy_to_pose_stamped_batch, ([0], np.zeros((2, 3)), np.ones((2, 4))),
     r'positions must have shape \(1, 3\), got \(2, 3\)'),
    (stream_encoders.numpy_to_pose_stamped_batch, ([0, 1], np.zeros((2, 3)), np.ones((2, 3))),
     r'quat_xyzw must have shape \(N, 4\), got \(2, 3\)'),
    (stream_encoders.numpy_to_odometry_batch,
     ([0, 1], np.zeros((2, 3)), np.ones((2, 4)), np.zeros((2, 3)), np.zeros((1, 3))),
     r'angular must have shape \(2, 3\), got \(1, 3\)'),
    (stream_encoders.numpy_to_odometry_batch,
     ([0.5], np.zeros((1, 3)), np.ones((1, 4)), np.zeros((1, 3)), np.zeros((1, 3))),
     'stamps_ns must hold integer nanoseconds, got dtype float64'),
    (stream_encoders.numpy_to_odometry_batch,
     ([0], np.zeros((1, 3)), np.ones((1, 4)), np.zeros((1, 3)), np.zeros((1, 3)), 'o', None),
     'child_frame_id must be a str, got NoneType None'),
    (stream_encoders.numpy_to_tf_message_batch, ([2 ** 31 * 10 ** 9], np.zeros((1, 3)),
                                                 np.ones((1, 4))),
     'stamps_ns must fit an int32 sec field'),
    (stream_encoders.numpy_to_tf_message_batch, ([0], np.zeros((1, 2)), np.ones((1, 4))),
     r'translations must have shape \(N, 3\), got \(1, 2\)'),
    (stream_encoders.numpy_to_tf_message_batch, ([0], np.zeros((1, 3)), np.ones((1, 4)), '\udcff'),
     'frame_id must be encodable as UTF-8'),
])
def test_batch_encoders_reject(encode, arguments, message):
    with pytest.raises(AdapterError, match=message):
        encode(*arguments)


def test_stream_values_are_read_only_native_copies():
    big = [_serialized(_odometry(5, 'o', 'c', [1, 2, 3], [0, 0, 0, 1], [4, 5, 6], [7, 8, 9]),
                       ODOMETRY)[1]]
    stream = stream_decoders.odometry_batch_to_numpy(big)
    for name in ('positions', 'quat_xyzw', 'linear', 'angular', 'stamps_ns',
                 'message_indices'):
        array = getattr(stream, name)
        assert array.dtype.isnative and not array.flags.writeable
    np.testing.assert_array_equal(stream.angular, [[7, 8, 9]])


@pytest.mark.parametrize('build, message', [
    (lambda: PoseStream([0, 1], 'm', np.zeros((2, 3)), np.ones((1, 4))),
     r'quat_xyzw must have shape \(2, 4\), got \(1, 4\)'),
    (lambda: PoseStream([0.0], 'm', np.zeros((1, 3)), np.ones((1, 4))),
     'stamps_ns must hold integer nanoseconds'),
    (lambda: PoseStream([0], ['m', 'n'], np.zeros((1, 3)), np.ones((1, 4))),
     'frame_ids must hold 1 frame ids, got 2'),
    (lambda: PoseStream([0], 'm', np.zeros((1, 3)), np.ones((1, 4)), [0, 1]),
     r'message_indices must be 1 integers, got dtype int64 and shape \(2,\)'),
    (lambda: PoseStream([0], 'm', np.zeros((1, 3)), np.ones((1, 4)), None, ['x']),
     'skipped must hold MalformedMessage values'),
    (lambda: OdometryStream([0], 'm', [5], np.zeros((1, 3)), np.ones((1, 4)),
                            np.zeros((1, 3)), np.zeros((1, 3))),
     'child_frame_ids must all be str'),
    (lambda: TransformStream([0], 'm', 'c', np.zeros((1, 4)), np.ones((1, 4))),
     r'translations must have shape \(N, 3\), got \(1, 4\)'),
    (lambda: OdometryData(Header(), 'c', np.zeros(3), np.ones(4), np.zeros(2), np.zeros(3)),
     r'linear must have shape \(3,\), got \(2,\)'),
    (lambda: OdometryData(Header(), 5, np.zeros(3), np.ones(4), np.zeros(3), np.zeros(3)),
     'child_frame_id must be a str, got int 5'),
    (lambda: TransformStampedData(None, 'c', np.zeros(3), np.ones(4)),
     'header must be a Header, got NoneType'),
])
def test_stream_values_reject(build, message):
    with pytest.raises(AdapterError, match=message):
        build()


def _nanosec_at(data, offset, nanosec):
    data = bytearray(data)
    data[offset:offset + 4] = nanosec.to_bytes(4, 'little')
    return bytes(data)


NANOSEC_FAULT = r'nanosec at byte \d+ is {}; a builtin_interfaces/msg/Time holds fewer than 10\^9'


@pytest.mark.parametrize('nanosec', [10 ** 9, 2 ** 32 - 1])
def test_a_stamp_past_its_nanoseconds_is_malformed(nanosec):
    # Not summed into the seconds: the message is malformed, in every decoder.
    good = stream_encoders.numpy_to_pose_stamped_batch([5 * 10 ** 9 + 7] * 3, np.zeros((3, 3)),
                                                       np.ones((3, 4)), 'm')
    bad = _nanosec_at(good[1], 8, nanosec)
    fault = NANOSEC_FAULT.format(nanosec)
    with pytest.raises(CdrError, match=fault):
        cdr.pose_stamped_to_numpy(bad)
    stream = stream_decoders.pose_stamped_batch_to_numpy([good[0], bad, good[2]],
                                                         skip_malformed=True)
    assert stream.message_indices.tolist() == [0, 2]
    assert [m.index for m in stream.skipped] == [1]
    assert re.search(fault, stream.skipped[0].reason)
    with pytest.raises(CdrError, match=r'^messages\[1\]: .*' + fault):
        stream_decoders.pose_stamped_batch_to_numpy([good[0], bad])
    stamps, indices, skipped = stream_decoders.header_stamps_batch_to_numpy(
        [good[0], bad], POSE_STAMPED, skip_malformed=True)
    assert indices.tolist() == [0] and re.search(fault, skipped[0].reason)
    # A TFMessage of two transforms, the second's stamp spoilt: in a block and alone.
    pair = _tf_pair()
    spoilt = _nanosec_at(pair, pair.rindex(_TF_SEC.to_bytes(4, 'little')) + 4, nanosec)
    with pytest.raises(CdrError, match=fault):
        stream_decoders.tf_message_to_numpy(spoilt)
    stream = stream_decoders.tf_message_batch_to_numpy([pair, spoilt, pair], skip_malformed=True)
    assert stream.message_indices.tolist() == [0, 0, 2, 2]
    assert re.search(fault, stream.skipped[0].reason)
    # A Path: its last pose's stamp.
    path = cdr.numpy_to_path(np.zeros((3, 3)), np.ones((3, 4)), [1, 2, 3], Header(0, 0, 'm'))
    spoilt = _nanosec_at(path, len(path) - 56 - 8 - 8 + 4, nanosec)
    with pytest.raises(CdrError, match=fault):
        cdr.path_to_numpy(spoilt)


_TF_SEC = 1_234_567


def _tf_pair():
    """CDR of one TFMessage of two transforms, stamped ``_TF_SEC`` seconds."""
    message = TYPES[TF_MESSAGE](transforms=[
        TYPES[TRANSFORM_STAMPED](header=_header(_TF_SEC * 10 ** 9 + i, 'map'),
                                 child_frame_id='odom',
                                 transform=_transform([i, 0.0, 0.0], [0.0, 0.0, 0.0, 1.0]))
        for i in range(2)])
    return bytes(TYPESTORE.serialize_cdr(message, TF_MESSAGE))


def test_streams_decoded_in_batches_join_into_the_stream_decoded_at_once():
    stamps = 10 ** 9 * np.arange(7) + 3
    messages = stream_encoders.numpy_to_tf_message_batch(stamps, RNG.normal(size=(7, 3)),
                                                         RNG.normal(size=(7, 4)), 'map', 'odom')
    messages[2] = b'\x00\x01\x00\x00\x07'
    whole = stream_decoders.tf_message_batch_to_numpy(messages, skip_malformed=True)
    parts = [stream_decoders.tf_message_batch_to_numpy(messages[a:b], skip_malformed=True)
             for a, b in ((0, 3), (3, 3), (3, 7))]
    joined = join_streams(parts, [3, 0, 4])
    for name in ('stamps_ns', 'translations', 'quat_xyzw', 'message_indices'):
        np.testing.assert_array_equal(getattr(joined, name), getattr(whole, name))
    assert joined.frame_ids == whole.frame_ids and joined.skipped == whole.skipped
    assert join_streams(parts[:1], [3]) is parts[0]


@pytest.mark.parametrize('streams, counts', [
    ([], []),
    (['not a stream'], [1]),
    ('two types', [1, 1]),
    ('one count', [1]),
])
def test_join_streams_rejects(streams, counts):
    pose = stream_decoders.pose_stamped_batch_to_numpy([])
    tf = stream_decoders.tf_message_batch_to_numpy([])
    if isinstance(streams, str):
        streams = {'two types': [pose, tf], 'one count': [pose, pose]}[streams]
    with pytest.raises(AdapterError, match='join_streams needs streams of one type and one '
                                           'message count each'):
        join_streams(streams, counts)


def test_header_stamps_of_any_header_first_type():
    point = TYPES[POINT_STAMPED](header=_header(T0 + 5, 'c'),
                                 point=TYPES['geometry_msgs/msg/Point'](0, 0, 0))
    little = bytes(TYPESTORE.serialize_cdr(point, POINT_STAMPED))
    big = bytes(TYPESTORE.serialize_cdr(point, POINT_STAMPED, little_endian=False))
    negative = cdr.numpy_to_pose_stamped([0, 0, 0], [0, 0, 0, 1],
                                         Header.from_stamp_ns(-3 * NS_PER_S + 9))
    stamps, indices, skipped = stream_decoders.header_stamps_batch_to_numpy(
        [little, b'\x00\x01\x00\x00', bytearray(big), b'\x02\x01' + little[2:], negative],
        POINT_STAMPED, skip_malformed=True)
    np.testing.assert_array_equal(stamps, [T0 + 5, T0 + 5, -3 * NS_PER_S + 9])
    assert indices.tolist() == [0, 2, 4]
    assert [s.index for s in skipped] == [1, 3]
    assert skipped[0].reason == (f'{POINT_STAMPED}: 4 bytes is shorter than the 17 bytes of a '
                                 'CDR encapsulation and a header')
    assert skipped[1].reason.startswith(f'{POINT_STAMPED}: unsupported CDR encapsulation '
                                        '0x0201')
    with pytest.raises(CdrError, match=r'^messages\[1\]: .* 4 bytes is shorter'):
        stream_decoders.header_stamps_batch_to_numpy([little, b'\x00\x01\x00\x00'], POINT_STAMPED)
    with pytest.raises(CdrError, match='messages must be a sequence of bytes-like CDR data, '
                                       'got int'):
        stream_decoders.header_stamps_batch_to_numpy(3, POINT_STAMPED)
    assert stream_decoders.header_stamps_batch_to_numpy([], POINT_STAMPED)[0].tolist() == []
