# Copyright 2026 ratmotion_ros developers
#
# Licensed under the Apache License, Version 2.0 (the "License").

"""``ratmotion_bag`` on TF chains: edges of /tf and /tf_static interpolated, then composed."""

import os
from pathlib import Path

import bag_tool_bags as bags
from message_types import MULTI_DOF
from message_types import POINT_STAMPED
from message_types import TF_MESSAGE
from msg_adapters import stream_decoders
from msg_adapters import stream_encoders
from msg_adapters.rosbags_msgs import TYPESTORE
from msg_adapters.stamps import NS_PER_S
import numpy as np
import pytest
from ratmotion_ros.bag_tool import cli as bag_tool
from ratmotion_ros.core.maths.quaternion import quat_product
from ratmotion_ros.streams.tf_chain import chain_times
from ratmotion_ros.streams.timeline import timeline as stream_timeline
from ratmotion_ros.tools import sample_bags
from scipy.spatial.transform import Rotation

SAMPLE_TF = Path(__file__).resolve().parents[2] / 'bags' / 'sample_tf'
START = sample_bags.STREAM_START_NS
# The edges' derivatives at their ends are one-sided estimates: compare inside.
MARGIN_S = 0.3


def _run(capsys, *argv):
    status = bag_tool.main([str(arg) for arg in argv])
    out, err = capsys.readouterr()
    return status, out, err


def _written(path, topic='/trajectory'):
    return [data for _, data in bags.read_bag(path)[topic][1]]


def _matrices(positions, quat_xyzw):
    matrices = np.tile(np.eye(4), (len(positions), 1, 1))
    matrices[:, :3, :3] = Rotation.from_quat(quat_xyzw).as_matrix()
    matrices[:, :3, 3] = positions
    return matrices


def _sample_tf_matrices(seconds):
    """Return sample_tf's map -> odom, odom -> base_link, base_link -> camera: 4x4, analytic."""
    drift = sample_bags.screw(seconds, sample_bags.DRIFT_TWIST, sample_bags.DRIFT_START)
    driving = sample_bags.circle(seconds)
    camera = _matrices(np.array([sample_bags.CAMERA_TRANSLATION]),
                       np.array([sample_bags.CAMERA_QUAT_XYZW]))
    return (_matrices(drift.positions, drift.quat_xyzw),
            _matrices(driving.positions, driving.quat_xyzw), camera)


def _expected(parent, child, seconds):
    map_odom, odom_base, base_camera = _sample_tf_matrices(seconds)
    forward = {('map', 'base_link'): map_odom @ odom_base,
               ('map', 'camera'): map_odom @ odom_base @ base_camera,
               ('odom', 'camera'): odom_base @ base_camera}
    if (parent, child) in forward:
        return forward[parent, child]
    return np.linalg.inv(forward[child, parent])


@pytest.mark.parametrize('parent, child', [('map', 'base_link'), ('map', 'camera'),
                                           ('camera', 'map'), ('base_link', 'map')])
def test_sample_tf_chains_equal_the_composed_analytic_motions(tmp_path, capsys, parent, child):
    status, out, _ = _run(capsys, SAMPLE_TF, tmp_path / 'out', '--topic', '/tf', '--frames',
                          parent, child, '--rate', '20', '--output-type', 'tf',
                          '--output-topic', '/tf')
    assert status == 0, out
    transforms = stream_decoders.tf_message_batch_to_numpy(_written(tmp_path / 'out', '/tf'))
    assert set(zip(transforms.frame_ids, transforms.child_frame_ids)) == {(parent, child)}
    # Both edges span 0 .. 6 s: the 20 Hz grid from the first stamp, ends included.
    np.testing.assert_array_equal(transforms.stamps_ns, START + 50_000_000 * np.arange(121))
    seconds = (transforms.stamps_ns - START) / NS_PER_S
    got = _matrices(transforms.translations, transforms.quat_xyzw)
    np.testing.assert_allclose(got, _expected(parent, child, seconds), rtol=0, atol=2e-6)
    assert f"frames '{parent}' -> '{child}'" in out
    assert 'stream: 362 keyframes in 1 motions' in out


def _body_twist(seconds):
    """Return the analytic twist of base_link in map, in base_link: a product's body twist."""
    driving = sample_bags.circle(seconds)
    r_c = Rotation.from_quat(driving.quat_xyzw)
    v_d, w_d = (np.asarray(part) for part in sample_bags.DRIFT_TWIST)
    # V(D C) = Ad(C^-1) V(D) + V(C), body twists (v, w).
    angular = r_c.inv().apply(np.tile(w_d, (len(seconds), 1))) + driving.angular
    linear = r_c.inv().apply(v_d + np.cross(w_d, driving.positions)) + driving.linear
    return linear, angular


