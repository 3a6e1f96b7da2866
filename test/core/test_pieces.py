"""Motions built a piece at a time: the poses, rates and reports of a whole build, to the bit."""

import numpy as np
import pytest
from ratmotion_ros.core import interpolate_motions, MotionInputError, paper_example
from ratmotion_ros.core.pieces import fit_pieces, HALO
from scipy.spatial.transform import Rotation

SCHEMES = ('g2', 'c2', 'g1')
ESTIMATIONS = ('auto', 'quartic', 'spline')


def _entries(seed):
    """Return timed motions in time order on one clock: rough, smooth, short, a pause."""
    rng = np.random.default_rng(seed)
    entries, start = [], 0.0
    for count, step in ((40, 0.4), (2, 0.4), (75, 0.02), (3, 0.02), (130, 0.4)):
        times = start + np.cumsum(rng.uniform(0.05, 0.2, count))
        positions = np.cumsum(rng.normal(size=(count, 3)), axis=0)
        quat = Rotation.from_rotvec(np.cumsum(rng.uniform(-step, step, (count, 3)),
                                              axis=0)).as_quat()
        if count == 75:
            positions[20:23], quat[20:23] = positions[20], quat[20]
        entries.append((positions, quat, times))
        start = times[-1] + 1.0
    # Exact smooth keyframes, whose quartic data 'auto' keeps.
    times, positions, quat, _ = paper_example.keyframes(0.125)
    entries.append((positions, quat, start + times))
    return entries


def _parameters(times):
    """Every knot, and many points between them."""
    return np.sort(np.concatenate([times, np.linspace(times[0], times[-1], 301)]))


@pytest.mark.parametrize('scheme', SCHEMES)
@pytest.mark.parametrize('estimation', ESTIMATIONS)
@pytest.mark.parametrize('piece_intervals', [1, 3, HALO + 1, 1000])
@pytest.mark.parametrize('which', [slice(None), slice(-1, None)])
def test_pieces_are_the_whole_build(scheme, estimation, piece_intervals, which):
    # All the motions, or the smooth one alone: 'auto' keeps quartic data for every motion.
    entries = _entries(3)[which]
    whole = interpolate_motions(entries, scheme=scheme, estimation=estimation)
    fitted = fit_pieces(entries, scheme=scheme, estimation=estimation,
                        piece_intervals=piece_intervals)
    assert fitted.results == [None] * len(entries)
    motion = fitted.motion
    for entry, expected in zip(entries, whole):
        u = _parameters(entry[2])
        for got, want in zip(motion.evaluate(u), expected.evaluate(u)):
            np.testing.assert_array_equal(got, want)
        got, want = motion.kinematics(u), expected.kinematics(u)
        for name in ('velocity', 'angular_velocity', 'acceleration', 'angular_acceleration'):
            np.testing.assert_array_equal(getattr(got, name), getattr(want, name))
    for got, want in zip(motion.reports(), (m.report for m in whole)):
        for name in ('perturbed_knots', 'fallback_segments', 'fallback_reasons',
                     'shape_guard_segments', 'estimation'):
            np.testing.assert_array_equal(getattr(got, name), getattr(want, name))
        assert got.warnings == want.warnings


def test_the_pieces_reach_every_rule_they_must_reproduce():
    # Not a vacuous comparison: the rough motions perturb knots, the pause falls back.
    whole = interpolate_motions(_entries(3), scheme='g2', estimation='quartic')
    assert sum(len(m.report.perturbed_knots) for m in whole) > 50
    assert 'pause' in np.concatenate([m.report.fallback_reasons for m in whole]).tolist()
    auto = interpolate_motions(_entries(3))
    assert {'quartic', 'spline'} <= set(np.concatenate([m.report.estimation for m in auto]))


def test_evaluated_in_chunks_forward_and_back():
    entries = _entries(4)
    motion = fit_pieces(entries, piece_intervals=4).motion
    u = _parameters(entries[4][2])
    want = interpolate_motions(entries)[4].evaluate(u)[0]
    chunks = np.array_split(np.arange(len(u)), 17)
    for rows in chunks + chunks[::-1]:
        np.testing.assert_array_equal(motion.evaluate(u[rows])[0], want[rows])


def test_invalid_entries_are_left_out_with_their_errors():
    entries = _entries(5)
    bad = (entries[1][0], np.zeros((2, 4)), entries[1][2])
    fitted = fit_pieces([entries[0], bad, entries[2]])
    assert fitted.results[0] is None and fitted.results[2] is None
    assert isinstance(fitted.results[1], MotionInputError)
    assert str(fitted.results[1]) == str(interpolate_motions([bad])[0])
    whole = interpolate_motions([entries[0], entries[2]])
    u = _parameters(entries[2][2])
    np.testing.assert_array_equal(fitted.motion.evaluate(u)[0], whole[1].evaluate(u)[0])
    assert fit_pieces([bad]).motion is None


def test_parameters_outside_the_motions_are_rejected():
    entries = _entries(6)
    motion = fit_pieces(entries).motion
    with pytest.raises(MotionInputError, match=r'^u must lie in \['):
        motion.evaluate([entries[0][2][0] - 1.0])
    with pytest.raises(MotionInputError, match=r'^u must lie within one of the motions; got '
                                               r'u\[1\] = .*, between two of them$'):
        motion.kinematics([entries[0][2][-1], entries[0][2][-1] + 0.5])
