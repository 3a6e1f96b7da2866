"""
A stream resampled as its messages arrive: the node's streams, and the tool's ``--lookahead``.

:class:`LiveStream` takes a stream topic's messages in arrival order, a batch at a time, and
returns the samples each batch completes. Its stages are the tool's, causal:

- decoding and the pose rules (:mod:`.poses`): a malformed message, a pose that is not
  finite, too large or has a zero quaternion, and a negative stamp cost that pose;
- the timeline (:mod:`.live_timeline`): stamps going backwards, duplicates, conflicts and
  stamps too close to tell apart;
- fixed-lag motions (:mod:`.live_motion`): each segment built once, its data estimated on
  ``lookahead`` keyframes either side;
- the output stamps: multiples of ``period_ns`` (the absolute grid), the stamps asked for
  with :meth:`LiveStream.request`, or the keyframe stamps with ``samples_per_segment`` steps
  per interval. A stamp is decided once every segment that could cover it is built; it is
  served if one does.

A TFMessage stream whose frame pair is not itself in the topic is a chain (:mod:`.tf_tree`):
the chain is found from the transforms received so far (and the static ones), each dynamic
edge is a stream of its own, and a stamp is served where every edge covers it, composed.

Knots are seconds after the stream's first pose kept (the anchor). Whatever the grouping of
the messages into batches, the samples are the same.
"""

from collections import Counter
from dataclasses import dataclass

from msg_adapters.stream_data import join_streams
import numpy as np

from .errors import TfTreeError
from .live_motion import HISTORY_SEGMENTS
from .live_motion import LiveFit
from .live_motion import SegmentHistory
from .live_timeline import LiveTimeline
from .outputs import Frames
from .outputs import Samples
from .plans import interval_steps
from .poses import decode_stream
from .poses import frames_checked
from .poses import pair_rows
from .poses import selected_poses
from .poses import SkippedRow
from .poses import TF_MESSAGE
from .tf_tree import compose
from .tf_tree import compose_kinematics
from .tf_tree import dynamic_edge
from .tf_tree import find_chain
from .tf_tree import static_edges
from .tf_tree import Transforms

# Keyframes either side of each keyframe's window: the allowed values, and the default.
LOOKAHEAD_RANGE = (1, 32)
DEFAULT_LOOKAHEAD = 4
# Stamps asked for and not yet decided that a stream holds; more are counted, not held.
MAX_PENDING_STAMPS = 1 << 16
# Before any pose: nothing is decided. After the end: everything is.
_NOTHING = -1
_EVERYTHING = np.iinfo(np.int64).max


@dataclass(frozen=True)
class LiveOptions:
    """
    How a live stream is resampled.

    Attributes
    ----------
    msgtype : str
        One of ``poses.STREAM_TYPES``.
    stamps : str
        ``'header'`` or ``'receive'``.
    frames : tuple of str or None
        ``(parent, child)``: required for a TFMessage stream.
    child_frame : str
        The child frame of the types that name none.
    max_gap_ns : int
        The longest interval inside a motion.
    lookahead : int
        Keyframes on either side of each keyframe that its data are estimated from.
    scheme, estimation : str
        As for the core (``'auto'`` is ``'spline'``: see ``live_motion``).
    period_ns : int or None
        The grid of output stamps: its multiples; None for no grid.
    samples_per_segment : int or None
        Instead of a grid: the keyframe stamps, each interval in this many steps (not for a
        chain).
    kinematics : bool
        Whether the samples carry velocities and accelerations.
    history_segments : int
        Segments kept for the stamps asked for late.

    """

    msgtype: str
    stamps: str = 'header'
    frames: tuple = None
    child_frame: str = 'base_link'
    max_gap_ns: int = 500_000_000
    lookahead: int = DEFAULT_LOOKAHEAD
    scheme: str = 'g2'
    estimation: str = 'auto'
    period_ns: int = None
    samples_per_segment: int = None
    kinematics: bool = False
    history_segments: int = HISTORY_SEGMENTS


@dataclass(frozen=True, eq=False)
class LiveSamples:
    """
    The samples one step of a live stream made, each list in time order.

    Attributes
    ----------
    grid : Samples or None
        At the grid's stamps (or the keyframe plan's), None if there are none.
    grid_motions : ndarray of int64, shape (G,)
        The motion of each (for a chain: its chain motion, numbered in order).
    requested : Samples or None
        At stamps asked for, served.
    requested_motions : ndarray of int64, shape (R,)

    """

    grid: object
    grid_motions: np.ndarray
    requested: object
    requested_motions: np.ndarray