def test_odometry_of_a_chain_has_the_twist_of_the_composed_motion(tmp_path, capsys):
    status, out, _ = _run(capsys, SAMPLE_TF, tmp_path / 'out', '--topic', '/tf', '--frames',
                          'map', 'base_link', '--rate', '50', '--output-type', 'odometry')
    assert status == 0, out
    odometry = stream_decoders.odometry_batch_to_numpy(_written(tmp_path / 'out'))
    assert (odometry.frame_ids[0], odometry.child_frame_ids[0]) == ('map', 'base_link')
    seconds = (odometry.stamps_ns - START) / NS_PER_S
    inside = (seconds > MARGIN_S) & (seconds < 6.0 - MARGIN_S)
    linear, angular = _body_twist(seconds[inside])
    np.testing.assert_allclose(odometry.linear[inside], linear, rtol=0, atol=1e-4)
    np.testing.assert_allclose(odometry.angular[inside], angular, rtol=0, atol=1e-4)


def _vectors(points, field, part):
    return np.array([[getattr(getattr(getattr(p, field)[0], part), axis) for axis in 'xyz']
                     for p in points])


def test_multi_dof_of_an_inverted_chain_has_the_derivatives_of_its_poses(tmp_path, capsys):
    status, out, _ = _run(capsys, SAMPLE_TF, tmp_path / 'out', '--topic', '/tf', '--frames',
                          'camera', 'map', '--rate', '100', '--output-type', 'multi_dof')
    assert status == 0, out
    [data] = _written(tmp_path / 'out')
    message = TYPESTORE.deserialize_cdr(data, MULTI_DOF)
    assert message.joint_names == ['map'] and message.header.frame_id == 'camera'
    points = message.points
    assert len(points) == 601
    positions = _vectors(points, 'transforms', 'translation')
    quat_xyzw = np.array([[getattr(p.transforms[0].rotation, axis) for axis in 'xyzw']
                          for p in points])
    seconds = np.arange(601) / 100.0
    np.testing.assert_allclose(_matrices(positions, quat_xyzw),
                               _expected('camera', 'map', seconds), rtol=0, atol=2e-6)
    # Central differences of the written poses at 100 Hz against the written rates, inside.
    h = 0.01
    inside = slice(30, -30)
    velocity = (positions[2:] - positions[:-2]) / (2 * h)
    acceleration = (positions[2:] - 2 * positions[1:-1] + positions[:-2]) / h ** 2
    dq = (quat_xyzw[2:] - quat_xyzw[:-2]) / (2 * h)
    omega = 2.0 * quat_product(dq, quat_xyzw[1:-1] * [-1.0, -1.0, -1.0, 1.0])[:, :3]
    for field, part, want, atol in (('velocities', 'linear', velocity, 1e-4),
                                    ('velocities', 'angular', omega, 1e-4),
                                    ('accelerations', 'linear', acceleration, 1e-3)):
        np.testing.assert_allclose(_vectors(points, field, part)[1:-1][inside], want[inside],
                                   rtol=0, atol=atol)
    assert np.abs(acceleration).max() > 0.1


def test_the_default_stamps_are_those_of_the_fastest_edge_subdivided(tmp_path, capsys):
    status, out, _ = _run(capsys, SAMPLE_TF, tmp_path / 'out', '--topic', '/tf', '--frames',
                          'map', 'camera', '--samples-per-segment', '2')
    assert status == 0, out
    poses = stream_decoders.pose_stamped_batch_to_numpy(_written(tmp_path / 'out'))
    # odom -> base_link at 50 Hz: 301 stamps, every interval halved.
    np.testing.assert_array_equal(poses.stamps_ns, START + 10_000_000 * np.arange(601))
    assert set(poses.frame_ids) == {'map'}


def _screw(seconds, twist, start):
    motion = sample_bags.screw(seconds, twist, start)
    return motion.positions, motion.quat_xyzw


A_B = (((0.3, 0.1, 0.0), (0.0, 0.2, 0.4)), (1.0, 0.0, 0.5))
B_C = (((0.5, 0.0, 0.1), (0.3, -0.1, 0.7)), (0.0, 0.4, 0.0))
C_D = ((0.1, 0.2, 0.3), tuple(Rotation.from_euler('y', 20, degrees=True).as_quat()))


def _offsets(rate, duration, gap=None):
    return sample_bags.stream_offsets_ns(rate, duration, gap)


