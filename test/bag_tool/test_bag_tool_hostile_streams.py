# Copyright 2026 ratmotion_ros developers
#
# Licensed under the Apache License, Version 2.0 (the "License").

"""Hostile stream input: no traceback, no blow-up, one bad pose costs one pose."""

import os
import tracemalloc

import bag_tool_bags as bags
from message_types import ODOMETRY
from message_types import PATH
from message_types import POSE_ARRAY
from message_types import POSE_STAMPED
from message_types import STRING
from msg_adapters import cdr
from msg_adapters import Header
from msg_adapters import stream_decoders
from msg_adapters import stream_encoders
from msg_adapters.rosbags_msgs import TYPESTORE
from msg_adapters.stamps import NS_PER_S
import numpy as np
import pytest
from ratmotion_ros.bag_tool import stream_topics
from ratmotion_ros.bag_tool.bulk_write import write_messages
from ratmotion_ros.bag_tool.options import BagOptions
from ratmotion_ros.bag_tool.processing import process_bag
from ratmotion_ros.streams import tf_tree
from rosbags.rosbag2 import StoragePlugin
from rosbags.rosbag2 import Writer
from stream_bags import rate_grid
from stream_bags import run_tool
from stream_bags import screw
from stream_bags import seconds_of
from stream_bags import stamp_grid
from stream_bags import STEP
from stream_bags import stream_bag
from stream_bags import stream_messages
from stream_bags import T0
from stream_bags import written

# A pose each rule of a single pose drops: denormal and nearly zero quaternions count as zero.
BAD_POSES = {
    'denormal quaternion': ('zero quaternion', None, [5e-324, 0.0, 0.0, 0.0]),
    'quaternion of 1e-13': ('zero quaternion', None, [0.0, 1e-13, 0.0, 0.0]),
    'NaN position': ('not finite', [np.nan, 0.0, 0.0], None),
    'inf quaternion': ('not finite', None, [0.0, 0.0, np.inf, 1.0]),
    'position past the limit': ('position too large', [1e151, 0.0, 0.0], None),
}


@pytest.mark.parametrize('bad', BAD_POSES)
def test_one_bad_pose_among_good_ones_costs_that_pose(tmp_path, capsys, bad):
    cause, position, quat = BAD_POSES[bad]
    stamps = stamp_grid(81)
    positions, quat_xyzw = screw(seconds_of(stamps))
    if position is not None:
        positions[30] = position
    if quat is not None:
        quat_xyzw[30] = quat
    source = stream_bag(tmp_path / 'in', POSE_STAMPED, stamps, positions, quat_xyzw)
    status, out, _ = run_tool(capsys, source, tmp_path / 'out', '--topic', '/stream', '--rate',
                              100)
    assert status == 0, out
    assert f'poses dropped: 1 ({cause} 1)' in out
    assert 'stream: 80 keyframes in 1 motions, 0 gaps' in out
    # One motion over the 4 s of the others: the grid of 100 Hz throughout.
    poses = stream_decoders.pose_stamped_batch_to_numpy(written(tmp_path / 'out')[2])
    np.testing.assert_array_equal(poses.stamps_ns, rate_grid(stamps[0], stamps[-1], 100))
    expected, _ = screw(seconds_of(poses.stamps_ns))
    assert np.abs(poses.positions - expected).max() < 1e-4


def test_bad_poses_that_leave_a_gap_split_the_motion(tmp_path, capsys):
    stamps = stamp_grid(81)
    positions, quat_xyzw = screw(seconds_of(stamps))
    # 0.6 s of zero quaternions: a gap longer than the default 0.5 s.
    quat_xyzw[30:42] = 0.0
    source = stream_bag(tmp_path / 'in', POSE_STAMPED, stamps, positions, quat_xyzw)
    status, out, _ = run_tool(capsys, source, tmp_path / 'out', '--topic', '/stream')
    assert status == 0, out
    assert 'poses dropped: 12 (zero quaternion 12)' in out
    assert 'stream: 69 keyframes in 2 motions, 1 gaps over 0.5 s' in out


