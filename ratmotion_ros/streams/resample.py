"""
A stream topic resampled in time: decoded, split into motions, fitted, sampled, encoded.

:func:`plan_stream` decides what can be known before anything is fitted: the stream's poses
(:mod:`.poses`), its motions (:mod:`.timeline`), the output stamps
(:mod:`.plans`), the size of the output, and which motions cannot be served.
:func:`fit_stream` then fits every motion in one batched core call (``fit_pieces``: one
joint estimation however many motions the gaps make, whose segments are built a piece at a
time as they are evaluated, in bounded memory). :func:`encoded_messages` evaluates each
served motion chunk by chunk (``evaluate`` and, for the outputs with velocities,
``kinematics``, one call each per chunk) and encodes every chunk with one batch encoder;
:func:`stream_reports` then gives the core's reports.

A TFMessage topic without the frame pair itself is a TF chain (:mod:`.tf_chain`): every
dynamic edge's motions are fitted in the same one batched call, and each chain motion is
evaluated as the composition of its edges' motions at the output stamps.

Stamps: knots are seconds after the stream's first stamp (a chain's: its first chain motion's
start) (``seconds_after``), so that stamps of 1.7e18 ns keep their nanoseconds; output stamps
are integer nanoseconds, and the motions are evaluated at exactly those.
"""

from collections import Counter
from dataclasses import dataclass

from msg_adapters import AdapterError
from msg_adapters.pose_data import checked_stamps
from msg_adapters.stamps import duration_ns
from msg_adapters.stamps import seconds_after
import numpy as np

from .outputs import Frames
from .outputs import OUTPUTS
from .outputs import Samples
from .plans import KeyframePlan
from .plans import RatePlan
from .plans import RequestedPlan
from .poses import ChainPoses
from .poses import stream_poses
from .tf_chain import chain_times
from .tf_chain import ChainMotion
from .timeline import timeline as stream_timeline
from ..core.pieces import fit_pieces

# Samples evaluated and encoded at a time: bounded memory whatever the output's length, and a
# chunk's records (3 MB of Odometry) small enough to be reused from the cache chunk after chunk.
CHUNK_SAMPLES = 1 << 12
DEFAULT_MAX_GAP_S = 0.5
DEFAULT_CHILD_FRAME = 'base_link'


@dataclass(frozen=True)
class StreamOptions:
    """
    How a stream topic is turned into output messages.

    Attributes
    ----------
    output_type : str
        One of ``stream_outputs.OUTPUTS``.
    stamps : str
        ``'header'`` or ``'receive'``.
    frames : tuple of str or None
        ``(parent, child)`` of a TF topic.
    max_gap_s : float
        The longest interval inside a motion, in seconds.
    rate_hz : float or None
        Uniform resampling rate; None for the keyframe stamps or requested ones.
    child_frame : str
        The child frame of the inputs that name none (PoseStamped, PoseWithCovarianceStamped).
    scheme, estimation : str
        As for the core.
    samples_per_segment : int
        Steps per keyframe interval, when neither a rate nor requested stamps are given.
    max_output_bytes : int
        Largest message of one motion (path, multi_dof); larger ones are skipped.
    lookahead : int or None
        Keyframes either side of each keyframe for the fixed-lag fit of :mod:`.live`, as in
        the node; None for the whole-motion fit.

    """

    output_type: str
    stamps: str
    frames: tuple
    max_gap_s: float
    rate_hz: float
    child_frame: str
    scheme: str
    estimation: str
    samples_per_segment: int
    max_output_bytes: int
    lookahead: int = None


@dataclass(frozen=True)
class SkippedMotion:
    """
    A motion that gave no output.

    Attributes
    ----------
    index : int
        The motion's position in the stream, from 0.
    first_ns, last_ns : int
        Its first and last keyframe stamps.
    keyframes : int
    reason : str

    """

    index: int
    first_ns: int
    last_ns: int
    keyframes: int
    reason: str


