# Copyright 2026 ratmotion_ros developers
#
# Licensed under the Apache License, Version 2.0 (the "License").

"""CDR codec of msg_adapters, value for value against rclpy's and rosbags' serializers."""

import struct

from geometry_msgs.msg import Pose
from geometry_msgs.msg import PoseArray
from geometry_msgs.msg import PoseStamped
from msg_adapters import cdr
from msg_adapters import CdrError
from msg_adapters import Header
from msg_adapters import rclpy_msgs
from msg_adapters import rosbags_msgs
from msg_adapters.rosbags_msgs import TYPESTORE
from nav_msgs.msg import Path
import numpy as np
import pytest
from rclpy.serialization import deserialize_message
from rclpy.serialization import serialize_message

RNG = np.random.default_rng(20260613)


def _poses(count):
    return RNG.normal(size=(count, 3)) * 10.0, RNG.normal(size=(count, 4))


def _stamps(count):
    return np.sort(RNG.integers(-2 ** 31 * 10 ** 9, 2 ** 31 * 10 ** 9, count))


def _rosbags_cdr(message, typename, little_endian=True):
    return bytes(TYPESTORE.serialize_cdr(message, typename, little_endian=little_endian))


def _encodings(function, typename, *args):
    """
    Encode one message with ``cdr``, rclpy and rosbags (``function`` names the builder of each).

    Our bytes must equal rosbags' little-endian bytes; returned are ours, rclpy's and rosbags'
    big-endian bytes, the inputs every decoder must read back.
    """
    ours = getattr(cdr, function)(*args)
    rosbags_msg = getattr(rosbags_msgs, function)(*args)
    # rosbags zero-fills padding as we do, so the bytes agree exactly.
    assert ours == _rosbags_cdr(rosbags_msg, typename)
    # rclpy leaves padding bytes uninitialised, so only its values can be compared.
    rclpy_bytes = serialize_message(getattr(rclpy_msgs, function)(*args))
    return ours, rclpy_bytes, _rosbags_cdr(rosbags_msg, typename, little_endian=False)


def _assert_path(decoded, positions, quat_xyzw, stamps, header, frame_ids):
    assert decoded.header == header
    np.testing.assert_array_equal(decoded.positions, positions)
    np.testing.assert_array_equal(decoded.quat_xyzw, quat_xyzw)
    np.testing.assert_array_equal(decoded.stamps_ns, stamps)
    assert decoded.frame_ids == frame_ids


# Frame id lengths 0..9 move every later field through all offsets modulo 8.
FRAME_IDS = ['', 'a', 'ab', 'abc', 'odd_5', 'base_6', 'world_7', 'odom_map', 'base_link',
             'x' * 300, 'kamera_\u00fc\u00df']


@pytest.mark.parametrize('frame_id', FRAME_IDS)
@pytest.mark.parametrize('count', [0, 1, 3, 257])
def test_pose_array_matches_rclpy_and_rosbags(frame_id, count):
    positions, quat_xyzw = _poses(count)
    header = Header(-7, 999_999_999, frame_id)
    ours, rclpy_bytes, big = _encodings('numpy_to_pose_array', 'geometry_msgs/msg/PoseArray',
                                        positions, quat_xyzw, header)
    from_rclpy = deserialize_message(ours, PoseArray)
    assert [(p.position.x, p.orientation.w) for p in from_rclpy.poses] == \
        list(zip(positions[:, 0], quat_xyzw[:, 3]))
    for data in (ours, rclpy_bytes, big):
        decoded = cdr.pose_array_to_numpy(data)
        assert decoded.header == header
        np.testing.assert_array_equal(decoded.positions, positions)
        np.testing.assert_array_equal(decoded.quat_xyzw, quat_xyzw)


@pytest.mark.parametrize('frame_id', FRAME_IDS)
def test_pose_stamped_matches_rclpy_and_rosbags(frame_id):
    (position,), (quat_xyzw,) = _poses(1)
    header = Header(123, 456, frame_id)
    ours, rclpy_bytes, big = _encodings(
        'numpy_to_pose_stamped', 'geometry_msgs/msg/PoseStamped', position, quat_xyzw, header)
    assert rclpy_msgs.pose_stamped_to_numpy(deserialize_message(ours, PoseStamped)).header == \
        header
    for data in (ours, rclpy_bytes, big):
        decoded = cdr.pose_stamped_to_numpy(data)
        assert decoded.header == header
        np.testing.assert_array_equal(decoded.position, position)
        np.testing.assert_array_equal(decoded.quat_xyzw, quat_xyzw)


