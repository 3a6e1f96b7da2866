"""
Many independent motions solved in one pass: ``interpolate_motions`` and ``sample_motions``.

The entries are validated as one array and stored one after the other in one knot sequence,
each shifted to begin one unit after the previous one ends; the segments that bridge two
entries are solved as degenerate, so that no condition of theirs changes the data of either,
and are dropped. For the short keyframe sequences of bag messages this is many times faster
than one ``interpolate_motion`` call each, and the motions are the same.
"""

from dataclasses import dataclass

import numpy as np

from .c2_quintic import build_c2
from .errors import MotionInputError
from .g2_scheme import build_g2
from .interpolate import ambiguity_warnings, complete_knot_data
from .interpolate import AMBIGUOUS_DOT, interpolate_motion, MIN_QUAT_NORM
from .interpolate import no_perturbations
from .interpolate import prepare_motion, PreparedMotion, SCHEMES
from .keyframes import aligned_keyframes
from .quaternion import wxyz_to_xyzw
from .spline_motion import MotionReport, sample_parameters, sample_poses
from .spline_motion import samples_per_segment_checked, SplineMotion


@dataclass(frozen=True)
class SampledMotion:
    """
    The dense samples of one motion, as ``SplineMotion.sample`` gives them, and its report.

    Attributes
    ----------
    u : ndarray, shape (M,)
    positions : ndarray, shape (M, 3)
    quat_xyzw : ndarray, shape (M, 4)
    report : MotionReport

    """

    u: np.ndarray
    positions: np.ndarray
    quat_xyzw: np.ndarray
    report: MotionReport


def interpolate_motions(keyframes, *, scheme='g2'):
    """
    Many independent motions at once, from keyframes alone.

    All valid entries are estimated and solved in one vectorised pass, which is much faster
    than one ``interpolate_motion`` call each for many short keyframe sequences (e.g. the
    messages of a bag); the motions are the same.

    Parameters
    ----------
    keyframes : sequence of tuple
        ``(positions (N_i + 1, 3), quat_xyzw (N_i + 1, 4), times (N_i + 1,) or None)`` per
        motion, as for ``interpolate_motion``.
    scheme : str
        One of ``SCHEMES`` for every motion (``'g1'`` is solved entry by entry).

    Returns
    -------
    list
        Per entry, its ``SplineMotion``, or the ``MotionInputError`` that
        ``interpolate_motion`` raises for it.

    Raises
    ------
    MotionInputError
        For an unknown scheme.

    """
    if scheme == 'g1':
        return [_one(entry, scheme) for entry in keyframes]
    results, joint = _solve_joint(keyframes, scheme)
    if joint is not None:
        for i, start, size, prep in joint.entries():
            results[i] = SplineMotion.from_part(
                joint.knot_data, joint.groups, joint.table, joint.perturbations, start, size,
                prep.knots, prep.warnings)
    return results


