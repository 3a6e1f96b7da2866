"""``interpolate_motions``: many motions in one pass, each equal to its own solve."""

from core_checks import rotation_walk
import numpy as np
import pytest
from ratmotion_ros.core import interpolate_motion, interpolate_motions, MotionInputError
from ratmotion_ros.core import paper_example
from ratmotion_ros.core import sample_count


def _entries(rng):
    times, c, q, _ = paper_example.keyframes(0.5)
    entries = [(c, q, times), (c[:2], q[:2], None), (c[:3], -q[:3], times[:3] + 50.0)]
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
    assert batch.report.warnings == single.report.warnings
    p_hat = [0.3, -0.2, 0.1]
    for x, y in zip(batch.point_bezier(p_hat), single.point_bezier(p_hat)):
        assert np.allclose(x, y, atol=1e-10)


@pytest.mark.parametrize('scheme', ['g2', 'c2', 'g1'])
def test_batch_equals_one_by_one(scheme):
    entries = _entries(np.random.default_rng(3))
    results = interpolate_motions(entries, scheme=scheme)
    assert len(results) == len(entries)
    perturbed = 0
    for (pos, quat, times), motion in zip(entries, results):
        single = interpolate_motion(pos, quat, times=times, scheme=scheme)
        _assert_same(motion, single)
        perturbed += len(motion.perturbed_knots)
    if scheme == 'g2':
        assert perturbed > 0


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
