# Copyright 2026 ratmotion_ros developers
#
# Licensed under the Apache License, Version 2.0 (the "License").

"""The bag tool's --lookahead: a stream resampled as it is read, as the node does it."""

from pathlib import Path

import bag_tool_bags as bags
from message_types import ODOMETRY
from message_types import PATH
from message_types import POINT_STAMPED
from message_types import POSE_ARRAY
from message_types import POSE_STAMPED
from message_types import STRING
from msg_adapters import cdr
from msg_adapters import stream_decoders
from msg_adapters.stamps import NS_PER_S
import numpy as np
import pytest
from ratmotion_ros.bag_tool import live_topics
from ratmotion_ros.bag_tool.errors import BagToolError
from ratmotion_ros.bag_tool.options import BagOptions
from ratmotion_ros.bag_tool.processing import process_bag
from ratmotion_ros.streams.live import LiveOptions
from ratmotion_ros.streams.live import LiveStream
from rosbags.rosbag2 import Reader
from stream_bags import header_msg
from stream_bags import rate_grid
from stream_bags import run_tool
from stream_bags import screw
from stream_bags import seconds_of
from stream_bags import serialize
from stream_bags import stamp_grid
from stream_bags import stream_bag
from stream_bags import stream_messages
from stream_bags import T0
from stream_bags import TYPES
from stream_bags import written

SAMPLE_TF = Path(__file__).resolve().parents[2] / 'bags' / 'sample_tf'


def _noisy_stream(count=200, seed=0):
    rng = np.random.default_rng(seed)
    stamps = stamp_grid(count, step=10_000_000) + rng.integers(0, 100_000, count)
    positions, quat = screw(seconds_of(stamps))
    return stamps, positions + rng.normal(0.0, 1e-3, positions.shape), quat


def test_the_tool_with_lookahead_writes_what_the_live_stream_makes(tmp_path, monkeypatch):
    stamps, positions, quat = _noisy_stream()
    source = stream_bag(tmp_path / 'in', POSE_STAMPED, stamps, positions, quat)
    monkeypatch.setattr(live_topics, 'LIVE_BATCH_MESSAGES', 7)
    summary = process_bag(source, tmp_path / 'out', BagOptions.of(
        topic='/stream', rate=500.0, lookahead=3))
    got = stream_decoders.pose_stamped_batch_to_numpy(written(tmp_path / 'out')[2])
    live = LiveStream(LiveOptions(POSE_STAMPED, lookahead=3, period_ns=2_000_000))
    messages = stream_messages(POSE_STAMPED, stamps, positions, quat)
    steps = [live.push(messages, stamps), live.close()]
    grid = [step.grid for step in steps if step.grid is not None]
    np.testing.assert_array_equal(got.stamps_ns, np.concatenate([g.stamps_ns for g in grid]))
    np.testing.assert_array_equal(got.positions, np.concatenate([g.positions for g in grid]))
    np.testing.assert_array_equal(got.stamps_ns, rate_grid(stamps[0], stamps[-1], 500.0))
    assert summary.stream.keyframes == 200 and summary.stream.motions == 1


def test_lookahead_converges_to_the_whole_motion_fit(tmp_path):
    stamps, positions, quat = _noisy_stream(seed=1)
    source = stream_bag(tmp_path / 'in', ODOMETRY, stamps, positions, quat)
    poses = {}
    for lookahead in (None, 2, 8):
        out = tmp_path / f'out{lookahead}'
        process_bag(source, out, BagOptions.of(topic='/stream', rate=100.0,
                                               lookahead=lookahead))
        poses[lookahead] = stream_decoders.pose_stamped_batch_to_numpy(written(out)[2])
    for lookahead, tolerance in ((2, 1e-3), (8, 1e-6)):
        np.testing.assert_array_equal(poses[lookahead].stamps_ns, poses[None].stamps_ns)
        error = np.abs(poses[lookahead].positions - poses[None].positions).max()
        assert error < tolerance, (lookahead, error)


def test_bad_poses_and_stamps_going_backwards_are_dropped_and_summarised(tmp_path, capsys):
    stamps, positions, quat = _noisy_stream(100, seed=2)
    receive = stamps.copy()
    positions[30] = np.nan
    stamps[60] = stamps[40]
    source = stream_bag(tmp_path / 'in', POSE_STAMPED, stamps, positions, quat,
                        receive=receive)
    status, out, _ = run_tool(capsys, source, tmp_path / 'out', '--topic', '/stream',
                              '--rate', 100, '--lookahead', 4)
    assert status == 0, out
    assert 'poses dropped: 2 (backwards 1, not finite 1)' in out
    assert 'skipped message 30 (t = ' in out
    assert 'stream: 98 keyframes in 1 motions, 0 gaps' in out


def test_one_message_per_motion_and_the_cap(tmp_path, capsys):
    stamps = np.concatenate([stamp_grid(11), stamp_grid(9, start=T0 + 2 * NS_PER_S)])
    source = stream_bag(tmp_path / 'in', ODOMETRY, stamps, *screw(seconds_of(stamps)))
    status, out, _ = run_tool(capsys, source, tmp_path / 'out', '--topic', '/stream',
                              '--output-type', 'path', '--rate', 40, '--lookahead', 4)
    assert status == 0 and 'written: 2' in out
    connection, receive, messages = written(tmp_path / 'out')
    paths = [cdr.path_to_numpy(data) for data in messages]
    assert connection.msgtype == PATH
    np.testing.assert_array_equal(paths[1].stamps_ns, rate_grid(stamps[11], stamps[-1], 40))
    assert receive == [int(p.stamps_ns[0]) for p in paths]
    # The first motion's Path of 20 poses is larger than the second's of 16.
    size = len(messages[1]) + 100
    status, out, _ = run_tool(capsys, source, tmp_path / 'capped', '--topic', '/stream',
                              '--output-type', 'path', '--rate', 40, '--lookahead', 4,
                              '--max-output-bytes', size)
    assert status == 0 and 'written: 1' in out
    assert (f'skipped motion 0 (11 keyframes, t = {T0} .. {stamps[10]} ns): its message of 20 '
            f'samples would take') in out
    assert f'bytes; the output cap is {size} bytes (max output bytes)' in out