@dataclass(frozen=True)
class StreamReport:
    """
    What became of a stream, for the summary.

    Attributes
    ----------
    keyframes : int
        Poses kept as keyframes.
    motions : int
        Runs of at least two keyframes between gaps.
    gaps : int
        Intervals longer than the largest gap.
    max_gap_s : float
    duplicates : int
        Poses dropped as duplicates of a pose with the same stamp.
    conflict_stamps, conflict_poses : int
        Stamps whose poses differ, skipped, and the poses at them.
    single_poses : int
        Runs of one keyframe, which cannot be interpolated.
    requested_stamps : int or None
        Stamps asked for with ``--at-stamps``; None otherwise.
    skipped_stamps : int
        Requested stamps outside every motion.
    skipped_motions : tuple of SkippedMotion
    frames : Frames
        The output's frames.
    edges : tuple of EdgeReport
        For a TF chain, its steps in order; empty otherwise. The counts above are then the
        sums over the dynamic edges, and ``motions`` the chain motions.
    stamps : str
        ``'header'`` or ``'receive'``: the stamps the poses were taken at.
    dropped : tuple of (str, int)
        Messages or transforms left out before the timeline, by cause (``SkippedRow.cause``),
        sorted by cause.

    """

    keyframes: int
    motions: int
    gaps: int
    max_gap_s: float
    duplicates: int
    conflict_stamps: int
    conflict_poses: int
    single_poses: int
    requested_stamps: int
    skipped_stamps: int
    skipped_motions: tuple
    frames: Frames
    edges: tuple = ()
    stamps: str = 'header'
    dropped: tuple = ()

    @property
    def burst_hint(self):
        """Return advice when receive stamps made conflicts, '' otherwise."""
        if self.stamps != 'receive' or not self.conflict_stamps:
            return ''
        return ('messages received at the same time with different poses are conflicts: a '
                'recording whose messages arrive in bursts needs its header stamps '
                '(--stamps header)')


@dataclass(frozen=True)
class EdgeReport:
    """
    One step of a TF chain, for the summary.

    Attributes
    ----------
    parent, child : str
        The edge's frames.
    static, inverted : bool
        From the static topic; walked from child to parent.
    keyframes, motions, gaps, duplicates, conflict_stamps, single_poses : int
        As in StreamReport, for a dynamic edge; 0 for a static one.

    """

    parent: str
    child: str
    static: bool
    inverted: bool
    keyframes: int = 0
    motions: int = 0
    gaps: int = 0
    duplicates: int = 0
    conflict_stamps: int = 0
    single_poses: int = 0


@dataclass(frozen=True, eq=False)
class PreparedStream:
    """
    A stream ready to be sampled and written.

    Attributes
    ----------
    output : StreamOutput
    frames : Frames
    plan : KeyframePlan, RatePlan or RequestedPlan
    anchor_ns : int
        Second 0 of the knots.
    motions : list
        ``(motion index, PiecewiseMotion or ChainMotion)`` of every motion served, in time
        order; a PiecewiseMotion holds every motion of its fit.
    fits : list of FittedMotions
        Every motion fitted by the core (for a chain: every edge motion), for their reports
        (``stream_reports``).
    skipped_rows : tuple of SkippedRow
        Input messages left out.
    static_skipped : tuple of SkippedRow
        Malformed messages of the static topic (a TF chain's).
    report : StreamReport
    messages : int
        Output messages :func:`encoded_messages` will yield.
    samples : int
        Samples in them.

    """

    output: object
    frames: Frames
    plan: object
    anchor_ns: int
    motions: list
    fits: list
    skipped_rows: tuple
    static_skipped: tuple
    report: StreamReport
    messages: int
    samples: int


def _plan(timeline, options, requested):
    if requested is not None:
        return RequestedPlan.of(timeline, requested)
    if options.rate_hz is not None:
        return RatePlan.of(timeline, options.rate_hz)
    return KeyframePlan.of(timeline, options.samples_per_segment)


def _encodable(stamps_ns):
    """Whether a message can hold every stamp of ``stamps_ns``."""
    try:
        checked_stamps(stamps_ns, len(stamps_ns))
    except AdapterError:
        return False
    return True


