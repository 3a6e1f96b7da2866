# Copyright 2026 ratmotion_ros developers
#
# Licensed under the Apache License, Version 2.0 (the "License").

"""Validation of Header and the pose containers, through the encoders that use them."""

from msg_adapters import AdapterError
from msg_adapters import cdr
from msg_adapters import Header
from msg_adapters import PathData
from msg_adapters import PoseArrayData
from msg_adapters import PoseStampedData
from msg_adapters.pose_data import pose_rows
from msg_adapters.pose_data import split_pose_rows
from msg_adapters.stamps import relative_seconds
from msg_adapters.stamps import stamps_after
import numpy as np
import pytest


def test_header_stamp_ns_round_trip():
    for stamp in (0, 1, 10 ** 9 - 1, 10 ** 9, -1, -10 ** 9 - 1, 1_700_000_000_123_456_789):
        header = Header.from_stamp_ns(stamp, 'map')
        assert header.stamp_ns == stamp
        assert 0 <= header.nanosec < 10 ** 9
        assert header.frame_id == 'map'


def test_header_normalises_numpy_integers():
    header = Header(np.int32(5), np.uint32(6), 'x')
    assert type(header.sec) is int and type(header.nanosec) is int
    assert header == Header(5, 6, 'x')


@pytest.mark.parametrize('kwargs, message', [
    ({'sec': 1.5}, 'sec must be an integer, got float 1.5'),
    ({'sec': True}, 'sec must be an integer, got bool True'),
    ({'sec': 2 ** 31}, r'sec must lie in \[-2147483648, 2147483647\], got 2147483648'),
    ({'sec': -2 ** 31 - 1}, r'sec must lie in \[-2147483648, 2147483647\]'),
    ({'nanosec': -1}, r'nanosec must lie in \[0, 4294967295\], got -1'),
    ({'nanosec': 2 ** 32}, r'nanosec must lie in \[0, 4294967295\]'),
    ({'nanosec': '5'}, "nanosec must be an integer, got str '5'"),
    ({'frame_id': b'map'}, "frame_id must be a str, got bytes b'map'"),
])
def test_header_rejects(kwargs, message):
    with pytest.raises(AdapterError, match=message):
        Header(**kwargs)


def test_header_from_stamp_ns_rejects_a_float():
    with pytest.raises(AdapterError, match='stamp_ns must be an integer, got float 1.0'):
        Header.from_stamp_ns(1.0)


def test_containers_copy_into_read_only_arrays():
    positions = np.zeros((2, 3))
    data = PoseArrayData(Header(), positions, np.ones((2, 4)))
    assert positions.flags.writeable
    assert not data.positions.flags.writeable and not data.quat_xyzw.flags.writeable
    positions[0, 0] = 9.0
    assert data.positions[0, 0] == 0.0


def test_path_data_copies_into_read_only_arrays():
    stamps = np.arange(2, dtype=np.int64)
    data = PathData(Header(), np.zeros((2, 3)), np.ones((2, 4)), stamps, 'map')
    assert stamps.flags.writeable and not data.stamps_ns.flags.writeable
    stamps[0] = 9
    assert data.stamps_ns[0] == 0
    assert data.frame_ids == ('map', 'map')


def test_encoders_read_the_callers_arrays_without_freezing_them():
    positions, quat_xyzw = np.zeros((2, 3)), np.ones((2, 4))
    stamps = np.arange(2, dtype=np.int64)
    pose_array = cdr.numpy_to_pose_array(positions, quat_xyzw)
    path = cdr.numpy_to_path(positions, quat_xyzw, stamps)
    assert positions.flags.writeable and quat_xyzw.flags.writeable and stamps.flags.writeable
    # Lists, int32 stamps and float32 poses are converted to the same bytes.
    assert cdr.numpy_to_pose_array(positions.tolist(), quat_xyzw.astype(np.float32)) == \
        pose_array
    assert cdr.numpy_to_path(positions.tolist(), quat_xyzw.astype(np.float32),
                             stamps.astype(np.int32)) == path


def test_pose_rows_of_split_rows_is_a_view_and_other_layouts_a_copy():
    rows = np.arange(35.0).reshape(5, 7)
    view = pose_rows(*split_pose_rows(rows))
    assert np.shares_memory(view, rows) and not view.flags.writeable
    np.testing.assert_array_equal(view, rows)
    other = rows + 100.0
    wide = np.arange(40.0).reshape(5, 8)
    for positions, quat_xyzw in [
            (rows[:, :3].copy(), rows[:, 3:].copy()),  # separate arrays
            (rows[:, :3], other[:, 3:]),  # columns of two arrays
            (wide[:, :3], wide[:, 3:7]),  # rows of 8 values
            (rows[1:, :3], rows[:-1, 3:])]:  # adjacent in memory, not the same rows
        joined = pose_rows(positions, quat_xyzw)
        assert not np.shares_memory(joined, rows) and not np.shares_memory(joined, wide)
        np.testing.assert_array_equal(joined, np.concatenate([positions, quat_xyzw], axis=1))
    with pytest.raises(ValueError):
        pose_rows(rows[:2, :3], rows[:, 3:])
    assert cdr.numpy_to_pose_array(*split_pose_rows(rows)) == \
        cdr.numpy_to_pose_array(rows[:, :3].copy(), rows[:, 3:].copy())