def test_pose_matches_rclpy_and_rosbags():
    (position,), (quat_xyzw,) = _poses(1)
    ours, rclpy_bytes, big = _encodings('numpy_to_pose', 'geometry_msgs/msg/Pose',
                                        position, quat_xyzw)
    assert deserialize_message(ours, Pose).orientation.z == quat_xyzw[2]
    for data in (ours, rclpy_bytes, big):
        decoded_position, decoded_quat = cdr.pose_to_numpy(data)
        np.testing.assert_array_equal(decoded_position, position)
        np.testing.assert_array_equal(decoded_quat, quat_xyzw)


def _frame_id_sets(count):
    return {
        'one frame': ('map',) * count,
        'equal lengths': tuple('f%d' % (i % 3) for i in range(count)),
        'lengths 0..8': tuple('q' * (i % 9) for i in range(count)),
        'mixed utf-8': tuple(('\u00e9', 'e', 'ee')[i % 3] for i in range(count)),
        'long': ('l' * 1000,) * count,
        'empty': ('',) * count,
        'utf-8': tuple(('\u00e9t\u00e9', 'ab\u00e9c')[i % 2] for i in range(count)),
    }


@pytest.mark.parametrize('header_frame', ['', 'a', 'ab', 'abc', 'abcd', 'abcde'])
@pytest.mark.parametrize('count', [0, 1, 2, 9])
@pytest.mark.parametrize('kind', sorted(_frame_id_sets(0)))
def test_path_matches_rclpy_and_rosbags(header_frame, count, kind):
    positions, quat_xyzw = _poses(count)
    stamps = _stamps(count)
    header = Header(1, 2, header_frame)
    frame_ids = _frame_id_sets(count)[kind]
    ours, rclpy_bytes, big = _encodings('numpy_to_path', 'nav_msgs/msg/Path',
                                        positions, quat_xyzw, stamps, header, frame_ids)
    _assert_path(rclpy_msgs.path_to_numpy(deserialize_message(ours, Path)),
                 positions, quat_xyzw, stamps, header, frame_ids)
    for data in (ours, rclpy_bytes, big):
        _assert_path(cdr.path_to_numpy(data), positions, quat_xyzw, stamps, header, frame_ids)


def test_path_frame_ids_default_to_the_header_frame():
    positions, quat_xyzw = _poses(4)
    data = cdr.numpy_to_path(positions, quat_xyzw, np.arange(4), Header(frame_id='odom'))
    decoded = cdr.path_to_numpy(data)
    assert decoded.frame_ids == ('odom',) * 4


def test_defaults_write_an_empty_header():
    positions, quat_xyzw = _poses(2)
    assert cdr.pose_array_to_numpy(cdr.numpy_to_pose_array(positions, quat_xyzw)).header == \
        Header()
    assert cdr.pose_stamped_to_numpy(
        cdr.numpy_to_pose_stamped(positions[0], quat_xyzw[0])).header == Header()
    assert cdr.path_to_numpy(cdr.numpy_to_path(positions, quat_xyzw, [0, 1])).header == Header()


def test_decoded_arrays_are_native_read_only_float64():
    positions, quat_xyzw = _poses(3)
    big = _rosbags_cdr(rosbags_msgs.numpy_to_pose_array(positions, quat_xyzw),
                       'geometry_msgs/msg/PoseArray', little_endian=False)
    decoded = cdr.pose_array_to_numpy(big)
    assert decoded.positions.dtype == np.dtype(np.float64)
    assert decoded.quat_xyzw.dtype == np.dtype(np.float64)
    with pytest.raises(ValueError):
        decoded.positions[0, 0] = 1.0


def test_accepts_any_bytes_like_input():
    positions, quat_xyzw = _poses(2)
    data = cdr.numpy_to_pose_array(positions, quat_xyzw, Header(frame_id='m'))
    for buffer in (bytearray(data), memoryview(data), np.frombuffer(data, np.uint8)):
        np.testing.assert_array_equal(cdr.pose_array_to_numpy(buffer).positions, positions)


