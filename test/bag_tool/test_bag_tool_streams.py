# Copyright 2026 ratmotion_ros developers
#
# Licensed under the Apache License, Version 2.0 (the "License").

"""``ratmotion_bag`` on pose streams: every input and output type, resampling, gaps, errors."""

from dataclasses import replace
import heapq
import os
from pathlib import Path

import bag_tool_bags as bags
from message_types import MULTI_DOF
from message_types import ODOMETRY
from message_types import PATH
from message_types import POINT_STAMPED
from message_types import POSE_ARRAY
from message_types import POSE_STAMPED
from message_types import POSE_WITH_COVARIANCE
from message_types import STREAM_TYPES
from message_types import STRING
from message_types import TF_MESSAGE
from message_types import TRANSFORM_STAMPED
from msg_adapters import cdr
from msg_adapters import stream_decoders
from msg_adapters.rosbags_msgs import TYPESTORE
from msg_adapters.stamps import INT32_MAX
from msg_adapters.stamps import NS_PER_S
from msg_adapters.stamps import seconds_after
import numpy as np
import pytest
from ratmotion_ros.bag_tool import cli as bag_tool
from ratmotion_ros.bag_tool.errors import BagToolError
from ratmotion_ros.bag_tool.errors import NothingWrittenError
from ratmotion_ros.bag_tool.options import BagOptions
from ratmotion_ros.bag_tool.processing import process_bag
from ratmotion_ros.core import interpolate_motion
from ratmotion_ros.streams import resample as bag_tool_streams
from ratmotion_ros.tools import sample_bags
from rosbags.rosbag2 import Reader
from scipy.spatial.transform import Rotation
from stream_bags import circle
from stream_bags import header_msg
from stream_bags import MARGIN_NS
from stream_bags import OMEGA
from stream_bags import rate_grid
from stream_bags import run_tool
from stream_bags import screw
from stream_bags import seconds_of
from stream_bags import serialize
from stream_bags import stamp_grid
from stream_bags import STEP
from stream_bags import stream_bag
from stream_bags import stream_messages
from stream_bags import T0
from stream_bags import transform_msg
from stream_bags import TYPES
from stream_bags import VELOCITY
from stream_bags import written


def _screw_bag(path, msgtype=ODOMETRY, count=41, **kwargs):
    stamps = stamp_grid(count)
    return stream_bag(path, msgtype, stamps, *screw(seconds_of(stamps)), **kwargs), stamps


def _quat_close(actual, expected, atol):
    # q and -q are the same rotation.
    error = np.minimum(np.abs(actual - expected).max(axis=1),
                       np.abs(actual + expected).max(axis=1))
    assert error.max() <= atol, error.max()