def _unservable(timeline, plan, output, frames, options):
    """
    Why each motion cannot be served before it is fitted, and the bytes of its messages.

    Returns ``(reasons, sizes)``, ``(P,)`` each: '' for the motions that can be served.
    """
    first = timeline.stamps_ns[timeline.starts]
    last = timeline.stamps_ns[timeline.stops - 1]
    reasons = np.full(len(first), '', dtype=object)
    if not _encodable(np.concatenate([first, last])):
        # The messages' rule for stamps, motion by motion only when some motion breaks it.
        for p, ends in enumerate(zip(first.tolist(), last.tolist())):
            if not _encodable(np.array(ends)):
                reasons[p] = ('its stamps lie outside the int32 seconds of '
                              'builtin_interfaces/Time')
    outside = reasons != ''
    reasons[~outside & (plan.counts == 0)] = 'none of the output stamps lies within it'
    cap = options.max_output_bytes
    if output.per_sample:
        size = output.message_bytes(1, frames)
        sizes = plan.counts * size
        if size > cap:
            reasons[reasons == ''] = (f'its messages would take {size} bytes each; the output '
                                      f'cap is {cap} bytes (max output bytes)')
    else:
        sizes = np.zeros(len(first), np.int64)
        for p in np.flatnonzero(~outside & (plan.counts > 0)).tolist():
            sizes[p] = size = output.message_bytes(int(plan.counts[p]), frames)
            if size > cap:
                reasons[p] = (f'its message of {plan.counts[p]} samples would take {size} '
                              f'bytes; the output cap is {cap} bytes (max output bytes)')
    return reasons, sizes


def _knots(timeline, anchor, a, b):
    return (timeline.positions[a:b], timeline.quat_xyzw[a:b],
            seconds_after(anchor, timeline.stamps_ns[a:b]))


@dataclass(frozen=True, eq=False)
class FittedMotions:
    """
    Motions fitted by one core call, and the labels of their reports.

    Attributes
    ----------
    labels : tuple of str
        One per motion of ``motion``, in its order: ``'motion p'``, or for a TF chain
        ``"edge 'a' -> 'b' motion m"``.
    motion : PiecewiseMotion

    """

    labels: tuple
    motion: object


def _fit_stream(timeline, fit, options):
    """Fit the motions ``fit`` of one stream: ``(motions, fits, failures)``."""
    anchor = timeline.anchor_ns
    fitted = fit_pieces(
        [_knots(timeline, anchor, a, b)
         for a, b in zip(timeline.starts[fit].tolist(), timeline.stops[fit].tolist())],
        scheme=options.scheme, estimation=options.estimation)
    failures = {p: str(error) for p, error in zip(fit, fitted.results) if error is not None}
    served = [p for p, error in zip(fit, fitted.results) if error is None]
    if not served:
        return [], [], failures
    return ([(p, fitted.motion) for p in served],
            [FittedMotions(tuple(f'motion {p}' for p in served), fitted.motion)], failures)


def _fit_chain(chain, timelines, times, fit, options):
    """Fit the edge motions the chain motions ``fit`` use, edge by edge; compose them."""
    anchor = times.anchor_ns
    edges = chain.dynamic_edges
    fits, parts, failures = [], {}, {}
    for e, timeline in enumerate(timelines):
        needed = sorted({int(times.members[p][e]) for p in fit})
        fitted = fit_pieces(
            [_knots(timeline, anchor, int(timeline.starts[m]), int(timeline.stops[m]))
             for m in needed], scheme=options.scheme, estimation=options.estimation)
        label = f'edge {edges[e].parent!r} -> {edges[e].child!r}'
        for m, error in zip(needed, fitted.results):
            parts[e, m] = fitted.motion if error is None else f'{label}: {error}'
        served = tuple(f'{label} motion {m}' for m, error in zip(needed, fitted.results)
                       if error is None)
        if served:
            fits.append(FittedMotions(served, fitted.motion))
    motions = []
    for p in fit:
        chain_parts = [parts[e, int(m)] for e, m in enumerate(times.members[p])]
        failed = [part for part in chain_parts if isinstance(part, str)]
        if failed:
            failures[p] = failed[0]
        else:
            motions.append((p, ChainMotion(chain, tuple(chain_parts))))
    return motions, fits, failures


