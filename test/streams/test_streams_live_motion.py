# Copyright 2026 ratmotion_ros developers
#
# Licensed under the Apache License, Version 2.0 (the "License").

"""Fixed-lag motions: windowed data, segments built once, their history."""

from msg_adapters.stamps import NS_PER_S
import numpy as np
import pytest
from ratmotion_ros.core import interpolate_motion
from ratmotion_ros.streams.live_motion import LiveFit
from ratmotion_ros.streams.live_motion import SegmentHistory
from ratmotion_ros.streams.live_motion import window_bounds
from ratmotion_ros.streams.live_timeline import Keyframes
from recorded_data import held_out_errors
from recorded_data import record
from scipy.spatial.transform import Rotation

T0 = 1_700_000_000 * NS_PER_S + 123_456_789
NO_GAP = 10 * NS_PER_S


def _keyframes(stamps, positions, quat_xyzw):
    return Keyframes(np.asarray(stamps, np.int64), positions, quat_xyzw,
                     np.arange(len(stamps)))


def _noisy_motion(count, seed=0, step=50_000_000):
    rng = np.random.default_rng(seed)
    stamps = T0 + step * np.arange(count) + rng.integers(-step // 20, step // 20, count)
    t = (stamps - T0) / NS_PER_S
    positions = np.stack([np.sin(t), np.cos(0.7 * t), 0.1 * t], 1) + [5e5, 4e6, 30.0]
    positions += rng.normal(0.0, 1e-3, positions.shape)
    rotations = Rotation.from_rotvec(np.stack([0.3 * np.sin(t), 0.2 * t, 0.5 * t], 1))
    quat = rotations.as_quat()
    # Signs flipped at random: q and -q are one rotation.
    quat *= rng.choice([-1.0, 1.0], size=(count, 1))
    return stamps, positions, quat


def _fitted(stamps, positions, quat, lookahead, cuts=(), scheme='g2', max_gap=NO_GAP):
    """Push keyframes in batches split at ``cuts``; end the stream; return fit and history."""
    fit = LiveFit(int(stamps[0]), max_gap, lookahead, scheme, 'auto')
    history = SegmentHistory(int(stamps[0]), 1 << 30)
    bounds = [0] + sorted(cuts) + [len(stamps)]
    for lo, hi in zip(bounds[:-1], bounds[1:]):
        history.add(fit.push(_keyframes(stamps[lo:hi], positions[lo:hi], quat[lo:hi]),
                             int(stamps[hi - 1]) + 1))
    history.add(fit.push(_keyframes(stamps[:0], positions[:0], quat[:0]), None))
    return fit, history


def _grid(stamps, step=1_000_000):
    return np.arange(stamps[0], stamps[-1] + 1, step, dtype=np.int64)


def test_windows_are_clipped_at_the_ends_of_the_motion():
    lo, hi = window_bounds(np.array([0, 3, 9]), 10, 4)
    assert lo.tolist() == [0, 0, 5] and hi.tolist() == [5, 8, 10]


def test_a_window_as_long_as_the_motion_is_the_whole_motion_fit():
    stamps, positions, quat = _noisy_motion(60)
    _, history = _fitted(stamps, positions, quat, lookahead=60, cuts=[7, 30])
    whole = interpolate_motion(positions, quat, times=(stamps - stamps[0]) / NS_PER_S,
                               estimation='spline')
    grid = _grid(stamps)
    live = history.poses(grid, kinematics=True)
    u = (grid - stamps[0]) / NS_PER_S
    expected, expected_quat = whole.evaluate(u)
    np.testing.assert_allclose(live.positions, expected, rtol=0, atol=1e-9)
    np.testing.assert_allclose(np.abs(np.sum(live.quat_xyzw * expected_quat, axis=1)), 1.0,
                               rtol=0, atol=1e-12)
    np.testing.assert_allclose(live.kinematics.velocity, whole.kinematics(u).velocity, rtol=0,
                               atol=1e-7)


@pytest.mark.parametrize('scheme', ['g2', 'c2'])
def test_the_segments_do_not_depend_on_how_the_keyframes_arrive(scheme):
    stamps, positions, quat = _noisy_motion(80, seed=1)
    grid = _grid(stamps)
    one_by_one = _fitted(stamps, positions, quat, 4, range(1, 80), scheme)[1].poses(grid, True)
    together = _fitted(stamps, positions, quat, 4, [], scheme)[1].poses(grid, True)
    for name in ('positions', 'quat_xyzw'):
        np.testing.assert_array_equal(getattr(one_by_one, name), getattr(together, name))
    np.testing.assert_array_equal(one_by_one.kinematics.acceleration,
                                  together.kinematics.acceleration)


def test_the_motion_is_c2_across_the_segments_of_different_steps():
    stamps, positions, quat = _noisy_motion(40, seed=2)
    fit = LiveFit(int(stamps[0]), NO_GAP, 4, 'g2', 'spline')
    builds = [b for k in range(40) for b in fit.push(
        _keyframes(stamps[k:k + 1], positions[k:k + 1], quat[k:k + 1]), int(stamps[k]) + 1)]
    builds += fit.push(_keyframes(stamps[:0], positions[:0], quat[:0]), None)
    assert len(builds) > 20
    for left, right in zip(builds[:-1], builds[1:]):
        u = np.array([(right.first_ns - stamps[0]) / NS_PER_S])
        a, b = left.spline.kinematics(u), right.spline.kinematics(u)
        for name in ('velocity', 'angular_velocity', 'acceleration', 'angular_acceleration'):
            scale = max(np.abs(getattr(a, name)).max(), 1.0)
            np.testing.assert_allclose(getattr(a, name), getattr(b, name), rtol=0,
                                       atol=1e-9 * scale)


def test_a_gap_ends_a_motion_and_a_single_pose_is_counted():
    stamps = T0 + np.concatenate([np.arange(10), [20], np.arange(30, 40)]) * 100_000_000
    positions = np.column_stack([np.arange(21.0), np.zeros(21), np.zeros(21)])
    quat = np.tile([0.0, 0.0, 0.0, 1.0], (21, 1))
    fit, history = _fitted(stamps, positions, quat, 4, max_gap=NS_PER_S // 2)
    counts = fit.counts
    assert (counts.motions, counts.gaps, counts.single_poses, counts.segments) == (2, 2, 1, 18)
    inside = history.locate(T0 + np.array([0, 900_000_000, 950_000_000, 2_000_000_000,
                                           3_000_000_000, 3_900_000_000]))
    assert (inside >= 0).tolist() == [True, True, False, False, True, True]


def test_a_horizon_past_the_largest_gap_ends_the_motion_without_another_keyframe():
    stamps, positions, quat = _noisy_motion(12, seed=3)
    fit = LiveFit(int(stamps[0]), NS_PER_S, 4, 'g2', 'spline')
    held = fit.push(_keyframes(stamps, positions, quat), int(stamps[-1]) + 1)
    assert sum(len(b.keyframe_ns) - 1 for b in held) < 11 and fit.frontier_ns is not None
    rest = fit.push(_keyframes(stamps[:0], positions[:0], quat[:0]),
                    int(stamps[-1]) + NS_PER_S + 1)
    assert rest[-1].closed and rest[-1].last_ns == stamps[-1]
    assert fit.counts.motions == 1 and fit.frontier_ns is None


def test_pauses_are_counted_and_the_core_changes_reported_per_motion():
    stamps = T0 + 100_000_000 * np.arange(12)
    positions = np.column_stack([np.minimum(np.arange(12.0), 5.0), np.zeros(12), np.zeros(12)])
    quat = np.tile([0.0, 0.0, 0.0, 1.0], (12, 1))
    fit, _ = _fitted(stamps, positions, quat, 4)
    assert fit.counts.pauses == 6
    [changes] = fit.take_changes()
    reasons = dict(changes.fallback_reasons)
    assert changes.motion == 0 and reasons.get('pause', 0) >= 6
    assert fit.take_changes() == []


def test_the_history_keeps_what_is_not_sampled_and_its_last_segments():
    stamps, positions, quat = _noisy_motion(30, seed=4)
    fit = LiveFit(int(stamps[0]), NO_GAP, 2, 'g2', 'spline')
    history = SegmentHistory(int(stamps[0]), max_segments=5)
    for k in range(30):
        history.add(fit.push(_keyframes(stamps[k:k + 1], positions[k:k + 1], quat[k:k + 1]),
                             int(stamps[k]) + 1))
    everything = np.iinfo(np.int64).max
    built = history.builds_between(0, everything)
    history.trim(int(stamps[5]))
    kept = history.builds_between(0, everything)
    # Nothing that reaches past the stamp sampled goes, however many segments are kept.
    assert [b for b in built if b.stop_ns > stamps[5]] == [b for b in kept
                                                           if b.stop_ns > stamps[5]]
    assert history.first_ns <= stamps[5]
    history.trim(everything)
    kept = history.builds_between(0, everything)
    assert sum(len(b.keyframe_ns) - 1 for b in kept) <= 5 and kept[-1] is built[-1]
    starts, stops = history.intervals(0, np.iinfo(np.int64).max)
    assert np.all(starts < stops) and np.all(stops[:-1] <= starts[1:])
    assert history.locate(np.array([int(stamps[0]), int(starts[0])])).tolist()[1] == 0
    assert history.locate(np.array([int(stamps[0])])).tolist() == [-1]


CASES = [{'seed': 3}, {'seed': 5, 'duration': 60.0}, {'seed': 6, 'spacing': (0.1, 0.1)},
         {'seed': 6, 'spacing': (0.25, 0.25)}, {'seed': 6, 'spacing': (1.0, 1.0)},
         {'seed': 7, 'offset': (1e3, -2e3, 5e2)},
         {'seed': 7, 'planar': True, 'offset': (0, 0, 1.5)},
         {'seed': 8, 'rate': 200.0, 'spacing': (0.1, 0.3)}]


def _live_errors(recording, lookahead, scheme):
    times, positions, quat = recording.keyframes()
    stamps = np.rint(times * NS_PER_S).astype(np.int64)
    _, history = _fitted(stamps, positions, quat, lookahead, scheme=scheme)

    def evaluate(t):
        poses = history.poses(np.rint(t * NS_PER_S).astype(np.int64))
        return poses.positions, poses.quat_xyzw

    return held_out_errors(recording, evaluate)


@pytest.mark.parametrize('case', CASES, ids=[str(c) for c in CASES])
def test_on_recorded_data_windows_match_the_whole_motion_fit(case):
    """Held-out errors of fixed-lag motions against the whole-motion fit, same scheme."""
    recording = record(**case)
    times, positions, quat = recording.keyframes()
    for scheme, lookahead, position_tolerance, rotation_tolerance in (
            ('c2', 4, 0.03, 0.015), ('c2', 8, 1e-3, 1e-3), ('g2', 8, 1e-3, 1e-3)):
        whole = held_out_errors(recording, interpolate_motion(
            positions, quat, times=times, estimation='spline', scheme=scheme).evaluate)
        live = _live_errors(recording, lookahead, scheme)
        assert live.position_rmse <= whole.position_rmse * (1 + position_tolerance), scheme
        assert live.rotation_rmse <= whole.rotation_rmse * (1 + rotation_tolerance), scheme
