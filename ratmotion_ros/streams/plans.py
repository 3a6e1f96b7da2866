"""
Where a stream's motions are sampled: the output stamps, per motion, in chunks.

Three plans, each giving the sample count of every motion before anything is computed, and
the stamps of any range of a motion's samples (so that a long motion is evaluated and written
chunk by chunk, in bounded memory):

- :class:`KeyframePlan`: the keyframes' own stamps, each interval divided into
  ``samples_per_segment`` equal steps (rounded to the nanosecond); every keyframe stamp is kept.
- :class:`RatePlan`: ``rate_hz`` samples a second on the absolute grid, the multiples of
  the period in nanoseconds, the same for every stream and in the node. A motion holds the
  grid stamps within its first and last keyframe stamps; its ends are not added.
- :class:`RequestedPlan`: given stamps (another topic's); those outside every motion, before,
  after or inside a gap, are skipped and counted.
"""

from dataclasses import dataclass

from msg_adapters.stamps import NS_PER_S
import numpy as np


def interval_steps(keyframe_ns, steps, closed):
    """
    Each interval between keyframe stamps divided into ``steps`` equal steps.

    Parameters
    ----------
    keyframe_ns : ndarray of int64, shape (K + 1,)
        Increasing keyframe stamps.
    steps : int
        Steps per interval.
    closed : bool
        Whether the last keyframe's stamp ends the stamps.

    Returns
    -------
    ndarray of int64, shape (K * steps + closed,)
        Rounded to the nanosecond; every keyframe stamp is one.

    """
    first = np.repeat(keyframe_ns[:-1], steps)
    length = np.repeat(np.diff(keyframe_ns), steps)
    stamps = first + step_offsets(np.tile(np.arange(steps), len(keyframe_ns) - 1), length,
                                  steps)
    return np.append(stamps, keyframe_ns[-1:]) if closed else stamps


def step_offsets(step, length, steps):
    """Nanoseconds from an interval's start to its step ``step`` of ``steps``, rounded."""
    return np.rint(step * length / steps).astype(np.int64)


def _ends(timeline):
    """First and last keyframe stamp of every motion."""
    return timeline.stamps_ns[timeline.starts], timeline.stamps_ns[timeline.stops - 1]


@dataclass(frozen=True, eq=False)
class KeyframePlan:
    """
    The keyframe stamps, each interval divided into ``samples_per_segment`` steps.

    Attributes
    ----------
    stamps_ns, starts, stops : ndarray of int64
        The timeline's keyframe stamps and motions (``Timeline``); not its poses.
    samples_per_segment : int
    counts : ndarray of int64, shape (P,)
        Samples of every motion: ``(keyframes - 1) * samples_per_segment + 1``.
    skipped_stamps : int
        Always 0.

    """

    stamps_ns: np.ndarray
    starts: np.ndarray
    stops: np.ndarray
    samples_per_segment: int
    counts: np.ndarray

    skipped_stamps = 0

    @classmethod
    def of(cls, timeline, samples_per_segment):
        """Return the plan of ``timeline`` with ``samples_per_segment`` steps per interval."""
        segments = timeline.stops - timeline.starts - 1
        return cls(timeline.stamps_ns, timeline.starts, timeline.stops, samples_per_segment,
                   segments * samples_per_segment + 1)

    def stamps(self, motion, lo, hi):
        """Return the stamps of samples ``lo:hi`` of ``motion``, int64 nanoseconds."""
        steps = self.samples_per_segment
        start = self.starts[motion]
        j = np.arange(lo, hi)
        # The last sample is the end of the last interval.
        segment = np.minimum(j // steps, self.stops[motion] - start - 2)
        step = j - segment * steps
        stamps = self.stamps_ns
        first = stamps[start + segment]
        length = stamps[start + segment + 1] - first
        return first + step_offsets(step, length, steps)


def grid_period_ns(rate_hz):
    """
    Return the period of the grid of ``rate_hz`` samples a second, in whole nanoseconds.

    The grid is the multiples of the period: the same absolute stamps for every stream at
    that rate, in the tool and the node. Its rate is ``1e9 / period`` exactly.

    Parameters
    ----------
    rate_hz : float
        At most 1e9 (a period of 1 ns).

    Returns
    -------
    int

    """
    return max(int(round(NS_PER_S / rate_hz)), 1)


@dataclass(frozen=True, eq=False)
class RatePlan:
    """
    The grid of ``rate_hz``: the multiples of its period in nanoseconds (``grid_period_ns``).

    Attributes
    ----------
    period_ns : int
    first_k : ndarray of int64, shape (P,)
        The first grid index within each motion.
    counts : ndarray of int64, shape (P,)
        Grid stamps within each motion (0 for a motion between two of them).
    skipped_stamps : int
        Always 0.

    """

    period_ns: int
    first_k: np.ndarray
    counts: np.ndarray

    skipped_stamps = 0

    @classmethod
    def of(cls, timeline, rate_hz):
        """Return the plan of ``timeline`` at ``rate_hz``."""
        period = grid_period_ns(rate_hz)
        first, last = _ends(timeline)
        lo = -(-first // period)
        return cls(period, lo, np.maximum(last // period - lo + 1, 0))

    def stamps(self, motion, lo, hi):
        """Return the stamps of samples ``lo:hi`` of ``motion``, int64 nanoseconds."""
        return (self.first_k[motion] + np.arange(lo, hi, dtype=np.int64)) * self.period_ns


@dataclass(frozen=True, eq=False)
class RequestedPlan:
    """
    Given stamps, each in the motion that spans it.

    Attributes
    ----------
    requested : ndarray of int64, shape (R,)
        The stamps, sorted.
    firsts : ndarray of int64, shape (P,)
        Index of each motion's first stamp in ``requested``.
    counts : ndarray of int64, shape (P,)
        The stamps within each motion's first and last keyframe stamps.
    skipped_stamps : int
        Stamps within no motion.

    """

    requested: np.ndarray
    firsts: np.ndarray
    counts: np.ndarray
    skipped_stamps: int

    @classmethod
    def of(cls, timeline, requested):
        """Return the plan of ``timeline`` at the sorted stamps ``requested``."""
        first, last = _ends(timeline)
        lo = np.searchsorted(requested, first, side='left')
        counts = np.searchsorted(requested, last, side='right') - lo
        return cls(requested, lo.astype(np.int64), counts.astype(np.int64),
                   int(len(requested) - counts.sum()))

    def stamps(self, motion, lo, hi):
        """Return the stamps of samples ``lo:hi`` of ``motion``, int64 nanoseconds."""
        first = self.firsts[motion]
        return self.requested[first + lo:first + hi]
