"""The stages of the core: one validation for one motion and many, one build type, no mutation."""

import dataclasses

from core_checks import assert_only_middle_entry_fails, rotation_walk
import numpy as np
import pytest
from ratmotion_ros.core import interpolate_motion, paper_example
from ratmotion_ros.core import sample_motions
from ratmotion_ros.core.estimation.stage import estimate_knot_data
from ratmotion_ros.core.schemes.build import SchemeBuild
from ratmotion_ros.core.schemes.stage import build_scheme
from ratmotion_ros.core.validation import validate_entries, validate_motion


def _three(seed=3):
    rng = np.random.default_rng(seed)
    entries = []
    for n in (5, 4, 3):
        quat, pos = rotation_walk(rng, n)
        entries.append((pos, quat, np.cumsum(rng.uniform(0.5, 1.5, n))))
    return entries


@pytest.mark.parametrize('spoil', [
    lambda p, q, k: p.__setitem__((2, 1), np.nan),
    lambda p, q, k: q.__setitem__((2, 3), np.inf),
    lambda p, q, k: k.__setitem__(2, np.nan),
    lambda p, q, k: q.__setitem__(2, 1e-13),
    lambda p, q, k: k.__setitem__(2, k[1]),
])
def test_each_rule_marks_only_its_entry_with_the_error_of_one_motion(spoil):
    entries = _three()
    spoil(*entries[1])
    assert_only_middle_entry_fails(entries)


def test_entries_checked_together_equal_those_checked_alone():
    entries = _three()
    together = validate_entries(entries, 'c2')
    # Lists are not checked as one array: they take the path of a single motion.
    alone = validate_entries([(p.tolist(), q.tolist(), k.tolist()) for p, q, k in entries],
                             'c2')
    for a, b in zip(together, alone):
        for field in dataclasses.fields(a):
            assert np.array_equal(getattr(a, field.name), getattr(b, field.name))


@pytest.mark.parametrize('scheme, pieces', [('g2', 1), ('c2', 1), ('g1', 2)])
def test_every_scheme_returns_one_build_type(scheme, pieces):
    times, c, q, _ = paper_example.keyframes(1.0)
    valid = validate_motion(c, q, times, scheme)
    build = build_scheme(estimate_knot_data(valid.keyframes, valid.given), valid.options)
    assert type(build) is SchemeBuild and build.pieces == pieces
    assert len(build.table) == len(build.knot_data.knots) - 1 == pieces * (len(c) - 1)
    covered = np.sort(np.concatenate([g.index for g in build.groups]))
    assert np.array_equal(covered, np.arange(len(build.table)))


def test_the_g2_build_leaves_its_input_as_it_was():
    rng = np.random.default_rng(5)
    quat, pos = rotation_walk(rng, 30)
    valid = validate_motion(pos, quat, None, 'g2')
    knot_data = estimate_knot_data(valid.keyframes, valid.given)
    before = {f.name: np.copy(getattr(knot_data, f.name)) for f in dataclasses.fields(knot_data)}
    build = build_scheme(knot_data, valid.options)
    assert len(build.perturbations.knots) > 0
    for name, value in before.items():
        assert np.array_equal(getattr(knot_data, name), value)
    assert not np.array_equal(build.knot_data.ddq, knot_data.ddq)


@pytest.mark.parametrize('scheme', ['g2', 'c2', 'g1'])
def test_motions_sampled_together_equal_each_alone_to_the_bit(scheme):
    rng = np.random.default_rng(11)
    entries = []
    for n in (2, 3, 7, 25, 6):
        quat, pos = rotation_walk(rng, n)
        entries.append((pos, quat, np.cumsum(rng.uniform(0.2, 2.0, n)) if n % 2 else None))
    for (pos, quat, times), sampled in zip(entries, sample_motions(entries, 6, scheme=scheme)):
        u, positions, quat_xyzw = interpolate_motion(pos, quat, times=times,
                                                     scheme=scheme).sample(6)
        assert np.array_equal(sampled.u, u)
        assert np.array_equal(sampled.positions, positions)
        assert np.array_equal(sampled.quat_xyzw, quat_xyzw)


def test_auto_screens_each_motion_of_a_batch_on_the_quartic_fits_to_the_bit():
    # The screen fits the rotations itself, a chunk of knots at a time and each motion on its
    # own; motions that pass keep fits equal to those of estimation='quartic'.
    rng = np.random.default_rng(2)
    quat, pos = rotation_walk(rng, 90)
    keyframes = [paper_example.keyframes(h) for h in (1 / 32, 1.0, 1 / 8)]
    entries = [(c, q, times) for times, c, q, _ in keyframes]
    entries.insert(2, (pos, quat, None))
    chosen = [{'quartic'}, {'spline'}, {'spline'}, {'quartic'}]
    together = sample_motions(entries, 3)
    for (c, q, times), sampled, estimation in zip(entries, together, chosen):
        assert set(sampled.report.estimation) == estimation
        alone = interpolate_motion(c, q, times=times, estimation=estimation.pop())
        u, positions, quat_xyzw = alone.sample(3)
        assert np.array_equal(sampled.positions, positions)
        assert np.array_equal(sampled.quat_xyzw, quat_xyzw)