@pytest.mark.parametrize('storage', ['sqlite3', 'mcap'])
def test_negative_stamps_are_dropped_in_both_storages(tmp_path, capsys, storage):
    # Header stamps from -2 s to +2 s: before 1970, no ROS time and no bag log time.
    stamps = -2 * NS_PER_S + STEP * np.arange(81)
    positions, quat_xyzw = screw(stamps / NS_PER_S)
    receive = T0 + STEP * np.arange(81)
    source = stream_bag(tmp_path / 'in', POSE_STAMPED, stamps, positions, quat_xyzw,
                        receive=receive)
    status, out, _ = run_tool(capsys, source, tmp_path / 'out', '--topic', '/stream', '--rate', 20,
                              '--storage', storage)
    assert status == 0, out
    assert 'poses dropped: 40 (negative stamp 40)' in out
    assert 'skipped message 39 (t = ' in out and 'its stamp is negative (before 1970)' in out
    _, receive_ns, messages = written(tmp_path / 'out')
    poses = stream_decoders.pose_stamped_batch_to_numpy(messages)
    np.testing.assert_array_equal(poses.stamps_ns, 50_000_000 * np.arange(41))
    assert receive_ns == poses.stamps_ns.tolist()


def test_negative_requested_stamps_are_skipped(tmp_path, capsys):
    stamps = stamp_grid(11, start=0)
    requested = [-1, 5, 100_000_000, -NS_PER_S]
    camera = stream_messages(POSE_STAMPED, np.array(requested), np.zeros((4, 3)),
                             np.tile([0.0, 0.0, 0.0, 1.0], (4, 1)))
    source = stream_bag(tmp_path / 'in', ODOMETRY, stamps, *screw(stamps / NS_PER_S),
                        receive=stamps + 10, extra=[('/camera', POSE_STAMPED, list(zip(
                            [1, 2, 3, 4], camera)), [])])
    status, out, _ = run_tool(capsys, source, tmp_path / 'out', '--topic', '/stream',
                              '--at-stamps', '/camera')
    assert status == 0, out
    assert 'requested stamps: 2, skipped (outside the motions or in a gap): 0' in out
    assert '/camera message 0: skipped, its stamp is negative (before 1970)' in out
    assert '/camera message 3: skipped, its stamp is negative' in out
    assert written(tmp_path / 'out')[1] == [5, 100_000_000]


@pytest.mark.parametrize('storage', ['sqlite3', 'mcap'])
def test_negative_receive_times_are_written_by_no_storage(tmp_path, capsys, storage):
    messages = [(-5, bags.pose_array()), (7, bags.pose_array()), (-3, bags.string('x')),
                (9, bags.string('y'))]
    source = bags.write_bag(tmp_path / 'in', [
        ('/keyframes', POSE_ARRAY, messages[:2], []),
        ('/notes', STRING, messages[2:], [])])
    status, out, _ = run_tool(capsys, source, tmp_path / 'out', '--storage', storage,
                              '--copy-other-topics')
    assert status == 0, out
    assert ('skipped message 0 (t = -5 ns): its receive time is negative, which no bag log '
            'time can hold') in out
    assert ('warning: 1 messages of other topics were not copied: their receive times are '
            'negative') in out
    written = bags.read_bag(tmp_path / 'out')
    assert [t for t, _ in written['/trajectory'][1]] == [7]
    assert [t for t, _ in written['/notes'][1]] == [9]


def test_a_path_stamp_past_its_nanoseconds_is_a_skipped_message(tmp_path, capsys):
    # The last pose stamped sec = 2^31 - 1, nanosec = 2^32 - 1.
    stamps = (2 ** 31 - 2) * NS_PER_S + 100_000_000 * np.arange(9)
    path = bytearray(cdr.numpy_to_path(*bags.keyframes(9), stamps,
                                       Header.from_stamp_ns(int(stamps[0]), 'map')))
    last = cdr.path_to_numpy(bytes(path)).stamps_ns[-1]
    sec, nanosec = divmod(int(last), NS_PER_S)
    offset = bytes(path).rindex(sec.to_bytes(4, 'little') + nanosec.to_bytes(4, 'little'))
    path[offset:offset + 8] = (2 ** 31 - 1).to_bytes(4, 'little') + (2 ** 32 - 1).to_bytes(
        4, 'little')
    source = bags.write_bag(tmp_path / 'in', [('/keyframes', PATH, [
        (10, bytes(path)), (20, bags.path())], [])])
    status, out, _ = run_tool(capsys, source, tmp_path / 'out', '--topic', '/keyframes')
    assert status == 0, out
    assert ('skipped message 0 (t = 10 ns): nav_msgs/msg/Path: poses[8].header.stamp.nanosec '
            'at byte') in out
    assert 'is 4294967295; a builtin_interfaces/msg/Time holds fewer than 10^9' in out
    assert 'written: 1' in out