def stream_reports(prepared):
    """
    Yield the report of every motion fitted, once the stream has been written.

    Parameters
    ----------
    prepared : PreparedStream
        As ``fit_stream`` returns it. The segments its output did not need are built now.

    Yields
    ------
    label : str
    report : MotionReport

    """
    for fitted in prepared.fits:
        yield from zip(fitted.labels, fitted.motion.reports())


def _edge_reports(chain, timelines):
    pending = iter(timelines)
    reports = []
    for step in chain.steps:
        edge = step.edge
        if edge.static:
            reports.append(EdgeReport(edge.parent, edge.child, True, step.inverted))
            continue
        t = next(pending)
        reports.append(EdgeReport(edge.parent, edge.child, False, step.inverted,
                                  keyframes=len(t.stamps_ns), motions=len(t.starts),
                                  gaps=t.gaps, duplicates=t.duplicates,
                                  conflict_stamps=t.conflict_stamps,
                                  single_poses=t.single_poses))
    return tuple(reports)


@dataclass(frozen=True, eq=False)
class PlannedStream:
    """
    A stream split into motions, its output stamps counted, nothing fitted yet.

    Attributes
    ----------
    chain : TfChain or None
        The chain of a TF chain stream; None for a stream of one pair.
    skipped_rows : tuple of SkippedRow
        Input messages left out.
    static_skipped : tuple of SkippedRow
        Malformed messages of the static topic (a TF chain's).
    timelines : list of Timeline
        The stream's, or one per dynamic edge of a chain.
    times : Timeline or ChainTimes
        The motions to serve.
    output : StreamOutput
    frames : Frames
    plan : KeyframePlan, RatePlan or RequestedPlan
    reasons : ndarray of object, shape (P,)
        Why each motion cannot be served ('' if it can, as far as is known before the fit).
    requested : ndarray of int64 or None
    output_bytes : int
        The bytes of every message the motions that can be served would give: a lower bound
        of the output's size.

    """

    chain: object
    skipped_rows: tuple
    static_skipped: tuple
    timelines: list
    times: object
    output: object
    frames: Frames
    plan: object
    reasons: np.ndarray
    requested: object
    output_bytes: int


def plan_stream(msgtype, stream, receive_ns, options, requested=None, static=None):
    """
    Split a decoded stream topic (or a TF chain) into motions, and count its output.

    Parameters
    ----------
    msgtype : str
        One of ``stream_input.STREAM_TYPES``.
    stream : PoseStream, OdometryStream or TransformStream
        The topic's messages, as ``stream_input.decode_stream`` gives them.
    receive_ns : ndarray of int64, shape (messages,)
        The receive stamps of the topic's messages.
    options : StreamOptions
        What to output, and how.
    requested : ndarray of int64, optional
        Sorted stamps to sample at, instead of the rate or the keyframe stamps.
    static : TransformStream, optional
        The static topic's transforms, for a TF chain.

    Returns
    -------
    PlannedStream

    Raises
    ------
    StreamInputError
        As ``stream_input.stream_poses``.

    """
    poses = stream_poses(msgtype, stream, receive_ns, options.stamps, options.frames, static)
    max_gap_ns = duration_ns(options.max_gap_s)
    chained = isinstance(poses, ChainPoses)
    timelines = [stream_timeline(edge.stamps_ns, edge.positions, edge.quat_xyzw,
                                 edge.message_indices, max_gap_ns)
                 for edge in (poses.edges if chained else (poses,))]
    times = chain_times(timelines) if chained else timelines[0]
    output = OUTPUTS[options.output_type]
    frames = Frames(poses.frame_id, poses.child_frame_id or options.child_frame)
    plan = _plan(times, options, requested)
    reasons, sizes = _unservable(times, plan, output, frames, options)
    # The poses are the timelines' now: the stream's arrays are not kept.
    return PlannedStream(chain=poses.chain if chained else None, skipped_rows=poses.skipped,
                         static_skipped=poses.static_skipped if chained else (),
                         timelines=timelines, times=times, output=output, frames=frames,
                         plan=plan, reasons=reasons, requested=requested,
                         output_bytes=int(sizes[reasons == ''].sum()))


