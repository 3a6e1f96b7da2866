"""
A TF chain as motions in time: its dynamic edges' motions intersected, then composed.

Every dynamic edge of the chain is a stream of its own (:mod:`.timeline`: its
duplicates, conflicts and gaps), split into motions. A chain motion is a stretch of time in
which every dynamic edge lies within one of its motions: an intersection of one motion of each
edge, longer than an instant. Outside them (before, after, or in any edge's gap) the chain
has no pose.

:class:`ChainTimes` gives the chain motions the stamps the plans of :mod:`.plans` read:
each one's default stamps are the keyframe stamps of its fastest edge (the one with most
keyframes within it) and its two ends, so that ``--samples-per-segment`` divides the
intervals of the fastest edge; its first stamp anchors the ``--rate`` grid.
:class:`ChainMotion` evaluates the edges' motions at the same parameters and composes them
with ``tf_tree.compose`` (and ``compose_kinematics`` for the outputs with velocities).
"""

from dataclasses import dataclass

import numpy as np

from .tf_tree import compose
from .tf_tree import compose_kinematics
from .tf_tree import Transforms


@dataclass(frozen=True, eq=False)
class ChainTimes:
    """
    The chain motions of a TF chain, with their default stamps.

    Attributes
    ----------
    stamps_ns : ndarray of int64, shape (K,)
        The default stamps of every chain motion, one after the other.
    starts, stops : ndarray of int64, shape (P,)
        Stamps ``starts[p]:stops[p]`` are chain motion ``p``'s (at least two each); its first
        and last are its ends.
    members : ndarray of int64, shape (P, E)
        The motion of every dynamic edge (its index in that edge's timeline) in each chain
        motion.

    """

    stamps_ns: np.ndarray
    starts: np.ndarray
    stops: np.ndarray
    members: np.ndarray

    @property
    def anchor_ns(self):
        """Return the first chain motion's start: second 0 of the knots (0 if none)."""
        return int(self.stamps_ns[0]) if len(self.stamps_ns) else 0


def _intersect(first, last, members, timeline):
    """Intersect intervals ``[first, last]`` (with their members) with a timeline's motions."""
    other_first = timeline.stamps_ns[timeline.starts]
    other_last = timeline.stamps_ns[timeline.stops - 1]
    lo = np.maximum(first[:, None], other_first[None, :])
    hi = np.minimum(last[:, None], other_last[None, :])
    # Both lists are sorted and disjoint: the pairs in row-major order are sorted in time.
    rows, columns = np.nonzero(lo < hi)
    return (lo[rows, columns], hi[rows, columns],
            np.concatenate([members[rows], columns[:, None]], axis=1))


def chain_times(timelines):
    """
    Return the chain motions of the dynamic edges' timelines.

    Parameters
    ----------
    timelines : sequence of Timeline
        One per dynamic edge, in chain order (at least one).

    Returns
    -------
    ChainTimes

    """
    head = timelines[0]
    first, last = head.stamps_ns[head.starts], head.stamps_ns[head.stops - 1]
    members = np.arange(len(first), dtype=np.int64)[:, None]
    for timeline in timelines[1:]:
        first, last, members = _intersect(first, last, members, timeline)
    runs = []
    # One pass per chain motion (runs between gaps), not per keyframe.
    for lo, hi in zip(first.tolist(), last.tolist()):
        inside = [timeline.stamps_ns[np.searchsorted(timeline.stamps_ns, lo, 'right'):
                                     np.searchsorted(timeline.stamps_ns, hi, 'left')]
                  for timeline in timelines]
        fastest = max(range(len(inside)), key=lambda e: (len(inside[e]), -e))
        runs.append(np.concatenate([[lo], inside[fastest], [hi]]).astype(np.int64))
    sizes = np.array([len(run) for run in runs], dtype=np.int64)
    stops = np.cumsum(sizes)
    return ChainTimes(stamps_ns=np.concatenate(runs) if runs else np.zeros(0, np.int64),
                      starts=stops - sizes, stops=stops,
                      members=members.astype(np.int64).reshape(len(first), len(timelines)))


@dataclass(frozen=True, eq=False)
class ChainMotion:
    """
    The pose of a chain's child in its parent over one chain motion.

    Attributes
    ----------
    chain : TfChain
    motions : tuple of SplineMotion
        One per dynamic edge, in ``chain.dynamic_edges`` order, with knots on one clock.

    """

    chain: object
    motions: tuple

    def _edge_poses(self, u):
        return [Transforms(*motion.evaluate(u)) for motion in self.motions]

    def evaluate(self, u):
        """
        Return the composed poses at parameters ``u (M,)``: positions (M, 3), quat_xyzw (M, 4).

        ``u`` lies within every edge's motion.
        """
        composed = compose(self.chain, self._edge_poses(u))
        return composed.translations, composed.quat_xyzw

    def kinematics(self, u):
        """Return the composed velocities and accelerations at ``u`` (ChainKinematics)."""
        return compose_kinematics(self.chain, self._edge_poses(u),
                                  [motion.kinematics(u) for motion in self.motions])[1]
