"""
Keyframes into segments as they become final: fixed-lag estimation, each segment built once.

The keyframes of a stream (:mod:`.live_timeline`) form motions split at gaps longer than
``max_gap_ns``, as in the tool's timeline. Within a motion:

- the Hermite data of keyframe ``k`` are estimated from the keyframes ``k - lookahead ..
  k + lookahead`` of its motion (fewer at its ends), by the core's estimation on that window
  alone, and frozen once keyframe ``k + lookahead`` is final or the motion has ended;
- segment ``j`` is built once the data of keyframes ``j + 1 + HALO`` are frozen (or the
  motion has ended), on the data of the ``HALO`` keyframes on either side of it, and never
  again: as ``core.pieces`` builds a long motion piece by piece, its segments are those of the
  build of all the frozen data, whichever keyframes arrive together.

The output is then C2 in time across segments built at different steps, and the same for
any grouping of the input into steps. ``'auto'`` estimation, which chooses per whole motion,
is the spline estimation here: a window is no whole motion.

Work per keyframe is bounded: the keyframes kept are those the windows and builds to come
read. :class:`SegmentHistory` keeps the segments built last, for the stamps asked for later.
"""

from bisect import bisect_left
from bisect import bisect_right
from collections import Counter
from dataclasses import dataclass

from msg_adapters.stamps import seconds_after
import numpy as np

from ..core.estimation.pauses import same_poses
from ..core.estimation.pauses import with_pause_reasons
from ..core.estimation.stage import estimate_knot_data
from ..core.keyframes import aligned_quaternions
from ..core.keyframes import Keyframes
from ..core.knot_data import KnotData
from ..core.motion.kinematics import Kinematics
from ..core.motion.spline_motion import SplineMotion
from ..core.pieces import HALO
from ..core.schemes.stage import build_scheme
from ..core.validation import scheme_options

# Segments of the newest builds that SegmentHistory keeps for stamps asked for late.
HISTORY_SEGMENTS = 4096
# The fields of Kinematics, in its order.
_RATES = ('velocity', 'angular_velocity', 'acceleration', 'angular_acceleration')


@dataclass(frozen=True, eq=False)
class BuiltSegments:
    """
    Consecutive segments of one motion, built in one step.

    Attributes
    ----------
    motion : int
        The motion's number in its stream, from 0.
    keyframe_ns : ndarray of int64, shape (S + 1,)
        Stamps of the keyframes of the segments.
    closed : bool
        Whether the last segment is its motion's last: ``last_ns`` belongs to these
        segments (a stamp between two segments belongs to the later one).
    spline : SplineMotion
        The segments, in seconds after the stream's anchor.

    """

    motion: int
    keyframe_ns: np.ndarray
    closed: bool
    spline: object

    @property
    def first_ns(self):
        """Return the stamp of the first keyframe."""
        return int(self.keyframe_ns[0])

    @property
    def last_ns(self):
        """Return the stamp of the last keyframe."""
        return int(self.keyframe_ns[-1])

    @property
    def stop_ns(self):
        """Return the first stamp after the segments: ``last_ns``, or after it if closed."""
        return int(self.keyframe_ns[-1]) + int(self.closed)

    def covers(self, stamps_ns):
        """Whether each stamp ``(M,)`` int64 lies in these segments, ``(M,)`` bool."""
        return (stamps_ns >= self.first_ns) & (stamps_ns < self.stop_ns)


@dataclass(frozen=True)
class MotionChanges:
    """
    What the core changed in one motion of a live stream, once it has ended.

    Attributes
    ----------
    motion : int
    first_ns, last_ns : int
        Its first and last keyframe stamps.
    keyframes : int
    perturbed_knots : int
        Knots whose curvature data the G2 scheme perturbed.
    fallback_reasons : tuple of (str, int)
        Segments built by a fallback, by reason, sorted.

    """

    motion: int
    first_ns: int
    last_ns: int
    keyframes: int
    perturbed_knots: int
    fallback_reasons: tuple


@dataclass
class MotionCounts:
    """
    What a :class:`LiveFit` has made of its keyframes so far.

    Attributes
    ----------
    keyframes : int
    motions : int
        Motions of at least two keyframes that have ended.
    gaps : int
        Intervals between consecutive keyframes longer than the largest gap.
    single_poses : int
        Motions of a single keyframe, which cannot be interpolated.
    segments : int
        Segments built.
    pauses : int
        Segments whose two keyframes are the same pose: the motion holds it.

    """

    keyframes: int = 0
    motions: int = 0
    gaps: int = 0
    single_poses: int = 0
    segments: int = 0
    pauses: int = 0


