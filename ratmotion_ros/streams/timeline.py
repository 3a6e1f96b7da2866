"""
Stamped poses into motions: sorted by stamp, repeated stamps resolved, split at gaps.

A stamp that several poses share keeps one of them when they are all the same pose (the others
are duplicates, dropped: the same transform recorded twice) and none when they differ (a
conflict: no pose at that stamp can be trusted). Stamps closer together than a motion can
separate (the core's rule, :func:`ratmotion_ros.core.validation.short_gaps`, a few
microseconds at most at the usual rates) count as one stamp, the first of them: one such pair
would otherwise make its whole motion unusable. The stamps left increase strictly; wherever
two follow each other more than ``max_gap_ns`` apart, the stream is split, and each run of at
least two poses is one motion. Nothing is interpolated across a gap, and a run of a single pose
cannot be interpolated at all: it is counted, not served.
"""

from dataclasses import dataclass

from msg_adapters.stamps import seconds_after
import numpy as np

from ..core.constants import MIN_GAP_RATIO
from ..core.constants import MIN_TIME_GAP
from ..core.validation import short_gaps


@dataclass(frozen=True, eq=False)
class Timeline:
    """
    The keyframes of a stream, in time, and the motions they form.

    Attributes
    ----------
    stamps_ns : ndarray of int64, shape (K,)
        Strictly increasing stamps of the keyframes kept.
    positions : ndarray, shape (K, 3)
    quat_xyzw : ndarray, shape (K, 4)
    message_indices : ndarray of int64, shape (K,)
        The message of every keyframe, among the topic's messages.
    starts, stops : ndarray of int64, shape (P,)
        Keyframes ``starts[p]:stops[p]`` form motion ``p`` (at least two each).
    duplicates : int
        Poses dropped because an equal pose has the same stamp (or one too close to tell apart).
    conflict_stamps : int
        Stamps (or runs of stamps too close to tell apart) dropped because their poses differ.
    conflict_poses : int
        Poses at those stamps.
    gaps : int
        Intervals between consecutive stamps longer than the largest gap.
    single_poses : int
        Runs of a single keyframe between gaps, not served.

    """

    stamps_ns: np.ndarray
    positions: np.ndarray
    quat_xyzw: np.ndarray
    message_indices: np.ndarray
    starts: np.ndarray
    stops: np.ndarray
    duplicates: int
    conflict_stamps: int
    conflict_poses: int
    gaps: int
    single_poses: int

    @property
    def anchor_ns(self):
        """Return the stream's first stamp: second 0 of every motion's knots (0 if empty)."""
        return int(self.stamps_ns[0]) if len(self.stamps_ns) else 0


def same_pose(positions, quat_xyzw, first):
    """
    Whether every row is the pose of row ``first[m]`` (``q`` and ``-q`` alike).

    Parameters
    ----------
    positions : ndarray, shape (M, 3)
        Positions.
    quat_xyzw : ndarray, shape (M, 4)
        Rotations.
    first : ndarray of int, shape (M,)
        The row each row is compared with.

    Returns
    -------
    ndarray of bool, shape (M,)

    """
    same_position = np.all(positions == positions[first], axis=1)
    q, q_first = quat_xyzw, quat_xyzw[first]
    return same_position & (np.all(q == q_first, axis=1) | np.all(q == -q_first, axis=1))