def fit_stream(planned, options):
    """
    Fit the motions of a planned stream, and decide its output.

    Parameters
    ----------
    planned : PlannedStream
        As ``plan_stream`` returns it.
    options : StreamOptions
        As given to ``plan_stream``.

    Returns
    -------
    PreparedStream

    """
    timelines, times, plan = planned.timelines, planned.times, planned.plan
    output, requested, chain = planned.output, planned.requested, planned.chain
    reasons = planned.reasons.copy()
    fit = [p for p in range(len(reasons)) if not reasons[p]]
    motions, fits, failures = (
        _fit_chain(chain, timelines, times, fit, options) if chain is not None else
        _fit_stream(times, fit, options))
    for p, reason in failures.items():
        reasons[p] = reason
    served = [p for p, _ in motions]
    samples = int(plan.counts[served].sum())

    def total(name):
        return sum(getattr(timeline, name) for timeline in timelines)

    report = StreamReport(
        keyframes=sum(len(timeline.stamps_ns) for timeline in timelines),
        motions=len(times.starts), gaps=total('gaps'), max_gap_s=options.max_gap_s,
        duplicates=total('duplicates'), conflict_stamps=total('conflict_stamps'),
        conflict_poses=total('conflict_poses'), single_poses=total('single_poses'),
        requested_stamps=None if requested is None else len(requested),
        skipped_stamps=plan.skipped_stamps + (
            int(plan.counts[reasons != ''].sum()) if requested is not None else 0),
        skipped_motions=tuple(
            SkippedMotion(p, int(times.stamps_ns[times.starts[p]]),
                          int(times.stamps_ns[times.stops[p] - 1]),
                          int(times.stops[p] - times.starts[p]), reasons[p])
            for p in np.flatnonzero(reasons != '').tolist()),
        frames=planned.frames,
        edges=_edge_reports(chain, timelines) if chain is not None else (),
        stamps=options.stamps,
        dropped=tuple(sorted(Counter(row.cause for row in planned.skipped_rows).items())))
    return PreparedStream(output=output, frames=planned.frames, plan=plan,
                          anchor_ns=times.anchor_ns, motions=motions, fits=fits,
                          skipped_rows=planned.skipped_rows,
                          static_skipped=planned.static_skipped, report=report,
                          messages=samples if output.per_sample else len(motions),
                          samples=samples)


def _samples(prepared, p, motion, lo, hi):
    stamps = prepared.plan.stamps(p, lo, hi)
    u = seconds_after(prepared.anchor_ns, stamps)
    positions, quat_xyzw = motion.evaluate(u)
    kinematics = motion.kinematics(u) if prepared.output.kinematics else None
    return Samples(stamps, positions, quat_xyzw, kinematics)


def encoded_messages(prepared):
    """
    Yield the output messages in time order, a chunk at a time.

    Parameters
    ----------
    prepared : PreparedStream
        As ``fit_stream`` returns it.

    Yields
    ------
    receive_ns : ndarray of int64, shape (C,)
        The receive stamps of the chunk's messages.
    messages : list of bytes, length C

    """
    output, frames = prepared.output, prepared.frames
    for p, motion in prepared.motions:
        count = int(prepared.plan.counts[p])
        if not output.per_sample:
            samples = _samples(prepared, p, motion, 0, count)
            yield samples.stamps_ns[:1], [output.encode(samples, frames)]
            continue
        for lo in range(0, count, CHUNK_SAMPLES):
            samples = _samples(prepared, p, motion, lo, min(lo + CHUNK_SAMPLES, count))
            yield samples.stamps_ns, output.encode(samples, frames)