def window_bounds(k, count, lookahead):
    """
    Return the keyframes ``[lo, hi)`` of the window of each keyframe ``k`` of a motion.

    Parameters
    ----------
    k : ndarray of int64, shape (W,)
        Keyframes of the motion.
    count : int
        Keyframes of the motion (so far, for a window that does not reach its end).
    lookahead : int
        Keyframes on either side.

    Returns
    -------
    lo, hi : ndarray of int64, shape (W,)

    """
    return np.maximum(k - lookahead, 0), np.minimum(k + lookahead + 1, count)


class LiveFit:
    """
    The motions of one stream (or one TF edge), their segments built as keyframes arrive.

    Parameters
    ----------
    anchor_ns : int
        Second 0 of the knots; no keyframe is earlier.
    max_gap_ns : int
        The longest interval inside a motion.
    lookahead : int
        Keyframes after (and before) each keyframe that its data are estimated from.
    scheme : str
        One of the core's ``SCHEMES``.
    estimation : str
        One of the core's ``ESTIMATIONS``; ``'auto'`` is ``'spline'``.

    Attributes
    ----------
    counts : MotionCounts

    """

    def __init__(self, anchor_ns, max_gap_ns, lookahead, scheme, estimation):
        self._anchor_ns = anchor_ns
        self._max_gap_ns = max_gap_ns
        self._lookahead = lookahead
        self._scheme = scheme
        self._estimation = 'spline' if estimation == 'auto' else estimation
        self.counts = MotionCounts()
        self._motion = -1
        self._last_ns = None
        self._changes = []
        self._start_motion()

    def _start_motion(self):
        self._motion += 1
        # Keyframes of the motion kept from number ``_offset`` on: stamps, positions,
        # rotations as given (for the sign of the next one) and aligned, the pause of each
        # pair, and the data (dc, ddc, dq, ddq) of the frozen ones.
        self._offset = 0
        self._count = 0
        self._stamps = np.zeros(0, np.int64)
        self._positions = np.zeros((0, 3))
        self._raw = np.zeros((0, 4))
        self._q = np.zeros((0, 4))
        self._sign = 1.0
        self._pause = np.zeros(0, bool)
        self._data = np.zeros((0, 14))
        self._frozen = 0
        self._built = 0
        self._perturbed = 0
        self._fallbacks = Counter()

    def take_changes(self):
        """Return the MotionChanges of the motions ended since the last call, in order."""
        changes, self._changes = self._changes, []
        return changes

    @property
    def frontier_ns(self):
        """
        Return the stamp from which segments are still to be built (None: no motion open).

        Every stamp before it that a motion covers lies in a segment built already.
        """
        if not self._count:
            return None
        return int(self._stamps[self._built - self._offset])

    def push(self, keyframes, horizon_ns):
        """
        Take the keyframes a timeline made final; return the segments they complete.

        Parameters
        ----------
        keyframes : live_timeline.Keyframes
            Later than every keyframe before.
        horizon_ns : int or None
            No keyframe still to come is earlier (None: none comes, the stream has ended).

        Returns
        -------
        list of BuiltSegments
            In time order.

        """
        stamps = keyframes.stamps_ns
        built = []
        if len(stamps):
            before = np.concatenate([[self._last_ns if self._last_ns is not None
                                      else stamps[0]], stamps[:-1]])
            begin = 0
            # Motion by motion: a gap ends one, and the keyframe after it starts the next.
            for split in np.flatnonzero(stamps - before > self._max_gap_ns).tolist():
                self._append(keyframes, begin, split)
                built += self._end()
                self.counts.gaps += 1
                begin = split
            self._append(keyframes, begin, len(stamps))
            self._last_ns = int(stamps[-1])
            self.counts.keyframes += len(stamps)
        if self._count and (horizon_ns is None
                            or horizon_ns - self._last_ns > self._max_gap_ns):
            return built + self._end()
        return built + self._advance(ended=False)

    def _append(self, keyframes, begin, end):
        """Add keyframes ``begin:end`` to the open motion."""
        if end <= begin:
            return
        positions = keyframes.positions[begin:end]
        raw = keyframes.quat_xyzw[begin:end]
        joined = self._count > 0
        # Aligned after the last keyframe as given, as one call on the whole motion would.
        aligned = aligned_quaternions(
            np.ascontiguousarray(np.concatenate([self._raw[-1:], raw]) if joined else raw),
            np.zeros(1, np.int64))
        q = self._sign * aligned.q[1:] if joined else aligned.q
        pairs = np.concatenate([self._positions[-1:], positions]) if joined else positions
        self._sign *= aligned.signs[-1]
        self._stamps = np.concatenate([self._stamps, keyframes.stamps_ns[begin:end]])
        self._positions = np.concatenate([self._positions, positions])
        self._raw = np.concatenate([self._raw, raw])
        self._q = np.concatenate([self._q, q])
        self._pause = np.concatenate([self._pause, same_poses(pairs, aligned.dots)])
        if not self._count:
            self._first_ns = int(keyframes.stamps_ns[begin])
        self._count += end - begin

    def _end(self):
        """End the open motion: build what is left of it; count it."""
        if not self._count:
            return []
        built = self._advance(ended=True)
        if self._count == 1:
            self.counts.single_poses += 1
        else:
            self.counts.motions += 1
            self._changes.append(MotionChanges(
                self._motion, self._first_ns, int(self._stamps[-1]), self._count,
                self._perturbed, tuple(sorted(self._fallbacks.items()))))
        self._start_motion()
        return built

    def _advance(self, ended):
        """Freeze the data that can be, build the segments that can be."""
        count = self._count
        limit = count if ended else count - self._lookahead
        if limit > self._frozen:
            self._freeze(limit)
        segments = count - 1 if ended else self._frozen - 1 - HALO
        built = [self._build(segments, ended)] if segments > self._built else []
        keep = max(min(self._frozen - self._lookahead, self._built - HALO), 0)
        if keep > self._offset:
            drop = keep - self._offset
            for name in ('_stamps', '_positions', '_raw', '_q', '_pause', '_data'):
                setattr(self, name, getattr(self, name)[drop:])
            self._offset = keep
        return built

    def _knots(self, rows):
        return seconds_after(self._anchor_ns, self._stamps[rows])

    def _freeze(self, limit):
        """Estimate the data of keyframes ``_frozen .. limit - 1``, each on its window."""
        k = np.arange(self._frozen, limit)
        lo, hi = window_bounds(k, self._count, self._lookahead)
        sizes = hi - lo
        starts = np.concatenate([[0], np.cumsum(sizes)[:-1]]).astype(np.int64)
        rows = np.arange(sizes.sum()) + np.repeat(lo - starts - self._offset, sizes)
        # The pause of each pair of a window; none joins two windows.
        pause = self._pause[np.minimum(rows[:-1], len(self._pause) - 1)] if len(
            self._pause) else np.zeros(len(rows) - 1, bool)
        pause = pause & (rows[1:] == rows[:-1] + 1)
        ones = np.ones(len(rows))
        windows = Keyframes(knots=self._knots(rows), positions=self._positions[rows],
                            q=self._q[rows], signs=ones, norms=ones, starts=starts,
                            pause=pause, warnings=())
        data = estimate_knot_data(windows, estimation=self._estimation)
        centre = starts + (k - lo)
        self._data = np.concatenate([self._data, np.concatenate(
            [data.dc[centre], data.ddc[centre], data.dq[centre], data.ddq[centre]], axis=1)])
        self._frozen = limit

    def _build(self, segments, ended):
        """Build segments ``_built .. segments - 1`` on the data around them."""
        first = self._built
        a = max(first - HALO, 0)
        b = min(segments + HALO, self._frozen - 1)
        rows = np.arange(a, b + 1) - self._offset
        data = self._data[rows]
        knot_data = KnotData(knots=self._knots(rows), c=self._positions[rows], dc=data[:, :3],
                             ddc=data[:, 3:6], q=self._q[rows], dq=data[:, 6:10],
                             ddq=data[:, 10:], active=np.ones(b - a, bool))
        options = scheme_options(self._scheme, None, None, b - a + 1)
        build = with_pause_reasons(build_scheme(knot_data, options),
                                   np.ones(b - a + 1, bool)).part(first - a, segments - first + 1)
        closed = ended and segments == self._count - 1
        # A chunk's last knot is the next chunk's first, unless it ends the motion.
        knots = build.perturbations.knots
        self._perturbed += int(np.count_nonzero(knots < build.pieces * (segments - first))
                               if not closed else len(knots))
        fallback = build.table.fallback_reason
        fallback = fallback[fallback != '']
        if len(fallback):
            reasons, counts = np.unique(fallback, return_counts=True)
            self._fallbacks.update(dict(zip(reasons.tolist(), counts.tolist())))
        self.counts.segments += segments - first
        self.counts.pauses += int(np.count_nonzero(self._pause[first - self._offset:
                                                               segments - self._offset]))
        self._built = segments
        keyframes = self._stamps[first - self._offset:segments + 1 - self._offset]
        return BuiltSegments(motion=self._motion, keyframe_ns=keyframes,
                             closed=closed,
                             spline=SplineMotion(build, None))


