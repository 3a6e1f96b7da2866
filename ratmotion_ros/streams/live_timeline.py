"""
Stamped poses into keyframes as they arrive: the timeline's rules, applied in arrival order.

A live stream cannot be sorted. A pose whose stamp is earlier than one already received goes
backwards: it is dropped and counted. Otherwise the rules are those of :mod:`.timeline`, by
the same functions: the poses at one stamp are duplicates (one is kept) or a conflict (none
is), and stamps too close to tell apart count as one, the first of them
(``timeline.inseparable``). That last rule reads the ``GAP_NEIGHBOURS`` stamps after a
stamp, so a stamp's fate is decided once they have arrived (or a gap or the end of the
stream has closed its run); its keyframe is then final. Only the few stamps still undecided
are held, one row each, with the count of their poses and whether those all agree: work per
pose does not grow with the stream.

What becomes of the keyframes, motions split at gaps, is :mod:`.live_motion`'s;
:attr:`LiveTimeline.horizon_ns` tells it the earliest stamp a keyframe still to come can have.
"""

from dataclasses import dataclass

import numpy as np

from .timeline import inseparable
from .timeline import same_pose
from ..core.constants import GAP_NEIGHBOURS

# Stamps before an undecided one that the rule reads: the context kept of the decided ones.
_CONTEXT = GAP_NEIGHBOURS + 1


@dataclass(frozen=True, eq=False)
class Keyframes:
    """
    Keyframes made final by one step of a :class:`LiveTimeline`, in time order.

    Attributes
    ----------
    stamps_ns : ndarray of int64, shape (K,)
        Strictly increasing, and later than every keyframe before.
    positions : ndarray, shape (K, 3)
    quat_xyzw : ndarray, shape (K, 4)
    message_indices : ndarray of int64, shape (K,)

    """

    stamps_ns: np.ndarray
    positions: np.ndarray
    quat_xyzw: np.ndarray
    message_indices: np.ndarray


@dataclass
class TimelineCounts:
    """
    What a :class:`LiveTimeline` has dropped so far.

    Attributes
    ----------
    backwards : int
        Poses whose stamp is earlier than one received before.
    duplicates : int
        Poses dropped because an equal pose has the same stamp (or one too close to tell
        apart).
    conflict_stamps : int
        Stamps (or runs of stamps too close to tell apart) dropped because their poses differ.
    conflict_poses : int
        Poses at those stamps.

    """

    backwards: int = 0
    duplicates: int = 0
    conflict_stamps: int = 0
    conflict_poses: int = 0


def _empty():
    return (np.zeros(0, np.int64), np.zeros((0, 3)), np.zeros((0, 4)), np.zeros(0, np.int64),
            np.zeros(0, np.int64), np.zeros(0, bool))