def test_a_stream_stamp_past_its_nanoseconds_is_a_skipped_message(tmp_path, capsys):
    stamps = stamp_grid(11)
    messages = stream_messages(POSE_STAMPED, stamps, *screw(seconds_of(stamps)))
    spoilt = bytearray(messages[4])
    spoilt[8:12] = (1_500_000_000).to_bytes(4, 'little')
    messages[4] = bytes(spoilt)
    source = bags.write_bag(tmp_path / 'in', [('/stream', POSE_STAMPED,
                                              list(zip(stamps.tolist(), messages)), [])])
    status, out, _ = run_tool(capsys, source, tmp_path / 'out', '--topic', '/stream')
    assert status == 0, out
    assert 'poses dropped: 1 (malformed 1)' in out
    assert 'header.stamp.nanosec at byte 8 is 1500000000' in out


def test_shared_receive_stamps_are_conflicts_and_the_summary_says_what_to_do(tmp_path, capsys):
    # Messages delivered in pairs: every receive stamp shared by two different poses.
    stamps = stamp_grid(20)
    receive = np.repeat(stamps[::2], 2)
    source = stream_bag(tmp_path / 'in', POSE_STAMPED, stamps, *screw(seconds_of(stamps)),
                        receive=receive)
    status, out, err = run_tool(capsys, source, tmp_path / 'out', '--topic', '/stream',
                                '--stamps', 'receive')
    assert status == 2
    assert 'conflicting stamps skipped: 10 (20 poses)' in out
    advice = ('messages received at the same time with different poses are conflicts: a '
              'recording whose messages arrive in bursts needs its header stamps (--stamps '
              'header)')
    assert f'note: {advice}' in out
    assert advice in err
    status, out, _ = run_tool(capsys, source, tmp_path / 'header', '--topic', '/stream')
    assert status == 0 and 'note:' not in out


def test_the_cap_is_checked_against_the_output_written(tmp_path, capsys):
    stamps = stamp_grid(81)
    source = stream_bag(tmp_path / 'in', POSE_STAMPED, stamps, *screw(seconds_of(stamps)))
    # One PoseStamped a sample, far below 1000 bytes: the keyframe topics' smallest trajectory
    # does not apply.
    status, out, _ = run_tool(capsys, source, tmp_path / 'out', '--topic', '/stream',
                              '--max-output-bytes', 1000, '--rate', 50)
    assert status == 0 and f'written: {len(rate_grid(stamps[0], stamps[-1], 50))}' in out
    status, _, err = run_tool(capsys, source, tmp_path / 'small', '--topic', '/stream',
                              '--max-output-bytes', 50, '--output-type', 'odometry')
    assert status == 1
    assert err.startswith('ERROR: max output bytes 50 is too small: a nav_msgs/msg/Odometry '
                          'message of one sample takes')
    # Each message names the 300-byte frame: past the cap, every motion is skipped.
    long_frame = stream_bag(tmp_path / 'long', POSE_STAMPED, stamps, *screw(seconds_of(stamps)),
                            frame_id='f' * 300)
    status, out, _ = run_tool(capsys, long_frame, tmp_path / 'long_out', '--topic', '/stream',
                              '--max-output-bytes', 200)
    size = len(stream_encoders.numpy_to_pose_stamped_batch([0], np.zeros((1, 3)), [[0, 0, 0, 1.0]],
                                                           'f' * 300)[0])
    assert status == 2
    assert f'its messages would take {size} bytes each; the output cap is 200 bytes' in out


def test_an_output_larger_than_the_disk_is_refused_before_computing(tmp_path, capsys):
    # Two poses 1000 s apart at 1 GHz: 10^12 PoseStamped of 84 bytes, 84 TB.
    stamps = np.array([T0, T0 + 1000 * NS_PER_S])
    source = stream_bag(tmp_path / 'in', POSE_STAMPED, stamps, *screw(seconds_of(stamps)))
    status, out, err = run_tool(capsys, source, tmp_path / 'out', '--topic', '/stream',
                                '--rate', 1e9, '--max-gap', 2000)
    assert (status, out) == (1, '')
    assert err.startswith('ERROR: the output would take at least 84000000000084 bytes '
                          '(1000000000001 samples of geometry_msgs/msg/PoseStamped), more '
                          'than the ')
    assert err.rstrip().endswith('nothing was computed')
    assert os.listdir(tmp_path) == ['in']


@pytest.mark.parametrize('arguments, message', [
    (['--rate', '1e-12'], 'rate must be a finite number of Hz in [4.65661e-10, 1e+09]'),
    (['--rate', '1e-300'], 'rate must be a finite number of Hz in [4.65661e-10, 1e+09]'),
    (['--max-gap', '1e300'], 'max gap must be a finite number of seconds in [1e-09, '
                             '2147483648]'),
])
def test_durations_past_the_span_of_ros_times_are_refused(tmp_path, capsys, arguments,
                                                          message):
    stamps = stamp_grid(5)
    source = stream_bag(tmp_path / 'in', POSE_STAMPED, stamps, *screw(seconds_of(stamps)))
    status, out, err = run_tool(capsys, source, tmp_path / 'out', '--topic', '/stream',
                                *arguments)
    assert (status, out) == (1, '')
    assert err.startswith(f'ERROR: {message}')