@dataclass(frozen=True, eq=False)
class HistoryPoses:
    """
    A stream's motions evaluated at some stamps.

    Attributes
    ----------
    positions : ndarray, shape (M, 3)
    quat_xyzw : ndarray, shape (M, 4)
    kinematics : Kinematics or None
    motions : ndarray of int64, shape (M,)
        The motion of every stamp (``BuiltSegments.motion``).

    """

    positions: np.ndarray
    quat_xyzw: np.ndarray
    kinematics: object
    motions: np.ndarray


class SegmentHistory:
    """
    The segments built last of a stream, to be evaluated at stamps they cover.

    Parameters
    ----------
    anchor_ns : int
        Second 0 of the segments' knots.
    max_segments : int
        Segments kept of the builds already sampled (``trim``).

    """

    def __init__(self, anchor_ns, max_segments=HISTORY_SEGMENTS):
        self.anchor_ns = anchor_ns
        self._max_segments = max_segments
        # The builds in time order, with their first and stop stamps (both increasing: the
        # builds do not overlap).
        self._builds, self._firsts, self._stops = [], [], []
        self._segments = 0

    def add(self, builds):
        """Keep ``builds``, a list of BuiltSegments in time order (see ``trim``)."""
        for built in builds:
            self._builds.append(built)
            self._firsts.append(built.first_ns)
            self._stops.append(built.stop_ns)
            self._segments += len(built.keyframe_ns) - 1

    def trim(self, sampled_ns):
        """Drop the oldest builds that end before ``sampled_ns`` beyond ``max_segments``."""
        drop = 0
        while (drop < len(self._builds) - 1 and self._segments > self._max_segments
               and self._stops[drop] <= sampled_ns):
            self._segments -= len(self._builds[drop].keyframe_ns) - 1
            drop += 1
        if drop:
            del self._builds[:drop], self._firsts[:drop], self._stops[:drop]

    def _between(self, lo_ns, hi_ns):
        """Return the builds ``[i, j)`` that cover a stamp in ``[lo_ns, hi_ns)``."""
        return bisect_right(self._stops, lo_ns), bisect_left(self._firsts, hi_ns)

    def builds_between(self, lo_ns, hi_ns):
        """Return the builds kept that cover a stamp in ``[lo_ns, hi_ns)``, in order."""
        i, j = self._between(lo_ns, hi_ns)
        return self._builds[i:j]

    def intervals(self, lo_ns, hi_ns):
        """
        Return the stamps in ``[lo_ns, hi_ns)`` that the history covers, as intervals.

        Returns
        -------
        starts, stops : ndarray of int64, shape (I,)
            Increasing, disjoint: ``[starts[i], stops[i])``.

        """
        i, j = self._between(lo_ns, hi_ns)
        starts = np.maximum(np.array(self._firsts[i:j], np.int64), lo_ns)
        stops = np.minimum(np.array(self._stops[i:j], np.int64), hi_ns)
        return starts, stops

    @property
    def first_ns(self):
        """Return the first stamp the history covers (None if empty)."""
        return self._firsts[0] if self._builds else None

    def locate(self, stamps_ns):
        """
        Find the build of the history that covers each stamp.

        Parameters
        ----------
        stamps_ns : ndarray of int64, shape (M,)
            Any stamps.

        Returns
        -------
        ndarray of int, shape (M,)
            Index into the builds kept; -1 where none covers the stamp.

        """
        if not len(stamps_ns) or not self._builds:
            return np.full(len(stamps_ns), -1)
        i, j = self._between(int(stamps_ns.min()), int(stamps_ns.max()) + 1)
        found = i + np.searchsorted(np.array(self._firsts[i:j], np.int64), stamps_ns,
                                    side='right') - 1
        inside = found >= i
        stops = np.array(self._stops[i:j] or [0], np.int64)
        inside[inside] = stamps_ns[inside] < stops[found[inside] - i]
        return np.where(inside, found, -1)

    def poses(self, stamps_ns, kinematics=False):
        """
        Evaluate the history at stamps it covers: poses, and velocities if asked.

        Parameters
        ----------
        stamps_ns : ndarray of int64, shape (M,)
            Each covered by a build kept (``locate``).
        kinematics : bool
            Whether to evaluate the velocities and accelerations too.

        Returns
        -------
        HistoryPoses

        """
        found = self.locate(stamps_ns)
        u = seconds_after(self.anchor_ns, stamps_ns)
        poses = np.empty((len(u), 7))
        rates = np.empty((4, len(u), 3)) if kinematics else None
        motions = np.empty(len(u), np.int64)
        for index in np.unique(found).tolist():
            rows = np.flatnonzero(found == index)
            built = self._builds[index]
            poses[rows, :3], poses[rows, 3:] = built.spline.evaluate(u[rows])
            motions[rows] = built.motion
            if kinematics:
                part = built.spline.kinematics(u[rows])
                for r, name in enumerate(_RATES):
                    rates[r, rows] = getattr(part, name)
        return HistoryPoses(positions=poses[:, :3], quat_xyzw=poses[:, 3:],
                            kinematics=None if rates is None else Kinematics(*rates),
                            motions=motions)