def _chain_bag(path, camera_ns, static=None, extra_tf=()):
    """
    Write a bag of a chain a -> b -> c -> d and a camera topic.

    /tf: a -> b at 10 Hz over 0 .. 3 s with no message in 1.0 .. 1.8 s, b -> c at 30 Hz over
    0.5 .. 3.5 s; /tf_static: c -> d; /camera: PointStamped at ``camera_ns``.
    """
    ab = _offsets(10, 3.0, (1.0, 1.8))
    bc = _offsets(30, 3.0) + 500_000_000
    messages = stream_encoders.numpy_to_tf_message_batch(START + ab, *_screw(ab / NS_PER_S, *A_B),
                                                         'a', 'b')
    messages += stream_encoders.numpy_to_tf_message_batch(START + bc, *_screw(bc / NS_PER_S, *B_C),
                                                          'b', 'c')
    stamps = np.concatenate([ab, bc]) + START
    tf = list(zip(stamps.tolist(), messages)) + list(extra_tf)
    static = static if static is not None else stream_encoders.numpy_to_tf_message_batch(
        [START], [C_D[0]], [C_D[1]], 'c', 'd')
    points = [bytes(TYPESTORE.serialize_cdr(TYPESTORE.types[POINT_STAMPED](
        header=TYPESTORE.types['std_msgs/msg/Header'](
            stamp=TYPESTORE.types['builtin_interfaces/msg/Time'](*divmod(int(s), NS_PER_S)),
            frame_id='cam'),
        point=TYPESTORE.types['geometry_msgs/msg/Point'](0, 0, 0)), POINT_STAMPED))
        for s in camera_ns]
    return bags.write_bag(path, [('/tf', TF_MESSAGE, tf, []),
                                 ('/tf_static', TF_MESSAGE, [(START, data) for data in static],
                                  []),
                                 ('/camera', POINT_STAMPED, list(zip(
                                     np.asarray(camera_ns).tolist(), points)), [])])


def _chain_matrices(seconds):
    c_d = _matrices(np.array([C_D[0]]), np.array([C_D[1]]))
    return (_matrices(*_screw(seconds, *A_B)) @ _matrices(*_screw(seconds, *B_C))
            @ c_d)


def test_a_chain_of_two_edges_at_different_rates_skips_the_stamps_of_a_gap(tmp_path, capsys):
    # a -> b has motions 0 .. 1.0 s and 1.8 .. 3.0 s; b -> c spans 0.5 .. 3.5 s: the chain
    # has motions 0.5 .. 1.0 s and 1.8 .. 3.0 s.
    camera = START + np.arange(0, 4_000_000_000, 40_000_000)
    source = _chain_bag(tmp_path / 'in', camera)
    status, out, _ = _run(capsys, source, tmp_path / 'out', '--topic', '/tf', '--frames', 'a',
                          'd', '--at-stamps', '/camera', '--output-type', 'tf',
                          '--output-topic', '/tf')
    assert status == 0, out
    transforms = stream_decoders.tf_message_batch_to_numpy(_written(tmp_path / 'out', '/tf'))
    seconds = (camera - START) / NS_PER_S
    inside = ((seconds >= 0.5) & (seconds <= 1.0)) | ((seconds >= 1.8) & (seconds <= 3.0))
    np.testing.assert_array_equal(transforms.stamps_ns, camera[inside])
    assert (f'requested stamps: {len(camera)}, skipped (outside the motions or in a gap): '
            f'{np.count_nonzero(~inside)}') in out
    assert 'stream: 115 keyframes in 2 motions, 1 gaps' in out
    assert "chain edge 'a' -> 'b': 24 keyframes in 2 motions, 1 gaps" in out
    assert "chain edge 'b' -> 'c': 91 keyframes in 1 motions, 0 gaps" in out
    assert "chain edge 'c' -> 'd': static" in out
    np.testing.assert_allclose(_matrices(transforms.translations, transforms.quat_xyzw),
                               _chain_matrices(seconds[inside]), rtol=0, atol=1e-5)