@dataclass
class RequestCounts:
    """
    What became of the stamps asked for.

    Attributes
    ----------
    requested : int
    served : int
    uncovered : int
        Decided, and covered by no motion (before, after or between motions).
    late : int
        Asked for after the segments that would cover them left the history.
    overflow : int
        Asked for while ``MAX_PENDING_STAMPS`` waited already.

    """

    requested: int = 0
    served: int = 0
    uncovered: int = 0
    late: int = 0
    overflow: int = 0


_NO_MOTIONS = np.zeros(0, np.int64)
_NO_SAMPLES = LiveSamples(None, _NO_MOTIONS, None, _NO_MOTIONS)


class _Source:
    """The poses of one frame pair: its timeline, its motions and their history."""

    def __init__(self, anchor_ns, options):
        self.timeline = LiveTimeline(options.max_gap_ns)
        self.fit = LiveFit(anchor_ns, options.max_gap_ns, options.lookahead, options.scheme,
                           options.estimation)
        self.history = SegmentHistory(anchor_ns, options.history_segments)

    def push(self, poses):
        keyframes = self.timeline.push(poses.stamps_ns, poses.positions, poses.quat_xyzw,
                                       poses.message_indices)
        self.history.add(self.fit.push(keyframes, self.timeline.horizon_ns))

    def end_motion(self):
        keyframes = self.timeline.close()
        self.history.add(self.fit.push(keyframes, None))

    @property
    def decided_ns(self):
        """Return the stamp before which every stamp is decided."""
        frontier = self.fit.frontier_ns
        if frontier is not None:
            return frontier
        horizon = self.timeline.horizon_ns
        return _NOTHING if horizon is None else horizon


def _intersection(spans):
    """Intersect lists of disjoint half-open intervals: ``(starts, stops)`` each."""
    starts, stops = spans[0]
    for other_starts, other_stops in spans[1:]:
        lo = np.maximum(starts[:, None], other_starts[None, :]).ravel()
        hi = np.minimum(stops[:, None], other_stops[None, :]).ravel()
        keep = lo < hi
        order = np.argsort(lo[keep], kind='stable')
        starts, stops = lo[keep][order], hi[keep][order]
    return starts, stops


