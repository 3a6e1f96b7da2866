"""``interpolate_motions``: many motions in one pass, each equal to its own solve."""

from core_checks import rotation_walk
import numpy as np
import pytest
from ratmotion_ros.core import interpolate_motion, interpolate_motions, MotionInputError
from ratmotion_ros.core import paper_example
from ratmotion_ros.core import sample_count
from ratmotion_ros.core import sample_motions


def _entries(rng):
    times, c, q, _ = paper_example.keyframes(0.5)
    # The paper's example, pieces of it, and its positions at one fixed rotation (degenerate
    # data: every segment falls back).
    entries = [(c, q, times), (c[:2], q[:2], None), (c[:3], -q[:3], times[:3] + 50.0),
               (c, np.tile(q[:1], (len(q), 1)), times)]
    for n in (4, 5, 40, 17):
        quat, pos = rotation_walk(rng, n)
        entries.append((pos, quat, np.cumsum(rng.uniform(0.2, 2.0, n)) if n % 2 else None))
    return entries


def _assert_same(batch, single):
    for a, b in zip(batch.sample(7), single.sample(7)):
        assert np.allclose(a, b, rtol=0.0, atol=1e-11)
    assert np.array_equal(batch.knots, single.knots)
    assert np.array_equal(batch.perturbed_knots, single.perturbed_knots)
    assert np.array_equal(batch.segments.scheme, single.segments.scheme)
    assert np.array_equal(batch.report.fallback_segments, single.report.fallback_segments)
    assert np.array_equal(batch.report.fallback_reasons, single.report.fallback_reasons)
    assert np.array_equal(single.report.fallback_reasons,
                          single.segments.fallback_reason[single.report.fallback_segments])
    assert batch.report.warnings == single.report.warnings
    assert np.array_equal(batch.report.estimation, single.report.estimation)
    p_hat = [0.3, -0.2, 0.1]
    for x, y in zip(batch.point_bezier(p_hat), single.point_bezier(p_hat)):
        assert np.allclose(x, y, atol=1e-10)


@pytest.mark.parametrize('estimation', ['quartic', 'auto'])
@pytest.mark.parametrize('scheme', ['g2', 'c2', 'g1'])
def test_batch_equals_one_by_one(scheme, estimation):
    entries = _entries(np.random.default_rng(3))
    results = interpolate_motions(entries, scheme=scheme, estimation=estimation)
    assert len(results) == len(entries)
    perturbed = 0
    used, reasons = set(), set()
    for (pos, quat, times), motion in zip(entries, results):
        single = interpolate_motion(pos, quat, times=times, scheme=scheme,
                                    estimation=estimation)
        _assert_same(motion, single)
        perturbed += len(motion.perturbed_knots)
        used.update(motion.report.estimation)
        reasons.update(motion.report.fallback_reasons)
    if scheme != 'c2':
        assert 'degenerate' in reasons
    if scheme == 'g2' and estimation == 'quartic':
        assert perturbed > 0
    # 'auto' decides per entry: some keep their quartic data, others take spline data.
    assert used == ({'quartic'} if estimation == 'quartic' else {'quartic', 'spline'})


def test_invalid_entries_come_back_as_errors():
    times, c, q, _ = paper_example.keyframes(1.0)
    bad_quat = q.copy()
    bad_quat[2] = 0.0
    entries = [(c, q, None), (c[:1], q[:1], None), (c, bad_quat, None),
               (c, q, times[::-1]), (c, q, times)]
    results = interpolate_motions(entries)
    assert [type(r).__name__ for r in results] == [
        'SplineMotion', 'MotionInputError', 'MotionInputError', 'MotionInputError',
        'SplineMotion']
    assert 'at least 2 keyframes' in str(results[1])
    assert 'quat_xyzw[2] is a zero quaternion' in str(results[2])
    assert 'strictly increasing' in str(results[3])
    _assert_same(results[4], interpolate_motion(c, q, times=times))


def test_all_invalid_and_empty_batches():
    assert interpolate_motions([]) == []
    times, c, q, _ = paper_example.keyframes(1.0)
    (only,) = interpolate_motions([(c[:1], q[:1], None)])
    assert isinstance(only, MotionInputError)


def test_unknown_scheme_is_rejected():
    with pytest.raises(MotionInputError, match='scheme must be one of'):
        interpolate_motions([], scheme='g3')


@pytest.mark.parametrize('scheme', ['g2', 'c2', 'g1'])
def test_sample_count_matches_sample(scheme):
    times, c, q, _ = paper_example.keyframes(1.0)
    for k in (1, 4):
        u, _, _ = interpolate_motion(c, q, scheme=scheme).sample(k)
        assert len(u) == sample_count(len(c), k, scheme)