def test_at_stamps_with_lookahead_serve_the_stamps_the_motions_cover(tmp_path, capsys):
    stamps = np.concatenate([stamp_grid(11), stamp_grid(11, start=T0 + 2 * NS_PER_S)])
    inside = [T0 + 1, T0 + 123_456_789, T0 + 2 * NS_PER_S + 33]
    outside = [T0 - 1, T0 + NS_PER_S, T0 + 2 * NS_PER_S + 500_000_001]
    camera = np.array(sorted(inside + outside))
    points = [serialize(TYPES[POINT_STAMPED](header=header_msg(s, 'cam'),
                                             point=TYPES['geometry_msgs/msg/Point'](0, 0, 0)),
                        POINT_STAMPED) for s in camera]
    source = stream_bag(tmp_path / 'in', ODOMETRY, stamps, *screw(seconds_of(stamps)), extra=[
        ('/camera', POINT_STAMPED, list(zip(camera.tolist(), points)), [])])
    status, out, _ = run_tool(capsys, source, tmp_path / 'out', '--topic', '/stream',
                              '--at-stamps', '/camera', '--output-type', 'odometry',
                              '--lookahead', 2)
    assert status == 0, out
    assert 'requested stamps: 6, skipped (outside the motions or in a gap): 3' in out
    odometry = stream_decoders.odometry_batch_to_numpy(written(tmp_path / 'out')[2])
    assert odometry.stamps_ns.tolist() == sorted(inside)


def test_copies_are_merged_in_time_and_progress_is_reported(tmp_path):
    stamps = stamp_grid(21)
    notes = [(int(T0 + ms * 1_000_000), bags.string(str(ms))) for ms in (-5, 100, 550, 2000)]
    source = stream_bag(tmp_path / 'in', ODOMETRY, stamps, *screw(seconds_of(stamps)),
                        extra=[('/notes', STRING, notes, [])])
    progress = []
    summary = process_bag(source, tmp_path / 'out', BagOptions.of(
        topic='/stream', rate=50.0, copy_other_topics=True, lookahead=4),
        progress=lambda done, total: progress.append((done, total)))
    assert summary.copied == 4 and summary.written == len(rate_grid(stamps[0], stamps[-1], 50))
    assert progress and progress[-1][1] == 25
    with Reader(tmp_path / 'out') as reader:
        order = [t for _, t, _ in reader.messages()]
    assert order == sorted(order)


def test_a_tf_chain_with_lookahead(tmp_path, capsys):
    status, out, _ = run_tool(capsys, SAMPLE_TF, tmp_path / 'out', '--topic', '/tf',
                              '--frames', 'map', 'camera', '--rate', 20, '--lookahead', 8)
    assert status == 0, out
    assert "chain edge 'map' -> 'odom'" in out
    offline = tmp_path / 'offline'
    run_tool(capsys, SAMPLE_TF, offline, '--topic', '/tf', '--frames', 'map', 'camera',
             '--rate', 20)
    live, whole = (stream_decoders.pose_stamped_batch_to_numpy(written(path)[2])
                   for path in (tmp_path / 'out', offline))
    np.testing.assert_array_equal(live.stamps_ns, whole.stamps_ns)
    assert np.abs(live.positions - whole.positions).max() < 1e-6


def test_a_chain_that_is_never_found_is_an_error(tmp_path, capsys):
    status, _, err = run_tool(capsys, SAMPLE_TF, tmp_path / 'out', '--topic', '/tf',
                              '--frames', 'map', 'nowhere', '--rate', 20, '--lookahead', 4)
    assert status == 1
    assert err.startswith("ERROR: topic /tf: frame 'nowhere' is in no transform")


@pytest.mark.parametrize('arguments, message', [
    (['--lookahead', '33'], 'lookahead must be an integer number of keyframes in [1, 32], '
                            'got 33'),
    (['--lookahead', '0'], 'argument --lookahead: expected an integer >= 1, got 0'),
    (['--frames', 'map', 'camera', '--lookahead', '4'],
     'lookahead on a tf2_msgs/msg/TFMessage topic needs --rate or --at-stamps'),
])
def test_lookahead_is_checked(tmp_path, capsys, arguments, message):
    status, _, err = run_tool(capsys, SAMPLE_TF, tmp_path / 'out', '--topic', '/tf', *arguments)
    assert status in (1, 2) and message in err


@pytest.mark.parametrize('value', [True, 1.5, '4'])
def test_lookahead_of_the_library_is_an_integer(tmp_path, value):
    with pytest.raises(BagToolError, match='lookahead must be an integer number of keyframes'):
        process_bag(SAMPLE_TF, tmp_path / 'out', BagOptions.of(topic='/tf', lookahead=value))


def test_lookahead_applies_to_stream_topics_only(tmp_path):
    source = bags.write_bag(tmp_path / 'in', [('/keyframes', POSE_ARRAY, [], [])])
    with pytest.raises(BagToolError, match='lookahead apply to stream topics'):
        process_bag(source, tmp_path / 'out', BagOptions.of(lookahead=4))