@pytest.mark.parametrize('frames, message', [
    (('a', 'zz'), "frame 'zz' is in no transform; the frames are: 'a', 'b', 'c', 'd', 'x', "
                  "'y'"),
    (('c', 'd'), "the chain 'c' -> 'd' holds static transforms only: a constant transform, "
                 'no motion'),
    (('a', 'y'), "no chain joins 'a' and 'y': they are in separate trees, 'a' and 'x' -> "
                 "'y'"),
])
def test_a_frame_pair_without_a_chain_is_an_error(tmp_path, capsys, frames, message):
    extra = stream_encoders.numpy_to_tf_message_batch([START, START + NS_PER_S], np.zeros((2, 3)),
                                                      [[0, 0, 0, 1]] * 2, 'x', 'y')
    extra_tf = zip([START, START + NS_PER_S], extra)
    source = _chain_bag(tmp_path / 'in', [START], extra_tf=extra_tf)
    status, out, err = _run(capsys, source, tmp_path / 'out', '--topic', '/tf', '--frames',
                            *frames)
    assert (status, out, err) == (1, '', f'ERROR: topic /tf: {message}\n')
    assert os.listdir(tmp_path) == ['in']


def test_a_static_transform_that_is_not_finite_is_an_error(tmp_path, capsys):
    static = stream_encoders.numpy_to_tf_message_batch([START], [[np.nan, 0.0, 0.0]], [C_D[1]],
                                                       'c', 'd')
    source = _chain_bag(tmp_path / 'in', [START], static=static)
    status, out, err = _run(capsys, source, tmp_path / 'out', '--topic', '/tf', '--frames',
                            'a', 'd')
    assert (status, out) == (1, '')
    assert err.startswith("ERROR: topic /tf: static transform 'c' -> 'd' (message 0) must have "
                          'finite values and a nonzero rotation, got translation [nan, ')


def test_a_malformed_static_message_is_skipped_with_a_warning(tmp_path, capsys):
    static = stream_encoders.numpy_to_tf_message_batch([START], [C_D[0]], [C_D[1]], 'c', 'd')
    source = _chain_bag(tmp_path / 'in', [START], static=[b'\x00\x01\x00\x00\x07'] + static)
    status, out, _ = _run(capsys, source, tmp_path / 'out', '--topic', '/tf', '--frames', 'a',
                          'd')
    assert status == 0
    assert 'warning: /tf_static message 1: skipped, tf2_msgs/msg/TFMessage: truncated at' in out
    assert "chain edge 'c' -> 'd': static" in out


def test_an_edge_motion_the_core_rejects_skips_its_chain_motions(tmp_path, capsys):
    # Transforms a few ns after the start of a -> b's second motion (1.8 s): the conflicts
    # of 30..71 ns leave 0 and 4 ns, too close among the neighbours left.
    offsets = np.array([4, 30, 33, 58, 71, 4670995, 8588206, 13831342])
    stamps = START + 1_800_000_000 + offsets
    burst = stream_encoders.numpy_to_tf_message_batch(
        stamps, np.arange(len(offsets))[:, None] * [1.0, 0.0, 0.0],
        np.tile([0.0, 0.0, 0.0, 1.0], (len(offsets), 1)), 'a', 'b')
    source = _chain_bag(tmp_path / 'in', [START], extra_tf=list(zip(stamps.tolist(), burst)))
    status, out, _ = _run(capsys, source, tmp_path / 'out', '--topic', '/tf', '--frames', 'a',
                          'd', '--rate', '10')
    assert status == 0, out
    # Chain motion 0 (0.5 .. 1.0 s) is served; motion 1 (1.8 .. 3.0 s) is a -> b's second.
    assert (f'skipped motion 1 (38 keyframes, t = {START + 1_800_000_000} .. '
            f"{START + 3_000_000_000} ns): edge 'a' -> 'b': consecutive times must be at "
            'least') in out
    assert 'written: 6,' in out


def test_a_bad_edge_pose_costs_that_pose(tmp_path, capsys):
    huge = stream_encoders.numpy_to_tf_message_batch([START + 2_550_000_000], [[1e300, 0.0, 0.0]],
                                                     [[0, 0, 0, 1]], 'a', 'b')
    source = _chain_bag(tmp_path / 'in', [START],
                        extra_tf=[(START + 2_550_000_000, huge[0])])
    status, out, _ = _run(capsys, source, tmp_path / 'out', '--topic', '/tf', '--frames', 'a',
                          'd', '--rate', '10')
    assert status == 0, out
    assert 'its position exceeds 1e+150 in absolute value' in out
    assert 'poses dropped: 1 (position too large 1)' in out
    # Both chain motions are served: 0.5 .. 1.0 s and 1.8 .. 3.0 s at 10 Hz.
    assert 'written: 19,' in out