@pytest.mark.parametrize('msgtype', STREAM_TYPES)
def test_every_stream_type_resampled_at_its_keyframe_stamps(tmp_path, capsys, msgtype):
    source, stamps = _screw_bag(tmp_path / 'in', msgtype)
    frames = ['--frames', 'odom', 'base'] if msgtype == TF_MESSAGE else []
    status, out, err = run_tool(capsys, source, tmp_path / 'out', '--topic', '/stream',
                                '--samples-per-segment', 4, *frames)
    assert (status, err) == (0, '')
    assert f'/stream ({msgtype}) -> /trajectory ({POSE_STAMPED})' in out
    assert 'messages processed: 41, written: 161, skipped: 0, trajectory poses: 161' in out
    connection, receive, messages = written(tmp_path / 'out')
    assert connection.msgtype == POSE_STAMPED
    poses = stream_decoders.pose_stamped_batch_to_numpy(messages)
    # The keyframe stamps, to the nanosecond, and 3 equal steps between each two.
    np.testing.assert_array_equal(poses.stamps_ns[::4], stamps)
    np.testing.assert_array_equal(np.diff(poses.stamps_ns), STEP // 4)
    assert receive == poses.stamps_ns.tolist()
    assert set(poses.frame_ids) == {'odom'}
    positions, quat_xyzw = screw(seconds_of(poses.stamps_ns))
    np.testing.assert_allclose(poses.positions, positions, rtol=0, atol=1e-7)
    _quat_close(poses.quat_xyzw, quat_xyzw, 1e-9)


@pytest.mark.parametrize('storage', ['sqlite3', 'mcap'])
def test_odometry_twist_of_a_screw_is_its_constant_body_twist(tmp_path, capsys, storage):
    source, stamps = _screw_bag(tmp_path / 'in', storage=storage)
    status, out, _ = run_tool(capsys, source, tmp_path / 'out', '--topic', '/stream', '--rate',
                              200, '--output-type', 'odometry', '--storage', storage)
    assert status == 0
    connection, receive, messages = written(tmp_path / 'out')
    assert connection.msgtype == ODOMETRY
    odometry = stream_decoders.odometry_batch_to_numpy(messages)
    np.testing.assert_array_equal(odometry.stamps_ns, rate_grid(stamps[0], stamps[-1], 200))
    assert receive == odometry.stamps_ns.tolist()
    assert set(odometry.frame_ids) == {'odom'} and set(odometry.child_frame_ids) == {'base'}
    inside = (odometry.stamps_ns >= T0 + MARGIN_NS) & (odometry.stamps_ns <= stamps[-1] -
                                                       MARGIN_NS)
    np.testing.assert_allclose(odometry.linear[inside], np.tile(VELOCITY, (inside.sum(), 1)),
                               rtol=0, atol=1e-6)
    np.testing.assert_allclose(odometry.angular[inside], np.tile(OMEGA, (inside.sum(), 1)),
                               rtol=0, atol=1e-6)
    positions, _ = screw(seconds_of(odometry.stamps_ns))
    np.testing.assert_allclose(odometry.positions, positions, rtol=0, atol=1e-7)


@pytest.mark.parametrize('msgtype', [POSE_STAMPED, POSE_WITH_COVARIANCE])
def test_odometry_of_a_circle_at_constant_speed(tmp_path, capsys, msgtype):
    stamps = stamp_grid(61)
    positions, quat_xyzw, _ = circle(seconds_of(stamps))
    source = stream_bag(tmp_path / 'in', msgtype, stamps, positions, quat_xyzw, frame_id='map')
    status, _, _ = run_tool(capsys, source, tmp_path / 'out', '--topic', '/stream', '--rate', 100,
                            '--output-type', 'odometry', '--child-frame', 'robot')
    assert status == 0
    odometry = stream_decoders.odometry_batch_to_numpy(written(tmp_path / 'out')[2])
    assert set(odometry.child_frame_ids) == {'robot'}
    want_positions, want_quat, velocity = circle(seconds_of(odometry.stamps_ns))
    np.testing.assert_allclose(odometry.positions, want_positions, rtol=0, atol=1e-6)
    _quat_close(odometry.quat_xyzw, want_quat, 1e-12)
    inside = (odometry.stamps_ns >= T0 + MARGIN_NS) & (odometry.stamps_ns <= stamps[-1] -
                                                       MARGIN_NS)
    # The twist in the child frame: the rotation's inverse applied to the world velocity.
    body = Rotation.from_quat(want_quat).inv().apply(velocity)
    np.testing.assert_allclose(odometry.linear[inside], body[inside], rtol=0, atol=1e-6)
    np.testing.assert_allclose(odometry.angular, 0.0, rtol=0, atol=1e-9)


def test_the_default_child_frame_is_base_link(tmp_path, capsys):
    stamps = stamp_grid(9)
    source = stream_bag(tmp_path / 'in', POSE_STAMPED, stamps, *screw(seconds_of(stamps)))
    status, out, _ = run_tool(capsys, source, tmp_path / 'out', '--topic', '/stream',
                              '--output-type', 'tf')
    assert status == 0 and "frames 'odom' -> 'base_link'" in out
    transforms = stream_decoders.tf_message_batch_to_numpy(written(tmp_path / 'out')[2])
    assert set(zip(transforms.frame_ids, transforms.child_frame_ids)) == {('odom', 'base_link')}


def test_path_output_is_one_path_per_motion(tmp_path, capsys):
    stamps = np.concatenate([stamp_grid(11), stamp_grid(9, start=T0 + 2 * NS_PER_S)])
    source = stream_bag(tmp_path / 'in', ODOMETRY, stamps, *screw(seconds_of(stamps)))
    status, out, _ = run_tool(capsys, source, tmp_path / 'out', '--topic', '/stream',
                              '--output-type', 'path', '--rate', 40)
    assert status == 0 and 'written: 2' in out
    connection, receive, messages = written(tmp_path / 'out')
    assert connection.msgtype == PATH
    paths = [cdr.path_to_numpy(data) for data in messages]
    np.testing.assert_array_equal(paths[0].stamps_ns, rate_grid(stamps[0], stamps[10], 40))
    np.testing.assert_array_equal(paths[1].stamps_ns, rate_grid(stamps[11], stamps[-1], 40))
    assert receive == [int(p.stamps_ns[0]) for p in paths]
    for path in paths:
        assert path.header.stamp_ns == path.stamps_ns[0] and path.header.frame_id == 'odom'
        positions, quat_xyzw = screw(seconds_of(path.stamps_ns))
        np.testing.assert_allclose(path.positions, positions, rtol=0, atol=1e-7)
        _quat_close(path.quat_xyzw, quat_xyzw, 1e-9)


def test_multi_dof_output_has_exact_velocities_and_accelerations(tmp_path, capsys):
    source, stamps = _screw_bag(tmp_path / 'in', TRANSFORM_STAMPED)
    status, _, _ = run_tool(capsys, source, tmp_path / 'out', '--topic', '/stream',
                            '--output-type', 'multi_dof', '--rate', 100)
    assert status == 0
    connection, receive, [data] = written(tmp_path / 'out')
    grid = rate_grid(stamps[0], stamps[-1], 100)
    assert connection.msgtype == MULTI_DOF and receive == [grid[0]]
    message = TYPESTORE.deserialize_cdr(data, MULTI_DOF)
    assert message.joint_names == ['base'] and message.header.frame_id == 'odom'
    assert (message.header.stamp.sec, message.header.stamp.nanosec) == divmod(int(grid[0]),
                                                                              NS_PER_S)
    points = message.points
    assert len(points) == len(grid)
    offsets = np.array([p.time_from_start.sec * NS_PER_S + p.time_from_start.nanosec
                        for p in points])
    np.testing.assert_array_equal(offsets, grid - grid[0])
    t = seconds_of(grid)
    positions, quat_xyzw = screw(t)
    got = np.array([[p.transforms[0].translation.x, p.transforms[0].translation.y,
                     p.transforms[0].translation.z] for p in points])
    np.testing.assert_allclose(got, positions, rtol=0, atol=1e-7)
    rotation = Rotation.from_quat(quat_xyzw)
    # World-frame velocities of a constant body twist: R omega and R v; their derivatives
    # R (omega x v) (linear) and 0 (angular: omega_world is constant).
    velocity = np.array([[p.velocities[0].linear.x, p.velocities[0].linear.y,
                          p.velocities[0].linear.z] for p in points])
    angular = np.array([[p.velocities[0].angular.x, p.velocities[0].angular.y,
                         p.velocities[0].angular.z] for p in points])
    acceleration = np.array([[p.accelerations[0].linear.x, p.accelerations[0].linear.y,
                              p.accelerations[0].linear.z] for p in points])
    inside = (t >= MARGIN_NS / NS_PER_S) & (t <= t[-1] - MARGIN_NS / NS_PER_S)
    np.testing.assert_allclose(velocity[inside], rotation.apply(VELOCITY)[inside], rtol=0,
                               atol=1e-6)
    np.testing.assert_allclose(angular[inside], rotation.apply(OMEGA)[inside], rtol=0,
                               atol=1e-6)
    np.testing.assert_allclose(acceleration[inside],
                               rotation.apply(np.cross(OMEGA, VELOCITY))[inside], rtol=0,
                               atol=1e-4)


def _tf_bag(path, stamps):
    """Write a /tf topic of two pairs per message: map -> odom fixed, odom -> base moving."""
    positions, quat_xyzw = screw(seconds_of(stamps))
    messages = [serialize(TYPES[TF_MESSAGE](transforms=[
        transform_msg(s, 'map', 'odom', [1, 2, 3], [0, 0, 0, 1]),
        transform_msg(s, 'odom', 'base', p, q)]), TF_MESSAGE)
        for s, p, q in zip(stamps, positions, quat_xyzw)]
    return bags.write_bag(path, [('/tf', TF_MESSAGE, list(zip(stamps.tolist(), messages)), [])])


def test_tf_frames_select_the_pair(tmp_path, capsys):
    stamps = stamp_grid(21)
    source = _tf_bag(tmp_path / 'in', stamps)
    status, out, _ = run_tool(capsys, source, tmp_path / 'out', '--topic', '/tf', '--frames',
                              'odom', 'base', '--output-type', 'tf', '--output-topic', '/tf')
    assert status == 0 and 'skipped: 0' in out
    connection, _, messages = written(tmp_path / 'out', '/tf')
    transforms = stream_decoders.tf_message_batch_to_numpy(messages)
    assert set(zip(transforms.frame_ids, transforms.child_frame_ids)) == {('odom', 'base')}
    positions, _ = screw(seconds_of(transforms.stamps_ns))
    np.testing.assert_allclose(transforms.translations, positions, rtol=0, atol=1e-7)


def test_tf_without_frames_is_an_error_that_lists_the_pairs(tmp_path, capsys):
    source = _tf_bag(tmp_path / 'in', stamp_grid(5))
    status, out, err = run_tool(capsys, source, tmp_path / 'out', '--topic', '/tf')
    assert (status, out) == (1, '')
    assert err == ('ERROR: topic /tf: a tf2_msgs/msg/TFMessage topic holds many frame pairs; '
                   "name one with --frames PARENT CHILD (present: 'map' -> 'odom', 'odom' -> "
                   "'base')\n")
    assert os.listdir(tmp_path) == ['in']


def test_a_missing_frame_pair_is_an_error_that_lists_the_pairs(tmp_path, capsys):
    # A TFMessage topic without the pair gives a chain instead: test_bag_tool_tf_chain.py.
    stamps = stamp_grid(5)
    source = stream_bag(tmp_path / 'in', TRANSFORM_STAMPED, stamps, *screw(seconds_of(stamps)))
    status, _, err = run_tool(capsys, source, tmp_path / 'out', '--topic', '/stream', '--frames',
                              'base', 'odom')
    assert status == 1
    assert err == ("ERROR: topic /stream: no transform from 'base' to 'odom' in the topic; "
                   "present: 'odom' -> 'base'\n")
    assert os.listdir(tmp_path) == ['in']


def test_a_gap_splits_the_stream_and_a_single_pose_is_not_served(tmp_path, capsys):
    # Motion 0: 0 .. 0.5 s; gap; a single pose at 1.5 s; gap; motion 1: 2.5 .. 3 s.
    stamps = np.concatenate([stamp_grid(11), [T0 + 1_500_000_000],
                             stamp_grid(11, start=T0 + 2_500_000_000)])
    source = stream_bag(tmp_path / 'in', ODOMETRY, stamps, *screw(seconds_of(stamps)))
    status, out, _ = run_tool(capsys, source, tmp_path / 'out', '--topic', '/stream', '--rate', 10,
                              '--max-gap', 0.3)
    assert status == 0
    assert ('stream: 23 keyframes in 2 motions, 2 gaps over 0.3 s, 1 single poses not '
            'interpolated') in out
    poses = stream_decoders.pose_stamped_batch_to_numpy(written(tmp_path / 'out')[2])
    # The one grid of 10 Hz, only inside the motions.
    np.testing.assert_array_equal(poses.stamps_ns, np.concatenate(
        [rate_grid(stamps[0], stamps[10], 10), rate_grid(stamps[12], stamps[-1], 10)]))


def test_the_default_max_gap_is_half_a_second(tmp_path, capsys):
    stamps = np.concatenate([stamp_grid(3, step=500_000_000), [T0 + 1_500_000_001]])
    source = stream_bag(tmp_path / 'in', ODOMETRY, stamps, *screw(seconds_of(stamps)))
    summary = process_bag(source, tmp_path / 'out', BagOptions.of(topic='/stream'))
    assert (summary.stream.motions, summary.stream.gaps, summary.stream.single_poses) == (1, 1, 1)
    assert summary.stream.max_gap_s == bag_tool_streams.DEFAULT_MAX_GAP_S == 0.5


def test_the_rate_grid_is_the_multiples_of_the_period_in_nanoseconds(tmp_path):
    stamps = np.concatenate([stamp_grid(21), stamp_grid(21, start=T0 + 3 * NS_PER_S + 7)])
    source = stream_bag(tmp_path / 'in', POSE_STAMPED, stamps, *screw(seconds_of(stamps)))
    process_bag(source, tmp_path / 'out', BagOptions.of(topic='/stream', rate=300.0))
    poses = stream_decoders.pose_stamped_batch_to_numpy(written(tmp_path / 'out')[2])
    # 1e9 / 300 rounded: every motion samples the same absolute grid, whatever its start.
    period = 3_333_333
    first, last = -(-stamps[[0, 21]] // period), stamps[[20, 41]] // period
    k = np.concatenate([np.arange(first[0], last[0] + 1), np.arange(first[1], last[1] + 1)])
    np.testing.assert_array_equal(poses.stamps_ns, k * period)


def _camera_bag(path, stamps, camera, camera_receive=None, storage='sqlite3'):
    """Write an Odometry stream and a PointStamped 'camera' topic stamped ``camera``."""
    points = [serialize(TYPES[POINT_STAMPED](header=header_msg(s, 'cam'),
                                             point=TYPES['geometry_msgs/msg/Point'](0, 0, 0)),
                        POINT_STAMPED) for s in camera]
    receive = camera if camera_receive is None else camera_receive
    return stream_bag(path, ODOMETRY, stamps, *screw(seconds_of(stamps)), extra=[
        ('/camera', POINT_STAMPED, list(zip(np.asarray(receive).tolist(), points)), [])],
        storage=storage)


def test_at_stamps_gives_exactly_the_requested_stamps(tmp_path, capsys):
    stamps = np.concatenate([stamp_grid(11), stamp_grid(11, start=T0 + 2 * NS_PER_S)])
    inside = [T0 + 1, T0 + 123_456_789, T0 + 500_000_000, T0 + 2 * NS_PER_S + 33,
              T0 + 2 * NS_PER_S + 499_999_999]
    outside = [T0 - 1, T0 + NS_PER_S, T0 + 2 * NS_PER_S + 500_000_001]
    camera = np.array(sorted(inside + outside))
    source = _camera_bag(tmp_path / 'in', stamps, camera)
    status, out, _ = run_tool(capsys, source, tmp_path / 'out', '--topic', '/stream',
                              '--at-stamps', '/camera', '--output-type', 'odometry')
    assert status == 0
    assert 'requested stamps: 8, skipped (outside the motions or in a gap): 3' in out
    odometry = stream_decoders.odometry_batch_to_numpy(written(tmp_path / 'out')[2])
    np.testing.assert_array_equal(odometry.stamps_ns, inside)
    positions, _ = screw(seconds_of(inside))
    np.testing.assert_allclose(odometry.positions, positions, rtol=0, atol=1e-7)


def test_receive_stamps_for_the_stream_and_the_requested_topic(tmp_path, capsys):
    stamps = stamp_grid(11)
    # Header stamps far from the receive stamps, which carry the timing.
    camera_receive = np.array([T0 + 100_000_000, T0 + 250_000_000, T0 + 900_000_000])
    messages = stream_messages(ODOMETRY, np.zeros(11, np.int64), *screw(seconds_of(stamps)))
    source = bags.write_bag(tmp_path / 'in', [
        ('/stream', ODOMETRY, list(zip(stamps.tolist(), messages)), []),
        ('/camera', STRING, [(int(t), bags.string('frame')) for t in camera_receive],
         [])])
    status, out, _ = run_tool(capsys, source, tmp_path / 'out', '--topic', '/stream',
                              '--at-stamps', '/camera', '--stamps', 'receive')
    assert status == 0 and 'requested stamps: 3, skipped (outside the motions or in a gap): 1' \
        in out
    poses = stream_decoders.pose_stamped_batch_to_numpy(written(tmp_path / 'out')[2])
    np.testing.assert_array_equal(poses.stamps_ns, camera_receive[:2])
    positions, _ = screw(seconds_of(camera_receive[:2]))
    np.testing.assert_allclose(poses.positions, positions, rtol=0, atol=1e-7)


# The second poses at stamps 3 and 6 are recorded at the same stamp, or 200 ns later: too close
# for a motion to separate them (the core would reject the motion), so the same stamp.
@pytest.mark.parametrize('later_ns', [0, 200])
def test_duplicates_are_dropped_and_conflicts_skipped(tmp_path, capsys, later_ns):
    stamps = stamp_grid(11)
    positions, quat_xyzw = screw(seconds_of(stamps))
    # Message order shuffled; stamp 3 recorded twice (the second with -q), stamp 6 twice with
    # different poses.
    order = [0, 2, 1, 3, 3, 4, 5, 6, 6, 7, 8, 9, 10]
    all_stamps = stamps[order].copy()
    all_stamps[[4, 8]] += later_ns
    all_positions, all_quat = positions[order].copy(), quat_xyzw[order].copy()
    all_quat[4] *= -1
    all_positions[8, 0] += 0.01
    source = stream_bag(tmp_path / 'in', POSE_STAMPED, all_stamps, all_positions, all_quat)
    status, out, _ = run_tool(capsys, source, tmp_path / 'out', '--topic', '/stream',
                              '--samples-per-segment', 1)
    assert status == 0
    assert 'duplicates dropped: 1, conflicting stamps skipped: 1 (2 poses)' in out
    poses = stream_decoders.pose_stamped_batch_to_numpy(written(tmp_path / 'out')[2])
    np.testing.assert_array_equal(poses.stamps_ns, np.delete(stamps, 6))


def test_malformed_and_invalid_messages_are_skipped_and_listed(tmp_path, capsys):
    stamps = stamp_grid(9)
    positions, quat_xyzw = screw(seconds_of(stamps))
    positions[2, 1] = np.nan
    quat_xyzw[4] = 0.0
    messages = stream_messages(ODOMETRY, stamps, positions, quat_xyzw)
    messages[6] = b'\x00\x01\x00\x00\x07'
    messages.append(stream_messages(ODOMETRY, stamps[-1:] + STEP, positions[-1:],
                                    quat_xyzw[-1:], child='elsewhere')[0])
    receive = (np.arange(len(messages)) + 1) * 10
    source = bags.write_bag(tmp_path / 'in', [('/stream', ODOMETRY,
                                              list(zip(receive.tolist(), messages)), [])])
    status, out, _ = run_tool(capsys, source, tmp_path / 'out', '--topic', '/stream')
    assert status == 0
    assert 'messages processed: 10, written: 101, skipped: 4' in out
    assert 'skipped message 2 (t = 30 ns): its pose is not finite (NaN or inf)' in out
    assert 'skipped message 4 (t = 50 ns): its quaternion is zero' in out
    assert 'skipped message 6 (t = 70 ns): nav_msgs/msg/Odometry: truncated' in out
    assert ("skipped message 9 (t = 100 ns): its frames differ from the stream's 'odom' -> "
            "'base'") in out


def test_a_motion_the_core_rejects_is_skipped_and_listed(tmp_path, capsys):
    # Stamps a few ns apart: the conflict of 30..71 ns leaves 0 and 4 ns, separable among
    # their first neighbours but not among the ones left, so that the core rejects the motion.
    burst = T0 + 2 * NS_PER_S + np.array([0, 4, 30, 33, 58, 71, 4670995, 8588206, 13831342])
    stamps = np.concatenate([stamp_grid(5), burst])
    positions, quat_xyzw = screw(seconds_of(stamps))
    positions[5:] += np.arange(9)[:, None]
    source = stream_bag(tmp_path / 'in', ODOMETRY, stamps, positions, quat_xyzw)
    status, out, _ = run_tool(capsys, source, tmp_path / 'out', '--topic', '/stream')
    assert status == 0
    assert (f'skipped motion 1 (5 keyframes, t = {burst[0]} .. {burst[-1]} ns): consecutive '
            'times must be at least') in out
    assert 'written: 81' in out


def test_a_motion_over_the_output_cap_is_skipped(tmp_path, capsys):
    stamps = np.concatenate([stamp_grid(3), stamp_grid(30, start=T0 + 2 * NS_PER_S)])
    source = stream_bag(tmp_path / 'in', ODOMETRY, stamps, *screw(seconds_of(stamps)))
    cap = cdr.path_size(41, 'odom')
    status, out, _ = run_tool(capsys, source, tmp_path / 'out', '--topic', '/stream',
                              '--output-type', 'path', '--max-output-bytes', cap)
    assert status == 0 and 'written: 1' in out
    assert (f'skipped motion 1 (30 keyframes, t = {stamps[3]} .. {stamps[-1]} ns): its message '
            f'of 581 samples would take {cdr.path_size(581, "odom")} bytes; the output cap is '
            f'{cap} bytes') in out


def test_stamps_past_the_int32_seconds_skip_the_motion(tmp_path, capsys):
    stamps = stamp_grid(10)
    late = (INT32_MAX + 1) * NS_PER_S + STEP * np.arange(5)
    receive = np.concatenate([stamps[:5], late])
    source = stream_bag(tmp_path / 'in', ODOMETRY, stamps, *screw(seconds_of(stamps)),
                        receive=receive)
    status, out, _ = run_tool(capsys, source, tmp_path / 'out', '--topic', '/stream', '--stamps',
                              'receive', '--samples-per-segment', 2)
    assert status == 0 and 'written: 9' in out
    assert (f'skipped motion 1 (5 keyframes, t = {late[0]} .. {late[-1]} ns): its stamps lie '
            'outside the int32 seconds of builtin_interfaces/Time') in out
    poses = stream_decoders.pose_stamped_batch_to_numpy(written(tmp_path / 'out')[2])
    np.testing.assert_array_equal(poses.stamps_ns[::2], stamps[:5])
    (tmp_path / 'late').mkdir()
    source = stream_bag(tmp_path / 'late' / 'in', ODOMETRY, stamps[:5],
                        *screw(seconds_of(stamps[:5])), receive=late)
    status, _, err = run_tool(capsys, source, tmp_path / 'late' / 'out', '--topic', '/stream',
                              '--stamps', 'receive')
    assert status == 2
    assert err.startswith('ERROR: no output message could be written to /trajectory')


def test_a_stream_of_single_poses_writes_nothing(tmp_path, capsys):
    stamps = stamp_grid(4, step=NS_PER_S)
    source = stream_bag(tmp_path / 'in', ODOMETRY, stamps, *screw(seconds_of(stamps)))
    with pytest.raises(NothingWrittenError) as caught:
        process_bag(source, tmp_path / 'out', BagOptions.of(topic='/stream'))
    assert caught.value.summary.stream.single_poses == 4
    assert os.listdir(tmp_path) == ['in']
    status, out, _ = run_tool(capsys, source, tmp_path / 'out', '--topic', '/stream')
    assert status == 2 and out.startswith('could not write')


def test_a_rate_grid_that_misses_a_motion_lists_it(tmp_path, capsys):
    stamps = np.concatenate([stamp_grid(5), stamp_grid(2, start=T0 + 2 * NS_PER_S + 10,
                                                       step=1000)])
    source = stream_bag(tmp_path / 'in', ODOMETRY, stamps, *screw(seconds_of(stamps)))
    status, out, _ = run_tool(capsys, source, tmp_path / 'out', '--topic', '/stream', '--rate', 10)
    assert status == 0
    assert 'skipped motion 1 (2 keyframes' in out
    assert 'none of the output stamps lies within it' in out


def test_copied_topics_are_merged_in_time(tmp_path, capsys):
    stamps = stamp_grid(5)
    notes = [(int(T0 + 30_000_000), bags.string('a')), (int(T0 + 500), bags.string('b'))]
    source = stream_bag(tmp_path / 'in', ODOMETRY, stamps, *screw(seconds_of(stamps)),
                        extra=[('/notes', STRING, notes, [])])
    progress = []
    summary = process_bag(source, tmp_path / 'out',
                          BagOptions.of(topic='/stream', rate=50.0, copy_other_topics=True),
                          progress=lambda done, total: progress.append((done, total)))
    # The grid of 50 Hz from 16.5 ms after the first stamp: 10 samples.
    assert (summary.written, summary.copied) == (10, 2)
    assert progress == [(done, 12) for done in range(1, 13)]
    with Reader(tmp_path / 'out') as reader:
        order = [(c.topic, t) for c, t, _ in reader.messages()]
    assert [t for _, t in order] == sorted(t for _, t in order)
    assert [topic for topic, _ in order][:4] == ['/notes', '/trajectory', '/notes',
                                                 '/trajectory']


@pytest.mark.parametrize('arguments, message', [
    (['--output-type', 'odometry'], 'output type odometry needs a stream topic; topic '
                                    '/keyframes has type geometry_msgs/msg/PoseArray, whose '
                                    'output is pose_array'),
    (['--rate', '10'], 'rate apply to stream topics'),
    (['--stamps', 'receive', '--max-gap', '1'], 'stamps, max gap apply to stream topics'),
    (['--frames', 'a', 'b'], 'frames apply to stream topics'),
    (['--at-stamps', '/keyframes'], 'at stamps apply to stream topics'),
    (['--child-frame', 'x'], 'child frame apply to stream topics'),
])
def test_stream_options_are_refused_for_keyframe_topics(tmp_path, capsys, arguments, message):
    source = bags.write_bag(tmp_path / 'in', [('/keyframes', POSE_ARRAY,
                                              [(1, bags.pose_array())], [])])
    status, out, err = run_tool(capsys, source, tmp_path / 'out', *arguments)
    assert (status, out) == (1, '')
    assert err.startswith(f'ERROR: {message}')
    assert os.listdir(tmp_path) == ['in']


def test_a_path_topic_keeps_its_own_output_type(tmp_path, capsys):
    source = bags.write_bag(tmp_path / 'in', [('/keyframes', PATH, [(1, bags.path())], [])])
    status, _, _ = run_tool(capsys, source, tmp_path / 'out', '--output-type', 'path')
    assert status == 0
    assert bags.read_bag(tmp_path / 'out')['/trajectory'][0].msgtype == PATH


@pytest.mark.parametrize('msgtype, arguments, message', [
    (ODOMETRY, ['--output-type', 'pose_array'],
     'output type pose_array is for geometry_msgs/msg/PoseArray topics'),
    (ODOMETRY, ['--frames', 'odom', 'base'],
     'frames select a transform of geometry_msgs/msg/TransformStamped or '
     'tf2_msgs/msg/TFMessage topics'),
    (TF_MESSAGE, ['--frames', 'odom', 'base', '--child-frame', 'x'],
     'child frame names the moving frame of geometry_msgs/msg/PoseStamped or '
     'geometry_msgs/msg/PoseWithCovarianceStamped topics'),
    (ODOMETRY, ['--at-stamps', '/nothing'], 'at stamps topic /nothing is not in'),
    (ODOMETRY, ['--at-stamps', '/notes'], f'at stamps topic /notes has type {STRING}, '
                                          'which does not start with a std_msgs/msg/Header'),
    (ODOMETRY, ['--at-stamps', '/custom'], 'at stamps topic /custom has type my_msgs/msg/Thing, '
                                           'which is not a standard ROS 2 Jazzy type'),
    (ODOMETRY, ['--at-stamps', '/mixed'],
     'at stamps topic /mixed has type geometry_msgs/msg/PointStamped and std_msgs/msg/String'),
])
def test_stream_option_errors(tmp_path, capsys, msgtype, arguments, message):
    stamps = stamp_grid(5)
    point = serialize(TYPES[POINT_STAMPED](header=header_msg(T0, 'c'),
                                           point=TYPES['geometry_msgs/msg/Point'](0, 0, 0)),
                      POINT_STAMPED)
    source = bags.write_old_bag(tmp_path / 'in', [
        ('/stream', msgtype, list(zip(stamps.tolist(), stream_messages(
            msgtype, stamps, *screw(seconds_of(stamps)))))),
        ('/notes', STRING, [(T0, bags.string('a'))]),
        ('/custom', 'my_msgs/msg/Thing', [(T0, b'\x00\x01\x00\x00')]),
        ('/mixed', POINT_STAMPED, [(T0, point)]),
        ('/mixed', STRING, [(T0, bags.string('b'))])], 4)
    status, out, err = run_tool(capsys, source, tmp_path / 'out', '--topic', '/stream', *arguments)
    assert (status, out) == (1, '')
    assert err.startswith(f'ERROR: {message}'), err
    assert os.listdir(tmp_path) == ['in']


@pytest.mark.parametrize('arguments, message', [
    (['--rate', '0'], 'argument --rate: expected a finite number > 0, got 0'),
    (['--rate', 'nan'], 'argument --rate: expected a finite number > 0, got nan'),
    (['--rate', 'fast'], "argument --rate: expected a number > 0, got 'fast'"),
    (['--max-gap', '-1'], 'argument --max-gap: expected a finite number > 0, got -1'),
    (['--rate', '10', '--at-stamps', '/c'], 'argument --at-stamps: not allowed with argument '
                                            '--rate'),
    (['--rate', '10', '--samples-per-segment', '3'], 'argument --samples-per-segment: not '
                                                     'allowed with argument --rate'),
    (['--output-type', 'image'], "argument --output-type: invalid choice: 'image'"),
    (['--stamps', 'bag'], "argument --stamps: invalid choice: 'bag'"),
    (['--frames', 'a'], 'argument --frames: expected 2 arguments'),
])
def test_bad_stream_arguments(tmp_path, capsys, arguments, message):
    status, out, err = run_tool(capsys, tmp_path / 'in', tmp_path / 'out', *arguments)
    assert (status, out) == (1, '')
    assert f'ERROR: {message}' in err


MAX_GAP = ('max gap must be a finite number of seconds in [1e-09, 2147483648] (1 ns to the '
           'span of ROS times)')
RATE = ('rate must be a finite number of Hz in [4.65661e-10, 1e+09] (a period of 1 ns to '
        '2147483648 s, the span of ROS times)')


@pytest.mark.parametrize('kwargs, message', [
    ({'output_type': 'image'}, "output type 'image' is not one of pose_array, path, "
                               'pose_stamped, odometry, multi_dof, tf'),
    ({'stamps': 'bag'}, "stamps 'bag' is not one of header, receive"),
    ({'frames': 'ab'}, "frames must be two non-empty frame ids (PARENT CHILD), got 'ab'"),
    ({'frames': ('a', '')}, 'frames must be two non-empty frame ids'),
    ({'frames': ('a', 'b', 'c')}, 'frames must be two non-empty frame ids'),
    ({'max_gap': 0}, f'{MAX_GAP}, got 0'),
    ({'max_gap': True}, f'{MAX_GAP}, got True'),
    # Durations become nanoseconds: none past the span of ROS times, none shorter than 1 ns.
    ({'max_gap': 1e300}, f'{MAX_GAP}, got 1e+300'),
    ({'max_gap': 2.0 ** 31 + 1.0}, f'{MAX_GAP}, got 2147483649.0'),
    ({'max_gap': 1e-12}, f'{MAX_GAP}, got 1e-12'),
    ({'rate': float('inf')}, f'{RATE}, got inf'),
    ({'rate': 2e9}, f'{RATE}, got 2000000000.0'),
    ({'rate': 1e-12}, f'{RATE}, got 1e-12'),
    ({'rate': 1e-300}, f'{RATE}, got 1e-300'),
    ({'at_stamps': 'camera'}, "at stamps topic 'camera' is not a fully qualified ROS 2 topic"),
    ({'rate': 10, 'at_stamps': '/c'}, 'rate and at stamps exclude each other'),
    ({'child_frame': ''}, "child frame must be a non-empty frame id, got ''"),
])
def test_process_bag_checks_the_stream_arguments(tmp_path, kwargs, message):
    # At argument time: the input bag does not even exist.
    with pytest.raises(BagToolError) as caught:
        process_bag(tmp_path / 'in', tmp_path / 'out', BagOptions.of(**kwargs))
    assert str(caught.value).startswith(message)


def test_a_malformed_requested_message_is_skipped_and_listed(tmp_path, capsys):
    stamps = stamp_grid(11)
    good = serialize(TYPES[POINT_STAMPED](header=header_msg(T0 + 7, 'c'),
                                          point=TYPES['geometry_msgs/msg/Point'](0, 0, 0)),
                     POINT_STAMPED)
    source = stream_bag(tmp_path / 'in', ODOMETRY, stamps, *screw(seconds_of(stamps)), extra=[
        ('/camera', POINT_STAMPED, [(T0, good), (T0 + 1, b'\x00\x01\x00')], [])])
    status, out, _ = run_tool(capsys, source, tmp_path / 'out', '--topic', '/stream',
                              '--at-stamps', '/camera')
    assert status == 0 and 'written: 1' in out
    assert (f'warning: /camera message 1: skipped, {POINT_STAMPED}: 3 bytes is shorter than the '
            '17 bytes') in out
    poses = stream_decoders.pose_stamped_batch_to_numpy(written(tmp_path / 'out')[2])
    assert poses.stamps_ns.tolist() == [T0 + 7]


@pytest.mark.parametrize('msgtype', [POSE_STAMPED, TRANSFORM_STAMPED])
def test_an_empty_stream_writes_nothing(tmp_path, capsys, msgtype):
    source = bags.write_bag(tmp_path / 'in', [('/stream', msgtype, [], [])])
    status, out, err = run_tool(capsys, source, tmp_path / 'out', '--topic', '/stream')
    assert status == 2
    assert 'stream: 0 keyframes in 0 motions' in out
    assert err.startswith('ERROR: no output message could be written')
    assert os.listdir(tmp_path) == ['in']


def test_the_stop_of_sample_pose_stamped_is_held_without_overshoot(tmp_path, capsys):
    """The 1 s stop (5 .. 6 s, 21 identical poses) is a pause: constant, zero twist."""
    source = Path(__file__).resolve().parents[2] / 'bags' / 'sample_pose_stamped'
    status, out, _ = run_tool(capsys, source, tmp_path / 'out', '--topic', '/pose', '--rate', 100,
                              '--output-type', 'odometry')
    assert status == 0 and 'skipped: 0' in out
    odometry = stream_decoders.odometry_batch_to_numpy(written(tmp_path / 'out')[2])
    seconds = (odometry.stamps_ns - sample_bags.STREAM_START_NS) / NS_PER_S
    start, duration = sample_bags.PAUSE
    stop = (seconds >= start) & (seconds <= start + duration)
    assert np.count_nonzero(stop) == 101
    held = sample_bags.stop_and_go_circle(np.array([round(start * NS_PER_S)]))
    np.testing.assert_allclose(odometry.positions[stop], np.repeat(held.positions, 101, 0),
                               rtol=0, atol=1e-12)
    _quat_close(odometry.quat_xyzw[stop], np.repeat(held.quat_xyzw, 101, 0), 1e-12)
    np.testing.assert_allclose(odometry.linear[stop], 0.0, rtol=0, atol=1e-12)
    np.testing.assert_allclose(odometry.angular[stop], 0.0, rtol=0, atol=1e-12)
    # No overshoot: around the stop the robot never backs up along the circle nor turns back.
    near = (seconds > start - 1.0) & (seconds < start + duration + 1.0)
    angle = np.unwrap(np.arctan2(odometry.positions[near, 1], odometry.positions[near, 0]))
    yaw = np.unwrap(Rotation.from_quat(odometry.quat_xyzw[near]).as_euler('xyz')[:, 2])
    assert np.diff(angle).min() >= -1e-12 and np.diff(yaw).min() >= -1e-12


def test_the_summary_counts_degenerate_and_pause_segments_apart(tmp_path):
    """A planar stop-and-go circle falls back on degenerate data and at its pause, as expected."""
    source = Path(__file__).resolve().parents[2] / 'bags' / 'sample_pose_stamped'
    summary = process_bag(source, tmp_path / 'out', BagOptions.of(topic='/pose', rate=100.0))
    assert (summary.stream.motions, summary.stream.gaps, summary.stream.duplicates) == (2, 1, 0)
    assert not summary.skipped
    # The same motions, split at the gap, fitted by the core alone: their segments' reasons.
    poses = stream_decoders.pose_stamped_batch_to_numpy(written(source, '/pose')[2])
    cut = np.flatnonzero(np.diff(poses.stamps_ns) > 0.5 * NS_PER_S) + 1
    reasons = np.concatenate([
        interpolate_motion(poses.positions[a:b], poses.quat_xyzw[a:b],
                           times=seconds_after(poses.stamps_ns[0], poses.stamps_ns[a:b])
                           ).segments.fallback_reason
        for a, b in zip([0, *cut], [*cut, len(poses.stamps_ns)])])
    assert summary.degenerate_segments == np.count_nonzero(reasons == 'degenerate') > 0
    assert summary.pause_segments == np.count_nonzero(reasons == 'pause') > 0
    others = reasons[(reasons != '') & (reasons != 'degenerate') & (reasons != 'pause')]
    assert summary.fallback_segments == len(others)
    assert summary.fallback_reasons == tuple(
        (reason, int(np.count_nonzero(others == reason))) for reason in sorted(set(others)))
    assert (f'fallback segments: {len(others)}; degenerate: {summary.degenerate_segments}; '
            f'pause: {summary.pause_segments}, motions with either: '
            f'{summary.adjusted_messages}') in bag_tool.format_summary(summary)


def test_the_summary_lists_the_other_fallbacks_by_reason(tmp_path):
    summary = replace(_screw_summary(tmp_path), fallback_segments=3,
                      fallback_reasons=(('shape', 1), ('time_law', 2)), degenerate_segments=300,
                      pause_segments=4)
    assert ('fallback segments: 3 (shape 1, time_law 2); degenerate: 300; pause: 4, motions '
            'with either: ') in bag_tool.format_summary(summary)


def _screw_summary(tmp_path):
    return process_bag(_screw_bag(tmp_path / 'in')[0], tmp_path / 'out',
                       BagOptions.of(topic='/stream'))


@pytest.mark.parametrize('storage', ['sqlite3', 'mcap'])
def test_copies_merge_with_the_output_chunks_as_heapq_merge(tmp_path, monkeypatch, storage):
    """Copies inside a chunk, at a chunk's ends and at an output stamp: the output's first."""
    monkeypatch.setattr(bag_tool_streams, 'CHUNK_SAMPLES', 4)
    stamps = stamp_grid(5)
    # Output stamps every 20 ms from 16.5 ms to 196.5 ms after T0: chunks of 4 end at 76.5,
    # 156.5 and 196.5 ms.
    notes = [(int(T0 + ms * 1_000_000), bags.string(str(ms)))
             for ms in (-1, 10, 40, 76.543211, 77, 140, 156.543211, 160, 300)]
    source = stream_bag(tmp_path / 'in', ODOMETRY, stamps, *screw(seconds_of(stamps)),
                        extra=[('/notes', STRING, notes, [])], storage=storage)
    summary = process_bag(source, tmp_path / 'out', BagOptions.of(
        topic='/stream', rate=50.0, copy_other_topics=True, storage=storage))
    assert (summary.written, summary.copied) == (10, len(notes))
    with Reader(tmp_path / 'out') as reader:
        written = [(c.topic, t) for c, t, _ in reader.messages()]
    output = [(t, '/trajectory') for topic, t in written if topic == '/trajectory']
    expected = heapq.merge(output, [(t, '/notes') for t, _ in notes], key=lambda item: item[0])
    assert written == [(topic, t) for t, topic in expected]
