# Copyright 2026 ratmotion_ros developers
#
# Licensed under the Apache License, Version 2.0 (the "License").

"""Live streams: messages in arrival order, samples on the grid or at stamps asked for."""

from message_types import ODOMETRY
from message_types import POSE_STAMPED
from message_types import TF_MESSAGE
from msg_adapters import stream_decoders
from msg_adapters import stream_encoders
from msg_adapters.rosbags_msgs import TYPESTORE
from msg_adapters.stamps import NS_PER_S
import numpy as np
import pytest
from ratmotion_ros.streams.errors import StreamInputError
from ratmotion_ros.streams.live import grid_stamps
from ratmotion_ros.streams.live import LiveOptions
from ratmotion_ros.streams.live import LiveStream
from ratmotion_ros.streams.plans import interval_steps
from ratmotion_ros.streams.tf_tree import compose
from ratmotion_ros.streams.tf_tree import Transforms
from stream_bags import screw
from stream_bags import serialize
from stream_bags import transform_msg

T0 = 1_700_000_000 * NS_PER_S + 123_456_789
STEP = 5_000_000
PERIOD = 1_000_000


def _poses(count, start=T0, step=STEP):
    stamps = start + step * np.arange(count, dtype=np.int64)
    positions, quat = screw((stamps - T0) / NS_PER_S)
    return stamps, positions, quat


def _run(live, messages, receive, cuts=()):
    """Push in batches split at ``cuts``, then close; every step's LiveSamples."""
    bounds = [0] + sorted(cuts) + [len(messages)]
    steps = [live.push(messages[lo:hi], receive[lo:hi]) for lo, hi in zip(bounds[:-1],
                                                                          bounds[1:])]
    return steps + [live.close()]


def _joined(steps, field='grid'):
    parts = [getattr(step, field) for step in steps if getattr(step, field) is not None]
    return (np.concatenate([p.stamps_ns for p in parts]),
            np.concatenate([p.positions for p in parts]),
            np.concatenate([p.quat_xyzw for p in parts]))