def sample_motions(keyframes, samples_per_segment, *, scheme='g2'):
    """
    Dense samples of many independent motions, from keyframes alone.

    Equals ``interpolate_motion(...).sample(samples_per_segment)`` entry by entry (within
    rounding), but solves and samples all entries together and builds no ``SplineMotion``:
    the fastest way through the messages of a bag.

    Parameters
    ----------
    keyframes : sequence of tuple
        As for ``interpolate_motions``.
    samples_per_segment : int
        At least 1, as for ``SplineMotion.sample``.
    scheme : str
        One of ``SCHEMES`` for every motion (``'g1'`` is solved entry by entry).

    Returns
    -------
    list
        Per entry, its ``SampledMotion``, or the ``MotionInputError`` that
        ``interpolate_motion`` raises for it.

    Raises
    ------
    MotionInputError
        For an unknown scheme or a bad ``samples_per_segment``.

    """
    k = samples_per_segment_checked(samples_per_segment)
    if scheme == 'g1':
        return [_sampled(motion, k) if isinstance(motion, SplineMotion) else motion
                for motion in (_one(entry, scheme) for entry in keyframes)]
    results, joint = _solve_joint(keyframes, scheme)
    if joint is None:
        return results
    poses = sample_poses(joint.groups, len(joint.table), k)
    u = sample_parameters(joint.own_knots, k)
    # Each motion ends on its last keyframe exactly, as ``SplineMotion.sample`` does; that row
    # is the first sample of the bridge that follows.
    ends = joint.starts + joint.sizes - 1
    poses[ends * k, :3] = joint.knot_data.c[ends]
    poses[ends * k, 3:] = wxyz_to_xyzw(joint.knot_data.q[ends])
    reason = joint.table.fallback_reason
    perturbed = _by_entry(joint.perturbations.knots, joint.starts, ends + 1)
    fallback = _by_entry(np.flatnonzero(reason != ''), joint.starts, ends)
    shape = _by_entry(np.flatnonzero(reason == 'shape'), joint.starts, ends)
    for e, (i, start, size, prep) in enumerate(joint.entries()):
        rows = slice(start * k, (start + size - 1) * k + 1)
        report = MotionReport(perturbed_knots=perturbed[e], fallback_segments=fallback[e],
                              shape_guard_segments=shape[e], warnings=tuple(prep.warnings))
        results[i] = SampledMotion(u=u[rows], positions=poses[rows, :3],
                                   quat_xyzw=poses[rows, 3:], report=report)
    return results


def _one(entry, scheme):
    """``interpolate_motion`` of one entry, or the input error it raises."""
    positions, quat_xyzw, times = entry
    try:
        return interpolate_motion(positions, quat_xyzw, times=times, scheme=scheme)
    except MotionInputError as exc:
        return exc


def _sampled(motion, k):
    u, positions, quat_xyzw = motion.sample(k)
    return SampledMotion(u=u, positions=positions, quat_xyzw=quat_xyzw, report=motion.report)


def _by_entry(sorted_index, lo, hi):
    """Per entry ``e``, the values of ``sorted_index`` in ``[lo[e], hi[e])`` minus ``lo[e]``."""
    a, b = np.searchsorted(sorted_index, lo), np.searchsorted(sorted_index, hi)
    # Most entries have none: their empty slices need no arithmetic.
    return [sorted_index[x:y] - low if y > x else sorted_index[x:y]
            for x, y, low in zip(a.tolist(), b.tolist(), lo.tolist())]


@dataclass(frozen=True)
class _Joint:
    """The valid entries' joint solution and where each entry lies in it."""

    index: list
    prepared: list
    starts: np.ndarray
    sizes: np.ndarray
    own_knots: np.ndarray
    knot_data: object
    groups: tuple
    table: object
    perturbations: object

    def entries(self):
        """Yield ``(entry index, first knot, number of knots, PreparedMotion)``."""
        return zip(self.index, self.starts.tolist(), self.sizes.tolist(), self.prepared)


def _solve_joint(keyframes, scheme):
    """Per-entry errors (None where valid) and the joint solution of the valid entries."""
    if scheme not in SCHEMES:
        raise MotionInputError(f'scheme must be one of {SCHEMES}, got {scheme!r}')
    results, index, prepared = _prepare_all(keyframes, scheme)
    if not prepared:
        return results, None
    sizes = np.array([len(prep.knots) for prep in prepared])
    starts = np.concatenate([[0], np.cumsum(sizes)[:-1]])
    own_knots = np.concatenate([prep.knots for prep in prepared])
    # Each motion shifted to begin one unit after the previous one ends.
    first, last = own_knots[starts], own_knots[starts + sizes - 1]
    shift = np.concatenate([[0.0], np.cumsum(last - first + 1.0)[:-1]])
    joined = PreparedMotion(
        knots=own_knots - np.repeat(first - shift, sizes),
        positions=np.concatenate([prep.positions for prep in prepared]),
        q=np.concatenate([prep.q for prep in prepared]),
        t=None, f=None, u=None, v=None, warnings=[], scheme=scheme, g1_phi=None,
        g1_inserted=None)
    bridges = np.zeros(len(joined.knots) - 1, dtype=bool)
    bridges[starts[1:] - 1] = True
    knot_data = complete_knot_data(joined, starts)
    if scheme == 'g2':
        groups, table, knot_data, perturbations = build_g2(knot_data, bridges)
    else:
        groups, table = build_c2(knot_data)
        perturbations = no_perturbations()
    return results, _Joint(index=index, prepared=prepared, starts=starts, sizes=sizes,
                           own_knots=own_knots, knot_data=knot_data, groups=groups,
                           table=table, perturbations=perturbations)