def _sample_messages():
    positions, quat_xyzw = _poses(3)
    header = Header(3, 4, 'abc')
    return [
        (cdr.pose_to_numpy, cdr.numpy_to_pose(positions[0], quat_xyzw[0])),
        (cdr.pose_stamped_to_numpy, cdr.numpy_to_pose_stamped(positions[0], quat_xyzw[0],
                                                              header)),
        (cdr.pose_array_to_numpy, cdr.numpy_to_pose_array(positions, quat_xyzw, header)),
        (cdr.path_to_numpy, cdr.numpy_to_path(positions, quat_xyzw, [5, 6, 7], header,
                                              ['a', 'bb', 'a'])),
        (cdr.path_to_numpy, cdr.numpy_to_path(positions, quat_xyzw, [5, 6, 7], header, 'ccc')),
    ]


@pytest.mark.parametrize('decode, data', _sample_messages())
def test_every_truncation_is_a_cdr_error(decode, data):
    for size in range(len(data)):
        with pytest.raises(CdrError):
            decode(data[:size])


@pytest.mark.parametrize('decode, data', _sample_messages())
def test_up_to_three_trailing_bytes_pass_and_more_fail(decode, data):
    decode(data + b'\x00\x00\x00')
    with pytest.raises(CdrError, match=r'expected at most 3 bytes of padding after the last '
                       r'field \(byte \d+\), found 4'):
        decode(data + b'\x00' * 4)


@pytest.mark.parametrize('encapsulation', [b'\x00\x02', b'\x00\x03', b'\x01\x01', b'\x00\x06'])
def test_unsupported_encapsulation(encapsulation):
    data = cdr.numpy_to_pose(np.zeros(3), [0.0, 0.0, 0.0, 1.0])
    with pytest.raises(CdrError, match='unsupported CDR encapsulation 0x' + encapsulation.hex()):
        cdr.pose_to_numpy(encapsulation + data[2:])


def test_not_bytes_like():
    with pytest.raises(CdrError, match='expected bytes-like CDR data, got list'):
        cdr.pose_array_to_numpy([0, 1, 0, 0])


def test_shorter_than_encapsulation_header():
    with pytest.raises(CdrError, match='2 bytes is shorter than the 4-byte'):
        cdr.pose_to_numpy(b'\x00\x01')


def test_huge_pose_count_is_truncation_not_allocation():
    data = bytearray(cdr.numpy_to_pose_array(np.zeros((1, 3)), np.ones((1, 4))))
    struct.pack_into('<I', data, 4 + 16, 2 ** 32 - 1)
    with pytest.raises(CdrError, match='PoseArray: truncated or corrupt poses length at byte 20: '
                       'expected at most 1 elements of at least 56 bytes in the 60 bytes left, '
                       'found a declared length of 4294967295'):
        cdr.pose_array_to_numpy(data)


def _header_bytes(frame_bytes, length=None):
    """Build a little-endian Header with raw frame id bytes and an optional length field."""
    length = len(frame_bytes) if length is None else length
    return b'\x00\x01\x00\x00' + struct.pack('<iiI', 1, 2, length) + frame_bytes


def test_string_without_nul_terminator():
    data = _header_bytes(b'abcd') + struct.pack('<I', 0)
    with pytest.raises(CdrError, match='header.frame_id at byte 16: expected a NUL terminator '
                       'at byte 19, found 0x64'):
        cdr.pose_array_to_numpy(data)


def test_string_of_length_zero():
    data = _header_bytes(b'') + struct.pack('<I', 0)
    with pytest.raises(CdrError, match=r'header.frame_id at byte 12: expected a length of at '
                       r'least 1 \(a CDR string counts its NUL terminator\), found 0'):
        cdr.pose_array_to_numpy(data)


def test_string_not_utf8():
    data = _header_bytes(b'\xff\xfe\x00') + b'\x00' + struct.pack('<I', 0)
    with pytest.raises(CdrError, match=r'header.frame_id at byte 16: expected UTF-8 text, '
                       r"found b'\\xff\\xfe' \(invalid start byte at byte 16\)"):
        cdr.pose_array_to_numpy(data)


def _path_bytes(count, frame='ab'):
    positions, quat_xyzw = _poses(count)
    return bytearray(cdr.numpy_to_path(positions, quat_xyzw, np.arange(count), Header(),
                                       frame)), positions