def _sampled_entries(rng):
    entries = _entries(rng)
    # Rotations 178 degrees apart (a warning), and plain lists (checked one by one).
    times, c, q, _ = paper_example.keyframes(1.0)
    turn = np.array([[0.0, 0.0, 0.0, 1.0], [0.0, 0.0, np.sin(np.radians(89.0)),
                                            np.cos(np.radians(89.0))]])
    entries.append((c[:2], turn, None))
    entries.append((c.tolist(), q.tolist(), list(times)))
    return entries


@pytest.mark.parametrize('options', [{}, {'estimation': 'spline', 'time_law': False},
                                     {'estimation': 'quartic'}])
@pytest.mark.parametrize('scheme', ['g2', 'c2', 'g1'])
def test_sample_motions_equal_each_motion_sampled(scheme, options):
    entries = _sampled_entries(np.random.default_rng(8))
    results = sample_motions(entries, 5, scheme=scheme, **options)
    assert len(results) == len(entries)
    warned = 0
    for (pos, quat, times), sampled in zip(entries, results):
        motion = interpolate_motion(pos, quat, times=times, scheme=scheme, **options)
        u, positions, quat_xyzw = motion.sample(5)
        assert np.array_equal(sampled.u, u)
        assert np.allclose(sampled.positions, positions, rtol=0.0, atol=1e-11)
        assert np.allclose(sampled.quat_xyzw, quat_xyzw, rtol=0.0, atol=1e-12)
        # Each motion ends on its last keyframe exactly.
        assert np.array_equal(sampled.positions[-1], positions[-1])
        assert np.array_equal(sampled.quat_xyzw[-1], quat_xyzw[-1])
        for field in ('perturbed_knots', 'fallback_segments', 'fallback_reasons',
                      'shape_guard_segments', 'estimation'):
            assert np.array_equal(getattr(sampled.report, field), getattr(motion.report, field))
        assert sampled.report.warnings == motion.report.warnings
        warned += bool(sampled.report.warnings)
    assert warned


def _bad_entries():
    times, c, q, _ = paper_example.keyframes(1.0)
    nan_c, inf_q, zero_q, inf_t = c.copy(), q.copy(), q.copy(), times.copy()
    nan_c[1, 2] = np.nan
    inf_q[3, 0] = np.inf
    zero_q[2] = 0.0
    inf_t[4] = np.inf
    return [(nan_c, q, None), (c, inf_q, None), (c, zero_q, None), (c, q, inf_t),
            (c, q, times[::-1].copy()), (c[:1], q[:1], None),
            (c[:, :2], q, None), (c, q[:-1], None), (c, q, times[:-1]),
            (c.astype(np.float32), q, None)]


def test_sample_motions_give_the_errors_of_interpolate_motion():
    times, c, q, _ = paper_example.keyframes(1.0)
    bad = _bad_entries()
    # Valid entries before, between and after the bad ones keep their own results.
    entries = [(c, q, times)] + bad[:5] + [(c, q, None)] + bad[5:]
    results = sample_motions(entries, 3)
    for entry, result in zip(entries, results):
        try:
            u, _, _ = interpolate_motion(entry[0], entry[1], times=entry[2]).sample(3)
        except MotionInputError as exc:
            assert isinstance(result, MotionInputError) and str(result) == str(exc)
        else:
            assert np.array_equal(result.u, u)
    assert sum(isinstance(r, MotionInputError) for r in results) == len(bad) - 1


def test_sample_motions_arguments():
    times, c, q, _ = paper_example.keyframes(1.0)
    assert sample_motions([], 4) == []
    (only,) = sample_motions([(c[:1], q[:1], None)], 4)
    assert isinstance(only, MotionInputError)
    with pytest.raises(MotionInputError, match='scheme must be one of'):
        sample_motions([(c, q, None)], 4, scheme='g3')
    for k in (0, 1.5, True):
        with pytest.raises(MotionInputError, match='samples_per_segment'):
            sample_motions([(c, q, None)], k)


def test_untimed_entries_get_knots_0_to_n_each():
    _, c, q, _ = paper_example.keyframes(1.0)
    nan_c = c.copy()
    nan_c[2, 0] = np.nan
    entries = [(c, q, None), (nan_c, q, None), (c[3:], q[3:], None), (c[:2], q[:2], None)]
    results = sample_motions(entries, 4)
    assert isinstance(results[1], MotionInputError)
    for entry, result in zip(entries[::2] + entries[3:], results[::2] + results[3:]):
        u, positions, _ = interpolate_motion(entry[0], entry[1]).sample(4)
        assert np.array_equal(result.u, u) and result.u[-1] == len(entry[0]) - 1
        assert np.allclose(result.positions, positions, rtol=0.0, atol=1e-11)
