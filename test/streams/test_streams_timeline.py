# Copyright 2026 ratmotion_ros developers
#
# Licensed under the Apache License, Version 2.0 (the "License").

"""The stream layer's timeline and plans: stamps resolved, split, and the output stamps."""

from msg_adapters.stamps import NS_PER_S
import numpy as np
import pytest
from ratmotion_ros.streams.plans import KeyframePlan
from ratmotion_ros.streams.plans import RatePlan
from ratmotion_ros.streams.timeline import timeline as stream_timeline

# Epoch stamps of 2023, as the recordings have them.
T0 = 1_700_000_000 * NS_PER_S + 123_456_789


@pytest.mark.parametrize('offsets, kept', [
    # 10 ns after a stamp inside a 20 ms grid: one stamp with it.
    ([0, 20_000_000, 20_000_010, 40_000_000, 60_000_000], [0, 1, 3, 4]),
    # The same 10 ns gap after a gap of the stream: judged within its own run only, where it
    # is the whole motion.
    ([0, 20_000_000, 40_000_000, 940_000_000, 940_000_010], [0, 1, 2, 3, 4]),
    # 10 us apart, with neighbours 20 ms away: separable.
    ([0, 20_000_000, 20_010_000, 40_000_000], [0, 1, 2, 3]),
])
def test_stamps_closer_than_the_core_separates_are_one(offsets, kept):
    stamps = T0 + np.array(offsets)
    line = stream_timeline(stamps, np.zeros((len(stamps), 3)),
                           np.tile([0, 0, 0, 1.0], (len(stamps), 1)), np.arange(len(stamps)),
                           NS_PER_S // 2)
    np.testing.assert_array_equal(line.stamps_ns, stamps[kept])
    assert line.duplicates == len(stamps) - len(kept)


def test_an_empty_stream_has_no_motion():
    line = stream_timeline(np.zeros(0, np.int64), np.zeros((0, 3)), np.zeros((0, 4)),
                           np.zeros(0, np.int64), NS_PER_S)
    assert (len(line.stamps_ns), len(line.starts), line.duplicates) == (0, 0, 0)


def test_the_rate_plan_is_the_multiples_of_the_period():
    # Motions ending exactly on, or a nanosecond off, the grid of 3 Hz (period 333333333 ns).
    period = 333_333_333
    stamps = period * np.array([3, 6, 9, 15, 18]) + np.array([0, 0, -1, 1, 0])
    line = stream_timeline(stamps, np.eye(5, 3), np.tile([0, 0, 0, 1.0], (5, 1)),
                           np.arange(5), 3 * NS_PER_S // 2)
    plan = RatePlan.of(line, 3.0)
    assert line.starts.tolist() == [0, 3] and line.stops.tolist() == [3, 5]
    assert plan.period_ns == period and plan.counts.tolist() == [6, 3]
    np.testing.assert_array_equal(plan.stamps(0, 0, 6), period * np.arange(3, 9))
    np.testing.assert_array_equal(plan.stamps(1, 1, 3), period * np.arange(17, 19))


@pytest.mark.parametrize('steps', [1, 3])
def test_the_keyframe_plan_keeps_every_keyframe_stamp(steps):
    stamps = T0 + np.array([0, 10, 1000, 1001])
    line = stream_timeline(stamps, np.eye(4, 3), np.tile([0, 0, 0, 1.0], (4, 1)),
                           np.arange(4), NS_PER_S)
    plan = KeyframePlan.of(line, steps)
    assert plan.counts.tolist() == [3 * steps + 1]
    got = np.concatenate([plan.stamps(0, 0, 2), plan.stamps(0, 2, 3 * steps + 1)])
    np.testing.assert_array_equal(got[::steps], stamps)
    assert np.all(np.diff(got) >= 0)