def _record_offsets(count):
    # Header '' (4+4+4+1 -> 13), count at 16, first record at 20; 'ab' records: 12 + 3 bytes,
    # pose at +16 (first record: 20 + 15 = 35 -> 40), record end = pose + 56.
    first = 4 + 20
    second = 4 + 40 + 56
    stride = 16 + 56
    return [first] + [second + i * stride for i in range(count - 1)]


def test_path_record_with_other_length_falls_back():
    data, positions = _path_bytes(5)
    offsets = _record_offsets(5)
    # Turn record 3's 'ab' into 'a' followed by a NUL counted as padding: same size, new
    # length field, so only the pose-by-pose reader decodes it correctly.
    struct.pack_into('<I', data, offsets[3] + 8, 2)
    data[offsets[3] + 12:offsets[3] + 15] = b'a\x00\x00'
    decoded = cdr.path_to_numpy(data)
    assert decoded.frame_ids == ('ab', 'ab', 'ab', 'a', 'ab')
    np.testing.assert_array_equal(decoded.positions, positions)


def test_path_record_without_nul_is_found_by_the_fallback():
    data, _ = _path_bytes(4)
    data[_record_offsets(4)[2] + 14] = ord('c')
    with pytest.raises(CdrError,
                       match=r'poses\[2\].header.frame_id at byte \d+: expected a NUL terminator'):
        cdr.path_to_numpy(data)


def test_path_record_with_zero_length_is_found_by_the_fallback():
    data, _ = _path_bytes(4)
    struct.pack_into('<I', data, _record_offsets(4)[1] + 8, 0)
    with pytest.raises(CdrError, match=r'poses\[1\].header.frame_id at byte \d+: expected a '
                       'length of at least 1'):
        cdr.path_to_numpy(data)


def test_path_record_frame_id_not_utf8_in_the_block_reader():
    data, _ = _path_bytes(4)
    data[_record_offsets(4)[2] + 12] = 0xff
    with pytest.raises(CdrError,
                       match=r'poses\[2\].header.frame_id at byte \d+: expected UTF-8 text'):
        cdr.path_to_numpy(data)


def test_path_count_larger_than_the_records():
    # 31 declared records of at least 69 bytes fit the bytes of 30 records of 72: the count
    # passes the bound, and the reader finds the end of the data in record 30.
    data, _ = _path_bytes(30)
    struct.pack_into('<I', data, 4 + 16, 31)
    with pytest.raises(CdrError, match=r'truncated at byte \d+: expected 4 bytes of '
                       r'poses\[30\].header.stamp.sec, found 0 \(the data ends at byte \d+\)'):
        cdr.path_to_numpy(data)


@pytest.mark.parametrize('count', [4, 2 ** 31, 2 ** 32 - 1])
def test_path_count_beyond_the_bytes_left_is_refused_before_allocating(count):
    data, _ = _path_bytes(3)
    struct.pack_into('<I', data, 4 + 16, count)
    with pytest.raises(CdrError, match=r'Path: truncated or corrupt poses length at byte 20: '
                       r'expected at most 3 elements of at least 69 bytes in the 220 bytes left, '
                       r'found a declared length of ' + str(count)):
        cdr.path_to_numpy(data)


def test_path_count_with_no_bytes_after_the_first_record():
    data, _ = _path_bytes(1)
    struct.pack_into('<I', data, 4 + 16, 2)
    with pytest.raises(CdrError, match='poses length at byte 20: expected at most 1 elements '
                       'of at least 69 bytes'):
        cdr.path_to_numpy(data)


@pytest.mark.parametrize('frame_id', ['', 'm', 'map', 'odom', 'base_link', 'é' * 7, 'x' * 1000])
@pytest.mark.parametrize('count', [0, 1, 2, 3, 17])
def test_encoded_sizes_equal_the_encoders_output(frame_id, count):
    rng = np.random.default_rng(count)
    positions = rng.normal(size=(count, 3))
    quat_xyzw = rng.normal(size=(count, 4))
    header = Header(1, 2, frame_id)
    assert cdr.pose_array_size(count, frame_id) == len(
        cdr.numpy_to_pose_array(positions, quat_xyzw, header))
    stamps = np.arange(count, dtype=np.int64)
    assert cdr.path_size(count, frame_id) == len(
        cdr.numpy_to_path(positions, quat_xyzw, stamps, header))
