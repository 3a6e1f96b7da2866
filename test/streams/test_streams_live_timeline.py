# Copyright 2026 ratmotion_ros developers
#
# Licensed under the Apache License, Version 2.0 (the "License").

"""The live timeline: the tool's rules in arrival order, whatever the batches."""

from msg_adapters.stamps import NS_PER_S
import numpy as np
import pytest
from ratmotion_ros.streams.live_timeline import LiveTimeline
from ratmotion_ros.streams.timeline import timeline as stream_timeline

T0 = 1_700_000_000 * NS_PER_S + 123_456_789


def _hostile_stream(seed, count, unit):
    """Sorted stamps with repeats, inseparable neighbours and gaps; duplicates and conflicts."""
    rng = np.random.default_rng(seed)
    steps = rng.choice([0, 1, 1_000_000, 1_000_000, 1_000_000, 2_000_000, 5], size=count)
    stamps = T0 + np.cumsum(steps * rng.integers(1, 3, size=count) * unit)
    positions = rng.normal(size=(count, 3))
    quat = rng.normal(size=(count, 4))
    for i in np.flatnonzero((np.diff(stamps) == 0) & (rng.random(count - 1) < 0.5)) + 1:
        positions[i] = positions[i - 1]
        quat[i] = quat[i - 1] * rng.choice([-1.0, 1.0])
    return stamps, positions, quat


def _pushed(line, stamps, positions, quat, cuts):
    """Push the rows in batches split at ``cuts``, then close; the message indices kept."""
    kept = []
    bounds = [0] + sorted(cuts) + [len(stamps)]
    for lo, hi in zip(bounds[:-1], bounds[1:]):
        kept.append(line.push(stamps[lo:hi], positions[lo:hi], quat[lo:hi],
                              np.arange(lo, hi)).message_indices)
    kept.append(line.close().message_indices)
    return np.concatenate(kept)


@pytest.mark.parametrize('seed', range(12))
def test_in_stamp_order_the_live_timeline_keeps_what_the_tool_keeps(seed):
    # Nanosecond steps and a long gap make the stamps that count as one; microsecond ones,
    # with a gap of a second, the repeats alone.
    unit, max_gap = (1, 3_000_000) if seed % 2 else (1000, NS_PER_S)
    stamps, positions, quat = _hostile_stream(seed, 150, unit)
    tool = stream_timeline(stamps, positions, quat, np.arange(len(stamps)), max_gap)
    assert tool.duplicates + tool.conflict_stamps > 0
    cuts = np.random.default_rng(100 + seed).choice(len(stamps), size=seed, replace=False)
    for batches in ([], cuts.tolist(), list(range(1, len(stamps)))):
        line = LiveTimeline(max_gap)
        np.testing.assert_array_equal(_pushed(line, stamps, positions, quat, batches),
                                      tool.message_indices)
        counts = line.counts
        assert (counts.duplicates, counts.conflict_stamps, counts.conflict_poses,
                counts.backwards) == (tool.duplicates, tool.conflict_stamps,
                                      tool.conflict_poses, 0)


def test_a_stamp_earlier_than_one_received_goes_backwards():
    stamps = T0 + np.array([0, 10, 20, 5, 30, 20, 40, 50, 60, 70]) * 1_000_000
    line = LiveTimeline(NS_PER_S)
    kept = _pushed(line, stamps, np.zeros((10, 3)), np.tile([0, 0, 0, 1.0], (10, 1)), [4])
    # The 20 after 30 goes backwards too: its stamp's group was decided already.
    np.testing.assert_array_equal(kept, [0, 1, 2, 4, 6, 7, 8, 9])
    assert line.counts.backwards == 2


def test_a_keyframe_is_final_once_the_stamps_the_rule_reads_are_in():
    line = LiveTimeline(NS_PER_S)
    identity = np.tile([0, 0, 0, 1.0], (1, 1))
    finals, horizons = [], []
    for k in range(7):
        done = line.push(T0 + np.array([k * 10_000_000]), np.zeros((1, 3)), identity,
                         np.array([k]))
        finals.append(done.message_indices.tolist())
        horizons.append(line.horizon_ns)
    # Stamp k is decided with stamp k + 4 (GAP_NEIGHBOURS after it, one more for the group).
    assert finals == [[], [], [], [], [0], [1], [2]]
    assert horizons == [T0 + 10_000_000 * k for k in (0, 0, 0, 0, 1, 2, 3)]
    assert line.close().message_indices.tolist() == [3, 4, 5, 6]
    assert line.horizon_ns == T0 + 60_000_001


def test_after_close_a_pose_must_be_later_than_every_pose_before():
    line = LiveTimeline(NS_PER_S)
    identity = np.tile([0, 0, 0, 1.0], (2, 1))
    line.push(T0 + np.array([0, 10]), np.zeros((2, 3)), identity, np.arange(2))
    assert line.close().message_indices.tolist() == [0, 1]
    # Its stamp's group was decided: the same stamp again goes backwards.
    line.push(T0 + np.array([10, 20]), np.zeros((2, 3)), identity, np.arange(2, 4))
    assert line.counts.backwards == 1
    assert line.close().message_indices.tolist() == [3]


def test_before_any_pose_there_is_no_horizon():
    line = LiveTimeline(NS_PER_S)
    assert line.horizon_ns is None
    empty = line.push(np.zeros(0, np.int64), np.zeros((0, 3)), np.zeros((0, 4)),
                      np.zeros(0, np.int64))
    assert len(empty.stamps_ns) == 0 and line.horizon_ns is None
    assert len(line.close().stamps_ns) == 0