def _options(**changes):
    options = {'msgtype': POSE_STAMPED, 'period_ns': PERIOD, 'max_gap_ns': NS_PER_S // 2}
    options.update(changes)
    return LiveOptions(**options)


def test_the_grid_is_the_multiples_of_the_period_in_intervals():
    starts, stops = np.array([5, 30]), np.array([21, 31])
    assert grid_stamps(starts, stops, 10).tolist() == [10, 20, 30]
    assert grid_stamps(np.array([11]), np.array([19]), 10).tolist() == []


def test_a_stream_is_sampled_on_the_grid_the_same_for_any_batches():
    stamps, positions, quat = _poses(200)
    messages = stream_encoders.numpy_to_pose_stamped_batch(stamps, positions, quat, 'map')
    one = _joined(_run(LiveStream(_options()), messages, stamps, range(1, 200)))
    few = _joined(_run(LiveStream(_options()), messages, stamps, [3, 150]))
    for a, b in zip(one, few):
        np.testing.assert_array_equal(a, b)
    np.testing.assert_array_equal(one[0], np.arange(-(-stamps[0] // PERIOD),
                                                    stamps[-1] // PERIOD + 1) * PERIOD)
    expected, _ = screw((one[0] - T0) / NS_PER_S)
    np.testing.assert_allclose(one[1], expected, rtol=0, atol=1e-6)


def test_bad_poses_and_stamps_going_backwards_cost_those_poses():
    stamps, positions, quat = _poses(100)
    positions[30] = np.nan
    quat[40] = 0.0
    stamps[50] = stamps[20]
    messages = stream_encoders.numpy_to_pose_stamped_batch(stamps, positions, quat, 'map')
    messages[60] = messages[60][:10]
    live = LiveStream(_options(), keep_skipped=True)
    grid = _joined(_run(live, messages, stamps, [35, 70]))
    assert dict(live.dropped) == {'not finite': 1, 'zero quaternion': 1, 'malformed': 1}
    assert [row.index for row in live.skipped] == [30, 40, 60]
    [source] = live.sources
    assert source.timeline.counts.backwards == 1 and source.fit.counts.motions == 1
    # One motion throughout: no gap where the poses went.
    assert len(grid[0]) == stamps[-1] // PERIOD - (-(-stamps[0] // PERIOD)) + 1
    assert live.frames.frame_id == 'map' and live.frames.child_frame_id == 'base_link'


def test_rows_of_another_frame_are_left_out_and_counted():
    stamps, positions, quat = _poses(30)
    messages = (stream_encoders.numpy_to_pose_stamped_batch(stamps[:20], positions[:20],
                                                            quat[:20], 'map')
                + stream_encoders.numpy_to_pose_stamped_batch(stamps[20:], positions[20:],
                                                              quat[20:], 'odom'))
    live = LiveStream(_options(child_frame='robot'))
    _run(live, messages, stamps, [5])
    assert dict(live.dropped) == {'other frames': 10}
    assert live.frames.child_frame_id == 'robot'


def test_receive_stamps_replace_the_header_stamps():
    stamps, positions, quat = _poses(40)
    messages = stream_encoders.numpy_to_pose_stamped_batch(stamps, positions, quat, 'map')
    receive = stamps + 7 * PERIOD
    grid = _joined(_run(LiveStream(_options(stamps='receive')), messages, receive))
    assert grid[0][0] == -(-receive[0] // PERIOD) * PERIOD


def test_the_keyframe_plan_divides_every_interval():
    stamps, positions, quat = _poses(30)
    messages = stream_encoders.numpy_to_pose_stamped_batch(stamps, positions, quat, 'map')
    steps = _run(LiveStream(_options(period_ns=None, samples_per_segment=3)), messages, stamps,
                 range(1, 30))
    np.testing.assert_array_equal(_joined(steps)[0], interval_steps(stamps, 3, True))


def test_stamps_asked_for_are_served_once_decided_and_counted_otherwise():
    stamps, positions, quat = _poses(100)
    stamps[60:] += NS_PER_S
    messages = stream_encoders.numpy_to_pose_stamped_batch(stamps, positions, quat, 'map')
    live = LiveStream(_options(period_ns=None, history_segments=20), max_pending=4)
    inside = stamps[[10, 40]] + 1
    in_gap = stamps[59] + NS_PER_S // 2
    before = [T0 - 1]
    first = live.request(np.concatenate([inside, [in_gap], before]))
    assert first.requested is None
    steps = [live.push(messages[:80], stamps[:80])]
    # Asked for now, the stamps of the first motion's start have left the history.
    steps.append(live.request(np.array([stamps[1] + 1, stamps[70] + 1])))
    # Past the room for stamps waiting: one is counted, not held.
    live.request(stamps[[90, 91, 92, 93]] + 1)
    steps += [live.push(messages[80:], stamps[80:]), live.close()]
    served = _joined(steps, 'requested')[0]
    np.testing.assert_array_equal(served, np.sort(np.concatenate(
        [inside, stamps[[70, 90, 91, 92]] + 1])))
    requests = live.requests
    assert (requests.requested, requests.served, requests.uncovered, requests.late,
            requests.overflow) == (10, 6, 2, 1, 1)


def _tf_messages(stamps):
    """Return TFMessages of a chain map -> odom -> base (moving), and a /tf_static leaf."""
    a_positions, a_quat = screw((stamps - T0) / NS_PER_S)
    b_positions, b_quat = screw(0.5 * (stamps - T0) / NS_PER_S)
    messages = [serialize(TYPESTORE.types[TF_MESSAGE](transforms=[
        transform_msg(s, 'map', 'odom', p, q), transform_msg(s, 'odom', 'base', p2, q2)]),
        TF_MESSAGE) for s, p, q, p2, q2 in zip(stamps, a_positions, a_quat, b_positions,
                                               b_quat)]
    static = stream_decoders.tf_message_batch_to_numpy([serialize(
        TYPESTORE.types[TF_MESSAGE](transforms=[transform_msg(
            T0, 'base', 'camera', [0.1, 0.0, 0.2], [0.0, 0.0, 0.38268343, 0.92387953])]),
        TF_MESSAGE)])
    return messages, static


def _edge(messages, stamps, parent, child):
    live = LiveStream(_options(msgtype=TF_MESSAGE, frames=(parent, child), kinematics=True))
    return _run(live, messages, stamps)


def test_a_tf_chain_is_its_edges_composed_where_all_of_them_cover_the_stamps():
    stamps = T0 + STEP * np.arange(80, dtype=np.int64)
    messages, static = _tf_messages(stamps)
    live = LiveStream(_options(msgtype=TF_MESSAGE, frames=('map', 'camera'), kinematics=True))
    # Until the static leaf is known, no chain reaches the camera.
    live.push(messages[:10], stamps[:10])
    assert live.chain is None and "frame 'camera' is in no transform" in live.waiting
    live.add_static(static)
    steps = [live.push(messages[10:], stamps[10:]), live.close()]
    chain_stamps, positions, quat = _joined(steps)
    assert live.chain is not None and live.waiting == ''
    assert [e.child for e in live.chain.dynamic_edges] == ['odom', 'base']
    # Edge by edge, as streams of their own, composed at the same stamps.
    edges = [_joined(_edge(messages[10:], stamps[10:], parent, child))
             for parent, child in (('map', 'odom'), ('odom', 'base'))]
    common = np.intersect1d(edges[0][0], edges[1][0])
    np.testing.assert_array_equal(chain_stamps, common)
    parts = [Transforms(e[1][np.isin(e[0], common)], e[2][np.isin(e[0], common)])
             for e in edges]
    composed = compose(live.chain, parts)
    np.testing.assert_allclose(positions, composed.translations, rtol=0, atol=1e-9)
    np.testing.assert_allclose(np.abs(np.sum(quat * composed.quat_xyzw, axis=1)), 1.0, rtol=0,
                               atol=1e-12)
    assert steps[0].grid.kinematics is not None and live.chain_motions == 1


def test_a_tf_stream_names_its_frames():
    with pytest.raises(StreamInputError, match='a tf2_msgs/msg/TFMessage topic holds many'):
        LiveStream(_options(msgtype=TF_MESSAGE))


def test_ending_the_motions_serves_what_they_held_and_the_stream_goes_on():
    stamps, positions, quat = _poses(60)
    messages = stream_encoders.numpy_to_pose_stamped_batch(stamps, positions, quat, 'map')
    live = LiveStream(_options())
    held = live.push(messages[:30], stamps[:30])
    assert held.grid.stamps_ns[-1] < stamps[29] - 10 * STEP
    tail = live.end_motions()
    assert tail.grid.stamps_ns[-1] == stamps[29] // PERIOD * PERIOD
    # The same stamp again goes backwards; the next ones start a new motion.
    live.push(messages[29:], stamps[29:])
    live.close()
    [source] = live.sources
    assert source.timeline.counts.backwards == 1 and source.fit.counts.motions == 2


def test_odometry_samples_carry_velocities_when_asked():
    stamps, positions, quat = _poses(50)
    messages = stream_encoders.numpy_to_odometry_batch(stamps, positions, quat,
                                                       np.zeros((50, 3)), np.zeros((50, 3)),
                                                       'odom', 'base')
    steps = _run(LiveStream(_options(msgtype=ODOMETRY, kinematics=True)), messages, stamps)
    grids = [s.grid for s in steps if s.grid is not None]
    assert all(g.kinematics is not None for g in grids)
    assert steps[0].grid_motions.dtype == np.int64