def inseparable(distinct_ns, max_gap_ns, anchor_ns):
    """
    Whether each of the strictly increasing stamps is too close to the one before it.

    The core's rule (``validation.short_gaps``) within the runs that the gaps longer than
    ``max_gap_ns`` leave. The rule for a stamp reads the ``GAP_NEIGHBOURS + 1`` stamps before
    it and the ``GAP_NEIGHBOURS`` after it in its run.

    Parameters
    ----------
    distinct_ns : ndarray of int64, shape (D,)
        Strictly increasing stamps, at least one.
    max_gap_ns : int
        The longest interval inside a run.
    anchor_ns : int
        Second 0 of the rule's knots.

    Returns
    -------
    too_close : ndarray of bool, shape (D - 1,)
        For stamps ``1 .. D - 1``; False for the first stamp of a run.
    run : ndarray of int, shape (D,)
        The run of every stamp, from 0.

    """
    gaps = np.diff(distinct_ns)
    run = np.concatenate([[0], np.cumsum(gaps > max_gap_ns)])
    knots = seconds_after(anchor_ns, distinct_ns)
    if len(gaps) and np.diff(knots).min() >= max(MIN_TIME_GAP,
                                                 MIN_GAP_RATIO * (knots[-1] - knots[0])):
        # No gap is shorter than the rule's bound on any span of the stamps: none is too
        # close (the usual case, decided without the spans).
        return np.zeros(len(gaps), bool), run
    bounds = np.flatnonzero(np.diff(run, prepend=-1, append=run[-1] + 1))
    first, last = bounds[:-1][run], bounds[1:][run] - 1
    too_close = short_gaps(knots, first, last)
    return too_close & (run[1:] == run[:-1]), run


def timeline(stamps_ns, positions, quat_xyzw, message_indices, max_gap_ns):
    """
    Sort stamped poses, resolve repeated stamps and split the stream at its gaps.

    Parameters
    ----------
    stamps_ns : ndarray of int64, shape (M,)
        Stamps of the poses, in any order.
    positions : ndarray, shape (M, 3)
        Their positions.
    quat_xyzw : ndarray, shape (M, 4)
        Their rotations.
    message_indices : ndarray of int64, shape (M,)
        The message of every pose.
    max_gap_ns : int
        The longest interval inside a motion, in nanoseconds.

    Returns
    -------
    Timeline

    """
    order = np.argsort(stamps_ns, kind='stable')
    stamps, positions, quat_xyzw = stamps_ns[order], positions[order], quat_xyzw[order]
    indices = message_indices[order]
    count = len(stamps)
    starts_stamp = np.ones(count, bool)
    starts_stamp[1:] = stamps[1:] != stamps[:-1]
    if count:
        distinct = stamps[starts_stamp]
        starts_stamp[np.flatnonzero(starts_stamp)[1:]] = ~inseparable(distinct, max_gap_ns,
                                                                      int(distinct[0]))[0]
    group_first = np.maximum.accumulate(np.where(starts_stamp, np.arange(count), 0))
    same = same_pose(positions, quat_xyzw, group_first)
    group_starts = np.flatnonzero(starts_stamp)
    conflict = np.logical_or.reduceat(~same, group_starts) if count else np.zeros(0, bool)
    group_sizes = np.diff(np.append(group_starts, count))
    in_conflict = np.repeat(conflict, group_sizes)
    keep = starts_stamp & ~in_conflict
    stamps, positions, quat_xyzw = stamps[keep], positions[keep], quat_xyzw[keep]
    indices = indices[keep]
    # Runs between gaps: [run_starts[r], run_stops[r]).
    gap = np.diff(stamps) > max_gap_ns
    run_starts = np.concatenate([[0], np.flatnonzero(gap) + 1]) if len(stamps) else \
        np.zeros(0, np.int64)
    run_stops = np.append(run_starts[1:], len(stamps))
    longer = run_stops - run_starts >= 2
    return Timeline(stamps_ns=stamps, positions=positions, quat_xyzw=quat_xyzw,
                    message_indices=indices, starts=run_starts[longer].astype(np.int64),
                    stops=run_stops[longer].astype(np.int64),
                    duplicates=int(np.count_nonzero(~starts_stamp & ~in_conflict)),
                    conflict_stamps=int(np.count_nonzero(conflict)),
                    conflict_poses=int(group_sizes[conflict].sum()),
                    gaps=int(np.count_nonzero(gap)),
                    single_poses=int(np.count_nonzero(~longer)))