class LiveTimeline:
    """
    The keyframes of one stream (or one TF edge), made final as its poses arrive.

    Parameters
    ----------
    max_gap_ns : int
        The longest interval inside a motion, in nanoseconds.

    Attributes
    ----------
    counts : TimelineCounts
    horizon_ns : int or None
        No keyframe still to come is earlier: the first undecided stamp (after
        :meth:`close`, the stamp after the latest pose); None before any pose.

    """

    def __init__(self, max_gap_ns):
        self._max_gap_ns = max_gap_ns
        self.counts = TimelineCounts()
        self._latest_ns = None
        self._closed = False
        self._anchor_ns = None
        # Decided stamps just before the undecided ones, in the same run: what the rule reads.
        self._context = np.zeros(0, np.int64)
        # Undecided stamps: stamp, first row's pose and message, poses, whether all agree.
        (self._stamps, self._positions, self._quat, self._indices, self._poses,
         self._agree) = _empty()

    @property
    def horizon_ns(self):
        """Return the earliest stamp a keyframe still to come can have (None: no pose yet)."""
        if len(self._stamps):
            return int(self._stamps[0])
        return None if self._latest_ns is None else self._latest_ns + 1

    def push(self, stamps_ns, positions, quat_xyzw, message_indices):
        """
        Take poses in arrival order; return the keyframes this makes final.

        Parameters
        ----------
        stamps_ns : ndarray of int64, shape (M,)
            Non-negative stamps, in arrival order.
        positions : ndarray, shape (M, 3)
            Positions.
        quat_xyzw : ndarray, shape (M, 4)
            Rotations; poses that pass the core's pose rules (``validation.pose_faults``).
        message_indices : ndarray of int64, shape (M,)
            The message of every pose.

        Returns
        -------
        Keyframes

        """
        if len(stamps_ns):
            self._take(stamps_ns, positions, quat_xyzw, message_indices)
        return self._decide(closed=False)

    def close(self):
        """
        Decide every stamp held, as at the end of the stream; return the keyframes final.

        Poses may follow: each must be later than every pose before (an equal stamp goes
        backwards, its group being decided).

        Returns
        -------
        Keyframes

        """
        kept = self._decide(closed=True)
        self._closed = True
        return kept

    def _take(self, stamps_ns, positions, quat_xyzw, message_indices):
        latest = stamps_ns[0] if self._latest_ns is None else self._latest_ns
        if self._closed:
            latest += 1
        before = np.maximum.accumulate(np.concatenate([[latest], stamps_ns]))[:-1]
        forward = stamps_ns >= before
        self.counts.backwards += int(len(stamps_ns) - np.count_nonzero(forward))
        if not forward.any():
            return
        stamps, positions = stamps_ns[forward], positions[forward]
        quat, indices = quat_xyzw[forward], message_indices[forward]
        self._latest_ns = int(stamps[-1])
        self._closed = False
        if self._anchor_ns is None:
            self._anchor_ns = int(stamps[0])
        # The rows of one stamp: each compared with the first, which stands for them.
        new = np.ones(len(stamps), bool)
        new[1:] = stamps[1:] != stamps[:-1]
        firsts = np.flatnonzero(new)
        group_first = np.repeat(firsts, np.diff(np.append(firsts, len(stamps))))
        agree = np.logical_and.reduceat(same_pose(positions, quat, group_first), firsts)
        poses = np.diff(np.append(firsts, len(stamps)))
        if len(self._stamps) and stamps[0] == self._stamps[-1]:
            # More poses at the newest undecided stamp.
            joined = np.concatenate([self._positions[-1:], positions[:1]])
            same = same_pose(joined, np.concatenate([self._quat[-1:], quat[:1]]),
                             np.zeros(2, np.intp))[1]
            self._agree[-1] &= bool(agree[0] and same)
            self._poses[-1] += int(poses[0])
            firsts, agree, poses = firsts[1:], agree[1:], poses[1:]
        self._stamps = np.concatenate([self._stamps, stamps[firsts]])
        self._positions = np.concatenate([self._positions, positions[firsts]])
        self._quat = np.concatenate([self._quat, quat[firsts]])
        self._indices = np.concatenate([self._indices, indices[firsts]])
        self._poses = np.concatenate([self._poses, poses])
        self._agree = np.concatenate([self._agree, agree])

    def _decide(self, closed):
        """Resolve the stamps whose fate is known; keep the others."""
        count = len(self._stamps)
        if not count:
            return Keyframes(*_empty()[:4])
        stamps = np.concatenate([self._context, self._stamps])
        too_close, run = inseparable(stamps, self._max_gap_ns, self._anchor_ns)
        skip = len(self._context)
        # Whether each undecided stamp starts a group of stamps that count as one (the first
        # does: the group before it was final). Its fate is known once the stamps the rule
        # reads after it are in, or its run has ended; the first stamp of a run starts a
        # group whatever follows.
        starts = np.concatenate([[True], ~too_close[skip:]])
        group_starts = np.flatnonzero(starts)
        if closed:
            end = count
        else:
            own_run = run[skip:]
            last_of_run = np.searchsorted(run, own_run, side='right') - 1
            run_first = np.concatenate([[True], run[1:] != run[:-1]])[skip:]
            known = ((np.arange(skip, len(stamps)) + GAP_NEIGHBOURS <= last_of_run)
                     | (own_run < run[-1]) | run_first)
            # A group is final once the next group's start is known: the groups before the
            # last start ahead of the first stamp not known.
            unknown = np.flatnonzero(~known)
            ahead = group_starts[group_starts < (unknown[0] if len(unknown) else count)]
            end = int(ahead[-1]) if len(ahead) else 0
        kept = self._resolve(group_starts[group_starts < end], end)
        self._keep(stamps, run, skip, end, closed)
        return kept

    def _resolve(self, group_starts, end):
        """Resolve the groups starting at ``group_starts`` (ending at ``end``): keyframes."""
        if not len(group_starts):
            return Keyframes(*_empty()[:4])
        first = np.repeat(group_starts, np.diff(np.append(group_starts, end)))
        agree = same_pose(self._positions[:end], self._quat[:end], first) & self._agree[:end]
        agree = np.logical_and.reduceat(agree, group_starts)
        poses = np.add.reduceat(self._poses[:end], group_starts)
        counts = self.counts
        counts.duplicates += int((poses[agree] - 1).sum())
        counts.conflict_stamps += int(np.count_nonzero(~agree))
        counts.conflict_poses += int(poses[~agree].sum())
        rows = group_starts[agree]
        return Keyframes(self._stamps[rows], self._positions[rows], self._quat[rows],
                         self._indices[rows])

    def _keep(self, stamps, run, skip, end, closed):
        """Keep the undecided stamps from ``end`` on, and the context the rule reads."""
        if closed:
            self._context = np.zeros(0, np.int64)
            (self._stamps, self._positions, self._quat, self._indices, self._poses,
             self._agree) = _empty()
            return
        position = skip + end
        context = stamps[max(position - _CONTEXT, 0):position]
        self._context = context[run[max(position - _CONTEXT, 0):position] == run[position]]
        for name in ('_stamps', '_positions', '_quat', '_indices', '_poses', '_agree'):
            setattr(self, name, getattr(self, name)[end:])