def test_a_long_frame_id_costs_its_length_once():
    # 2,001 transforms naming a 100 kB frame: the edges refer to one string, not to 2,001
    # fixed-width copies (800 MB).
    count = 2001
    stream = stream_decoders.tf_message_batch_to_numpy(stream_encoders.numpy_to_tf_message_batch(
        T0 + np.arange(count), np.zeros((count, 3)), np.tile([0.0, 0.0, 0.0, 1.0], (count, 1)),
        'x' * 100_000, 'y'))
    tracemalloc.start()
    try:
        edges = tf_tree.tf_edges(stream)
        _, peak = tracemalloc.get_traced_memory()
    finally:
        tracemalloc.stop()
    assert len(edges) == 1 and len(edges[0].stamps_ns) == count
    assert peak < 10_000_000, peak


def test_process_bag_drops_the_bad_poses_of_a_tf_stream(tmp_path):
    stamps = stamp_grid(21)
    positions, quat_xyzw = screw(seconds_of(stamps))
    quat_xyzw[10] = 0.0
    source = stream_bag(tmp_path / 'in', 'tf2_msgs/msg/TFMessage', stamps, positions, quat_xyzw)
    summary = process_bag(source, tmp_path / 'out',
                          BagOptions.of(topic='/stream', frames=('odom', 'base')))
    assert summary.stream.dropped == (('zero quaternion', 1),)
    assert summary.stream.keyframes == 20 and summary.stream.motions == 1


def _long_stream(path, count):
    """Write ``count`` noisy PoseStamped at 1 kHz in chunks: a long motion-capture recording."""
    rng = np.random.default_rng(7)
    writer = Writer(path, version=9, storage_plugin=StoragePlugin.SQLITE3)
    writer.open()
    connection = writer.add_connection('/stream', POSE_STAMPED, typestore=TYPESTORE)
    for lo in range(0, count, 1 << 15):
        index = np.arange(lo, min(lo + (1 << 15), count))
        positions, quat_xyzw = screw(index * 1e-3)
        positions += rng.normal(0.0, 5e-4, positions.shape)
        stamps = T0 + index * 1_000_000
        write_messages(writer, connection, stamps.tolist(),
                       stream_encoders.numpy_to_pose_stamped_batch(stamps, positions, quat_xyzw,
                                                                   'world'))
    writer.close()
    return path


def test_a_long_stream_costs_a_few_hundred_bytes_a_pose(tmp_path):
    # 100,000 poses: a whole SplineMotion of them would take some 0.1 GB, the message bytes
    # 8 MB; decoded in batches and built in pieces, the tool holds far less than either.
    count = 100_000
    source = _long_stream(tmp_path / 'in', count)
    tracemalloc.start()
    try:
        summary = process_bag(source, tmp_path / 'out', BagOptions.of(topic='/stream', rate=50.0))
        _, peak = tracemalloc.get_traced_memory()
    finally:
        tracemalloc.stop()
    assert summary.written == 5000 and summary.stream.keyframes == count
    assert peak / count < 1000, peak / count


def test_a_stream_read_in_many_batches_is_the_stream_read_in_one(tmp_path, monkeypatch):
    stamps = stamp_grid(81)
    positions, quat_xyzw = screw(seconds_of(stamps))
    quat_xyzw[40] = 0.0
    messages = stream_messages(POSE_STAMPED, stamps, positions, quat_xyzw)
    messages[7] = b'\x00\x01\x00\x00\x07'
    camera = stream_messages(POSE_STAMPED, stamps[::3] + 7, positions[::3], quat_xyzw[::3])
    source = bags.write_bag(tmp_path / 'in', [
        ('/stream', POSE_STAMPED, list(zip(stamps.tolist(), messages)), []),
        ('/camera', POSE_STAMPED, list(zip(stamps[::3].tolist(), camera)), [])])
    options = BagOptions.of(topic='/stream', at_stamps='/camera')
    one = process_bag(source, tmp_path / 'one', options)
    monkeypatch.setattr(stream_topics, 'STREAM_BATCH_MESSAGES', 4)
    many = process_bag(source, tmp_path / 'many', options)
    assert [(s.index, s.reason) for s in many.skipped] == [(s.index, s.reason)
                                                           for s in one.skipped]
    assert many.stream == one.stream
    assert bags.read_bag(tmp_path / 'many')['/trajectory'][1] == \
        bags.read_bag(tmp_path / 'one')['/trajectory'][1]