def test_edges_whose_motions_do_not_overlap_write_nothing(tmp_path, capsys):
    ab, bc = _offsets(10, 1.0), _offsets(10, 1.0) + 2 * NS_PER_S
    messages = stream_encoders.numpy_to_tf_message_batch(START + ab, *_screw(ab / NS_PER_S, *A_B),
                                                         'a', 'b')
    messages += stream_encoders.numpy_to_tf_message_batch(START + bc, *_screw(bc / NS_PER_S, *B_C),
                                                          'b', 'c')
    stamps = (START + np.concatenate([ab, bc])).tolist()
    source = bags.write_bag(tmp_path / 'in', [('/tf', TF_MESSAGE, list(zip(stamps, messages)),
                                               [])])
    status, out, err = _run(capsys, source, tmp_path / 'out', '--topic', '/tf', '--frames', 'a',
                            'c')
    assert status == bag_tool.EXIT_NOTHING_WRITTEN
    assert 'stream: 22 keyframes in 0 motions' in out and err.startswith('ERROR: ')
    assert os.listdir(tmp_path) == ['in']


def test_receive_stamps_of_a_chain_are_its_messages_receive_times(tmp_path, capsys):
    status, out, _ = _run(capsys, SAMPLE_TF, tmp_path / 'out', '--topic', '/tf', '--frames',
                          'map', 'camera', '--rate', '20', '--stamps', 'receive')
    assert status == 0, out
    poses = stream_decoders.pose_stamped_batch_to_numpy(_written(tmp_path / 'out'))
    latency = sample_bags.LATENCY_NS
    grid = 50_000_000 * np.arange(-(-(START + latency) // 50_000_000),
                                  (START + latency + 6 * NS_PER_S) // 50_000_000 + 1)
    np.testing.assert_array_equal(poses.stamps_ns, grid)
    seconds = (poses.stamps_ns - START - latency) / NS_PER_S
    np.testing.assert_allclose(_matrices(poses.positions, poses.quat_xyzw),
                               _expected('map', 'camera', seconds), rtol=0, atol=2e-6)


def test_duplicates_and_conflicts_are_resolved_per_edge(tmp_path, capsys):
    duplicate = stream_encoders.numpy_to_tf_message_batch(
        [START + 500_000_000], *_screw(np.array([0.5]), *A_B), 'a', 'b')
    # A stamp of b -> c (30 Hz from 0.5 s), with another pose.
    conflict_ns = START + 500_000_000 + 15 * (NS_PER_S // 30)
    conflict = stream_encoders.numpy_to_tf_message_batch(
        [conflict_ns], np.zeros((1, 3)), [[0.0, 0.0, 0.0, 1.0]], 'b', 'c')
    source = _chain_bag(tmp_path / 'in', [START], extra_tf=[
        (START + 500_000_000, duplicate[0]), (conflict_ns, conflict[0])])
    status, out, _ = _run(capsys, source, tmp_path / 'out', '--topic', '/tf', '--frames', 'a',
                          'd')
    assert status == 0, out
    assert "chain edge 'a' -> 'b': 24 keyframes in 2 motions, 1 gaps, 0 single poses, " \
           '1 duplicates, 0 conflicting stamps' in out
    assert "chain edge 'b' -> 'c': 90 keyframes in 1 motions, 0 gaps, 0 single poses, " \
           '0 duplicates, 1 conflicting stamps' in out
    assert 'duplicates dropped: 1, conflicting stamps skipped: 1 (2 poses)' in out


def _timeline(stamps):
    stamps = np.asarray(stamps, dtype=np.int64)
    count = len(stamps)
    return stream_timeline(stamps, np.zeros((count, 3)), np.tile([0.0, 0.0, 0.0, 1.0],
                                                                 (count, 1)),
                           np.arange(count), max_gap_ns=10)


def test_chain_motions_are_the_intersections_of_the_edges_motions():
    # Edge 0: motions 0 .. 20 and 40 .. 60; edge 1: 10 .. 30 (every 2) and 45 .. 49, then a
    # single pose at 70.
    first = _timeline([0, 5, 10, 15, 20, 40, 45, 50, 55, 60])
    second = _timeline(list(range(10, 31, 2)) + [45, 47, 49, 70])
    times = chain_times([first, second])
    ends = [(times.stamps_ns[a], times.stamps_ns[b - 1])
            for a, b in zip(times.starts, times.stops)]
    assert ends == [(10, 20), (45, 49)]
    np.testing.assert_array_equal(times.members, [[0, 0], [1, 1]])
    # The stamps of the edge with most keyframes inside, and the ends.
    np.testing.assert_array_equal(times.stamps_ns, [10, 12, 14, 16, 18, 20, 45, 47, 49])
    assert times.anchor_ns == 10
    # An instant in common is no chain motion.
    assert len(chain_times([_timeline([0, 5]), _timeline([5, 9])]).starts) == 0