def grid_stamps(starts, stops, period_ns):
    """
    Return the multiples of ``period_ns`` in half-open intervals of stamps.

    Parameters
    ----------
    starts, stops : ndarray of int64, shape (I,)
        Disjoint intervals ``[starts[i], stops[i])``, increasing.
    period_ns : int
        The grid's period, at least 1.

    Returns
    -------
    ndarray of int64, shape (G,)
        Increasing.

    """
    first = -(-starts // period_ns)
    counts = np.maximum(-(-stops // period_ns) - first, 0)
    k = np.arange(counts.sum()) + np.repeat(first - np.concatenate(
        [[0], np.cumsum(counts)[:-1]]), counts)
    return k.astype(np.int64) * period_ns


class LiveStream:
    """
    One stream topic resampled as its messages arrive.

    Parameters
    ----------
    options : LiveOptions
    static : TransformStream, optional
        Static transforms known from the start (a bag's ``/tf_static``), for a chain.
    keep_skipped : bool
        Whether to list the rows left out (``skipped``), not just count them.
    max_pending : int or None
        Stamps asked for that may wait at once; None for no limit.

    Raises
    ------
    StreamInputError
        A TFMessage stream without ``options.frames``.

    Attributes
    ----------
    frames : Frames or None
        The output's frames, once the first pose has named them.
    chain : TfChain or None
        A TF chain's steps, once found.
    waiting : str
        Why a TF chain is not found yet ('' otherwise).
    dropped : Counter
        Rows left out before the timeline, by cause (``SkippedRow.cause``).
    skipped : list of SkippedRow
        Those rows, as long as ``keep_skipped`` holds them.
    requests : RequestCounts
    messages : int
        Messages taken.

    """

    def __init__(self, options, static=None, keep_skipped=False,
                 max_pending=MAX_PENDING_STAMPS):
        frames_checked(options.msgtype, options.frames)
        self.options = options
        self._max_pending = max_pending
        self.frames = None
        self.chain = None
        self.waiting = ''
        self.dropped = Counter()
        self.skipped = [] if keep_skipped else None
        self.requests = RequestCounts()
        self.messages = 0
        self._static = [] if static is None else [static]
        self._pair = None if options.frames is None else tuple(options.frames)
        self._direct = options.msgtype != TF_MESSAGE
        self._dynamic = {}
        self._sources = []
        self._anchor_ns = None
        self._grid_ns = _NOTHING
        self._requested_ns = _NOTHING
        self._pending = np.zeros(0, np.int64)
        self._chain_motion = (None, -1)
        self._closed = False

    @property
    def sources(self):
        """Return the streams of poses: one, or one per dynamic edge of the chain."""
        return list(self._sources)

    @property
    def chain_motions(self):
        """Return the chain motions sampled so far (0 for a stream of one pair)."""
        return self._chain_motion[1] + 1

    # Input.

    def add_static(self, static):
        """Take static transforms (a TransformStream) that arrived after the start."""
        self._static.append(static)

    def push(self, messages, receive_ns):
        """
        Take a batch of the stream's messages; return the samples it completes.

        Parameters
        ----------
        messages : list of bytes
            CDR messages of ``options.msgtype``, in arrival order.
        receive_ns : ndarray of int64, shape (len(messages),)
            Their receive stamps.

        Returns
        -------
        LiveSamples

        """
        if messages:
            stream = decode_stream(self.options.msgtype, messages)
            skipped = [SkippedRow(m.index, m.reason) for m in stream.skipped]
            skipped += self._dispatch(stream, np.asarray(receive_ns, np.int64))
            self._note(SkippedRow(row.index + self.messages, row.reason, row.cause)
                       for row in sorted(skipped, key=lambda row: row.index))
            self.messages += len(messages)
        return self._samples()

    def request(self, stamps_ns):
        """
        Ask for samples at stamps; return the samples that can be served at once.

        Parameters
        ----------
        stamps_ns : ndarray of int64, shape (R,)
            Non-negative, in any order.

        Returns
        -------
        LiveSamples

        """
        stamps = np.sort(np.asarray(stamps_ns, np.int64))
        self.requests.requested += len(stamps)
        decided = stamps < self._requested_ns
        late = stamps[decided]
        room = (len(stamps) if self._max_pending is None else
                max(self._max_pending - len(self._pending), 0))
        waiting = stamps[~decided]
        self.requests.overflow += max(len(waiting) - room, 0)
        self._pending = np.sort(np.concatenate([self._pending, waiting[:room]]))
        served = self._served(late, late=True)
        return self._with_requested(self._samples(), served)

    def close(self):
        """
        End the stream: decide every stamp left; return the samples this completes.

        Returns
        -------
        LiveSamples

        """
        for source in self._sources:
            source.end_motion()
        self._closed = True
        return self._samples()

    def end_motions(self):
        """
        End the motions open, as at the end of the stream, and go on taking messages.

        For a stream that has stopped (a node whose input went silent for longer than the
        largest gap): what the motions held is served now. A pose that follows must be
        later than every pose before; it starts a new motion.

        Returns
        -------
        LiveSamples

        """
        for source in self._sources:
            source.end_motion()
        return self._samples()

    def _note(self, rows):
        for row in rows:
            self.dropped[row.cause] += 1
            if self.skipped is not None:
                self.skipped.append(row)

    def _dispatch(self, stream, receive_ns):
        """Select the rows of the stream's pair (or chain) and push them; the rows left out."""
        if self._direct or self._pair_present(stream):
            self._direct = True
            selected, pair = pair_rows(stream, self._pair)
            if self._pair is None and len(selected):
                self._pair = pair
            poses = selected_poses(stream, receive_ns, self.options.stamps, selected,
                                   self._pair, self.options.frames is None)
            if self.frames is None and self._pair is not None:
                self.frames = Frames(self._pair[0], self._pair[1] or self.options.child_frame)
            self._push([poses])
            return list(poses.skipped)
        self._find_chain(stream)
        if self.chain is None:
            return []
        parts = []
        for edge in self.chain.dynamic_edges:
            selected, _ = pair_rows(stream, (edge.parent, edge.child))
            parts.append(selected_poses(stream, receive_ns, self.options.stamps, selected,
                                        (edge.parent, edge.child), False))
        self._push(parts)
        return [row for poses in parts for row in poses.skipped]

    def _pair_present(self, stream):
        if self.chain is not None:
            return False
        parents = np.array(stream.frame_ids, dtype=object)
        children = np.array(stream.child_frame_ids, dtype=object)
        return bool(np.any((parents == self._pair[0]) & (children == self._pair[1])))

    def _find_chain(self, stream):
        if self.chain is not None:
            return
        for parent, child, row in zip(stream.frame_ids, stream.child_frame_ids,
                                      range(len(stream.frame_ids))):
            if (parent, child) not in self._dynamic:
                self._dynamic[parent, child] = dynamic_edge(stream, row)
        try:
            static = []
            if self._static:
                joined = join_streams(self._static,
                                      [len(s.message_indices) for s in self._static])
                if len(joined.frame_ids):
                    static = list(static_edges(joined))
            self.chain = find_chain(list(self._dynamic.values()) + static, *self._pair)
        except TfTreeError as error:
            self.waiting = str(error)
            return
        self.waiting = ''
        self.frames = Frames(*self._pair)

    def _push(self, parts):
        if self._anchor_ns is None:
            firsts = [int(p.stamps_ns[0]) for p in parts if len(p.stamps_ns)]
            if not firsts:
                return
            self._anchor_ns = min(firsts)
            self._sources = [_Source(self._anchor_ns, self.options) for _ in parts]
        for source, poses in zip(self._sources, parts):
            source.push(poses)

    # Output.

    @property
    def _decided_ns(self):
        if self._closed:
            return _EVERYTHING
        if not self._sources:
            return _NOTHING
        return min(source.decided_ns for source in self._sources)

    def _samples(self):
        limit = self._decided_ns
        grid, grid_motions = None, _NO_MOTIONS
        if self._sources and (self.options.period_ns or self.options.samples_per_segment):
            lo = self._grid_ns
            spans = [source.history.intervals(max(lo, 0), limit) for source in self._sources]
            starts, stops = _intersection(spans)
            stamps = (grid_stamps(starts, stops, self.options.period_ns)
                      if self.options.period_ns else self._keyframe_stamps(lo, limit))
            if len(stamps):
                grid, grid_motions = self._evaluate(stamps)
        self._grid_ns = max(self._grid_ns, limit)
        served = self._decide_requested(limit)
        for source in self._sources:
            source.history.trim(min(self._grid_ns, self._requested_ns))
        return self._with_requested(LiveSamples(grid, grid_motions, None, _NO_MOTIONS),
                                    served)

    def _keyframe_stamps(self, lo, hi):
        """Return the keyframe plan's stamps in ``[lo, hi)``: each interval in equal steps."""
        steps = self.options.samples_per_segment
        out = [interval_steps(built.keyframe_ns, steps, built.closed)
               for built in self._sources[0].history.builds_between(lo, hi)]
        stamps = np.concatenate(out) if out else np.zeros(0, np.int64)
        return stamps[(stamps >= lo) & (stamps < hi)]

    def _decide_requested(self, limit):
        decided = self._pending < limit
        stamps = self._pending[decided]
        self._pending = self._pending[~decided]
        self._requested_ns = max(self._requested_ns, limit)
        return self._served(stamps, late=False)

    def _served(self, stamps, late):
        """Serve the decided stamps that every source covers; count the others."""
        if not len(stamps):
            return None
        if not self._sources:
            self.requests.uncovered += len(stamps)
            return None
        covered = np.ones(len(stamps), bool)
        gone = np.zeros(len(stamps), bool)
        for source in self._sources:
            covered &= source.history.locate(stamps) >= 0
            first = source.history.first_ns
            gone |= (stamps < first) if first is not None else False
        if late:
            self.requests.late += int(np.count_nonzero(gone & ~covered))
            self.requests.uncovered += int(np.count_nonzero(~gone & ~covered))
        else:
            self.requests.uncovered += int(np.count_nonzero(~covered))
        stamps = stamps[covered]
        self.requests.served += len(stamps)
        return self._evaluate(stamps) if len(stamps) else None

    def _with_requested(self, samples, served):
        if served is None:
            return samples
        return LiveSamples(samples.grid, samples.grid_motions, served[0], served[1])

    def _evaluate(self, stamps):
        """Evaluate the samples at stamps every source covers; return them and their motions."""
        kinematics = self.options.kinematics
        parts = [source.history.poses(stamps, kinematics) for source in self._sources]
        if self.chain is None:
            part = parts[0]
            return (Samples(stamps, part.positions, part.quat_xyzw, part.kinematics),
                    part.motions)
        poses = [Transforms(part.positions, part.quat_xyzw) for part in parts]
        if kinematics:
            composed, rates = compose_kinematics(self.chain, poses,
                                                 [part.kinematics for part in parts])
        else:
            composed, rates = compose(self.chain, poses), None
        return (Samples(stamps, composed.translations, composed.quat_xyzw, rates),
                self._chain_motions(np.stack([part.motions for part in parts], axis=1)))

    def _chain_motions(self, members):
        """Give each sample its chain motion: a new one wherever an edge's motion changes."""
        last, number = self._chain_motion
        previous = np.concatenate([[members[0] if last is None else last], members[:-1]])
        change = np.any(members != previous, axis=1)
        if last is None:
            change[0] = True
        numbers = number + np.cumsum(change)
        self._chain_motion = (members[-1], int(numbers[-1]))
        return numbers