def _prepare_all(keyframes, scheme):
    """
    Validate every entry: errors by entry, and the valid entries' indices and preparations.

    Entries of float arrays of consistent shapes are checked together, as one array; the
    others, and those that fail a check, go through ``prepare_motion``, so that each error is
    the one ``interpolate_motion`` raises.
    """
    results = [None] * len(keyframes)
    plain = [i for i, entry in enumerate(keyframes) if _plain(*entry)]
    together = dict(zip(plain, _check_together([keyframes[i] for i in plain], scheme)))
    index, prepared = [], []
    for i, entry in enumerate(keyframes):
        prep = together.get(i)
        if prep is None:
            try:
                prep = prepare_motion(*entry, scheme)
            except MotionInputError as exc:
                results[i] = exc
                continue
        index.append(i)
        prepared.append(prep)
    return results, index, prepared


def _plain(positions, quat_xyzw, times):
    """Whether an entry is made of float arrays of consistent shapes, at least 2 keyframes."""
    if not (isinstance(positions, np.ndarray) and positions.dtype == np.float64
            and isinstance(quat_xyzw, np.ndarray) and quat_xyzw.dtype == np.float64
            and (times is None or isinstance(times, np.ndarray) and times.dtype == np.float64)):
        return False
    n = len(positions)
    return (n >= 2 and positions.shape == (n, 3) and quat_xyzw.shape == (n, 4)
            and (times is None or times.shape == (n,)))


def _check_together(entries, scheme):
    """
    ``prepare_motion`` of plain entries as one array: per entry its result, or None.

    None marks an entry that fails a check (``prepare_motion`` then says which); the others
    get the values ``prepare_motion`` computes, row for row, from the same pass
    (``keyframes.aligned_keyframes``).
    """
    if not entries:
        return []
    sizes = np.array([len(positions) for positions, _, _ in entries])
    starts = np.concatenate([[0], np.cumsum(sizes)[:-1]])
    positions = np.ascontiguousarray(np.concatenate([positions for positions, _, _ in entries]))
    quat_xyzw = np.ascontiguousarray(np.concatenate([quat_xyzw for _, quat_xyzw, _ in entries]))
    if all(times is None for _, _, times in entries):
        # Knots 0..N of every entry at once: the row number minus the entry's first row.
        knots = (np.arange(len(positions)) - np.repeat(starts, sizes)).astype(float)
    else:
        knots = np.concatenate([np.arange(n, dtype=float) if times is None else times
                                for (_, _, times), n in zip(entries, sizes)])
    aligned = aligned_keyframes(positions, quat_xyzw, knots, starts, MIN_QUAT_NORM,
                                AMBIGUOUS_DOT)
    prepared = []
    for start, size, bad, ambiguous in zip(starts.tolist(), sizes.tolist(),
                                           aligned.bad.tolist(), aligned.ambiguous.tolist()):
        if bad:
            prepared.append(None)
            continue
        rows = slice(start, start + size)
        warnings = ambiguity_warnings(aligned.dots[start:start + size - 1]) if ambiguous \
            else []
        prepared.append(PreparedMotion(knots=knots[rows], positions=positions[rows],
                                       q=aligned.q[rows], t=None, f=None, u=None, v=None,
                                       warnings=warnings, scheme=scheme, g1_phi=None,
                                       g1_inserted=None))
    return prepared