def test_pose_array_data_from_rows_is_one_read_only_copy():
    rows = np.arange(14.0).reshape(2, 7).astype('>f8')
    data = PoseArrayData.from_rows(Header(1, 2, 'map'), rows)
    assert data.positions.dtype == np.float64 and data.positions.dtype.isnative
    assert not data.positions.flags.writeable and not data.quat_xyzw.flags.writeable
    assert not np.shares_memory(data.positions, rows)
    np.testing.assert_array_equal(pose_rows(data.positions, data.quat_xyzw), rows)
    assert data.header == Header(1, 2, 'map')
    with pytest.raises(AdapterError, match=r'rows must have shape \(N, 7\), got \(2, 6\)'):
        PoseArrayData.from_rows(Header(), np.zeros((2, 6)))
    with pytest.raises(AdapterError, match='header must be a Header'):
        PoseArrayData.from_rows(None, rows)


def test_empty_lists_are_zero_poses():
    data = PathData(Header(), [], [], [], ())
    assert data.positions.shape == (0, 3) and data.quat_xyzw.shape == (0, 4)
    assert data.stamps_ns.shape == (0,) and data.stamps_ns.dtype == np.int64


@pytest.mark.parametrize('positions, quat_xyzw, message', [
    (np.zeros((2, 2)), np.ones((2, 4)), r'positions must have shape \(N, 3\), got \(2, 2\)'),
    (np.zeros(3), np.ones((1, 4)), r'positions must have shape \(N, 3\), got \(3,\)'),
    (np.zeros((2, 3)), np.ones((2, 3)), r'quat_xyzw must have shape \(N, 4\), got \(2, 3\)'),
    (np.zeros((2, 3)), np.ones((3, 4)), 'positions and quat_xyzw must have the same length, '
                                        'got 2 and 3'),
    ([['a', 'b', 'c']], np.ones((1, 4)), 'positions must be numeric'),
])
def test_pose_array_rejects(positions, quat_xyzw, message):
    with pytest.raises(AdapterError, match=message):
        cdr.numpy_to_pose_array(positions, quat_xyzw)


@pytest.mark.parametrize('position, quat_xyzw, message', [
    (np.zeros((1, 3)), np.ones(4), r'position must have shape \(3,\), got \(1, 3\)'),
    (np.zeros(3), np.ones(3), r'quat_xyzw must have shape \(4,\), got \(3,\)'),
    (None, np.ones(4), r'position must have shape \(3,\), got \(\)'),
])
def test_pose_rejects(position, quat_xyzw, message):
    with pytest.raises(AdapterError, match=message):
        cdr.numpy_to_pose(position, quat_xyzw)
    with pytest.raises(AdapterError, match=message):
        cdr.numpy_to_pose_stamped(position, quat_xyzw)


@pytest.mark.parametrize('header', [None, 'map', Header])
def test_containers_reject_a_header_that_is_not_a_header(header):
    with pytest.raises(AdapterError, match='header must be a Header'):
        PoseStampedData(header, np.zeros(3), np.ones(4))


@pytest.mark.parametrize('stamps, frame_ids, message', [
    ([0.0, 1.0], 'map', 'stamps_ns must hold integer nanoseconds, got dtype float64'),
    ([0, 1, 2], 'map', r'stamps_ns must have shape \(2,\), got \(3,\)'),
    ([[0, 1]], 'map', r'stamps_ns must have shape \(2,\), got \(1, 2\)'),
    ([0, 2 ** 31 * 10 ** 9], 'map', 'stamps_ns must fit an int32 sec field'),
    ([-2 ** 31 * 10 ** 9 - 1, 0], 'map', 'stamps_ns must fit an int32 sec field'),
    ([0, 1], ['a'], 'frame_ids must hold 2 frame ids, got 1'),
    ([0, 1], ['a', 1], 'frame_ids must all be str'),
    ([0, 1], 5, 'frame_ids must be a str or a sequence of str, got int'),
])
def test_path_rejects(stamps, frame_ids, message):
    with pytest.raises(AdapterError, match=message):
        cdr.numpy_to_path(np.zeros((2, 3)), np.ones((2, 4)), stamps, Header(), frame_ids)


def test_path_stamps_at_the_int32_limits_are_accepted():
    stamps = [-2 ** 31 * 10 ** 9, 2 ** 31 * 10 ** 9 - 1]
    decoded = cdr.path_to_numpy(cdr.numpy_to_path(np.zeros((2, 3)), np.ones((2, 4)), stamps))
    np.testing.assert_array_equal(decoded.stamps_ns, stamps)


def test_encoders_reject_a_header_that_is_not_a_header():
    with pytest.raises(AdapterError, match='header must be a Header, got str'):
        cdr.numpy_to_path(np.zeros((1, 3)), np.ones((1, 4)), [0], 'map')
    with pytest.raises(AdapterError, match='header must be a Header, got str'):
        cdr.numpy_to_pose_array(np.zeros((1, 3)), np.ones((1, 4)), 'map')


def test_relative_seconds_and_stamps_after_are_inverse_to_the_nanosecond():
    stamps = np.array([1_700_000_000_123_456_789, 1_700_000_000_623_456_790,
                       1_700_000_003_000_000_001], dtype=np.int64)
    seconds = relative_seconds(stamps)
    assert seconds[0] == 0.0 and abs(seconds[1] - 0.500000001) < 1e-15
    np.testing.assert_array_equal(stamps_after(stamps[0], seconds), stamps)
