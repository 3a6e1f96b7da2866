"""
A stream topic resampled in time: decoded, split into motions, fitted, sampled, encoded.

:func:`prepare_stream` decides everything before anything is sampled: the stream's poses
(:mod:`.stream_input`), its motions (:mod:`.stream_timeline`), the output stamps
(:mod:`.resampling`), the fit of every motion in one batched core call
(``interpolate_motions``: one joint solve however many motions the gaps make) and which
motions cannot be served. :func:`encoded_messages` then evaluates each served motion chunk by
chunk (``SplineMotion.evaluate`` and, for the outputs with velocities, ``kinematics``, one
call each per chunk) and encodes every chunk with one batch encoder.

Stamps: knots are seconds after the stream's first stamp (``seconds_after``), so that stamps
of 1.7e18 ns keep their nanoseconds; output stamps are integer nanoseconds, and the motions are
evaluated at exactly those.
"""

from dataclasses import dataclass

from msg_adapters import AdapterError
from msg_adapters.pose_data import checked_stamps
from msg_adapters.stamps import NS_PER_S
from msg_adapters.stamps import seconds_after
import numpy as np

from .resampling import KeyframePlan
from .resampling import RatePlan
from .resampling import RequestedPlan
from .stream_input import stream_poses
from .stream_outputs import Frames
from .stream_outputs import OUTPUTS
from .stream_outputs import Samples
from .stream_timeline import timeline as stream_timeline
from ..core import interpolate_motions
from ..core import MotionInputError

# Samples evaluated and encoded at a time: bounded memory whatever the output's length.
CHUNK_SAMPLES = 1 << 16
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
        ``(motion index, SplineMotion)`` of every motion served, in time order.
    skipped_rows : tuple of SkippedRow
        Input messages left out.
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
    skipped_rows: tuple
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
    """Why each motion cannot be served before it is fitted: '' for those that can."""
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
    if not output.per_sample:
        for p in np.flatnonzero(~outside & (plan.counts > 0)).tolist():
            size = output.size(int(plan.counts[p]), frames)
            if size > options.max_output_bytes:
                reasons[p] = (f'its message of {plan.counts[p]} samples would take {size} '
                              f'bytes; the output cap is {options.max_output_bytes} bytes '
                              '(max output bytes)')
    return reasons


def prepare_stream(msgtype, messages, receive_ns, options, requested=None):
    """
    Decode, split and fit a stream topic, and decide its output.

    Parameters
    ----------
    msgtype : str
        One of ``stream_input.STREAM_TYPES``.
    messages : list of bytes
        The topic's messages.
    receive_ns : ndarray of int64, shape (len(messages),)
        Their receive stamps.
    options : StreamOptions
        What to output, and how.
    requested : ndarray of int64, optional
        Sorted stamps to sample at, instead of the rate or the keyframe stamps.

    Returns
    -------
    PreparedStream

    Raises
    ------
    StreamInputError
        As ``stream_input.stream_poses``.

    """
    poses = stream_poses(msgtype, messages, receive_ns, options.stamps, options.frames)
    timeline = stream_timeline(poses.stamps_ns, poses.positions, poses.quat_xyzw,
                               poses.message_indices, int(round(options.max_gap_s * NS_PER_S)))
    output = OUTPUTS[options.output_type]
    frames = Frames(poses.frame_id, poses.child_frame_id or options.child_frame)
    plan = _plan(timeline, options, requested)
    reasons = _unservable(timeline, plan, output, frames, options)
    anchor = timeline.anchor_ns
    knots = seconds_after(anchor, timeline.stamps_ns)
    fit = [p for p in range(len(reasons)) if not reasons[p]]
    fitted = interpolate_motions(
        [(timeline.positions[a:b], timeline.quat_xyzw[a:b], knots[a:b])
         for a, b in zip(timeline.starts[fit].tolist(), timeline.stops[fit].tolist())],
        scheme=options.scheme, estimation=options.estimation)
    motions = []
    for p, motion in zip(fit, fitted):
        if isinstance(motion, MotionInputError):
            reasons[p] = str(motion)
        else:
            motions.append((p, motion))
    served = [p for p, _ in motions]
    samples = int(plan.counts[served].sum())
    report = StreamReport(
        keyframes=len(timeline.stamps_ns), motions=len(timeline.starts), gaps=timeline.gaps,
        max_gap_s=options.max_gap_s, duplicates=timeline.duplicates,
        conflict_stamps=timeline.conflict_stamps, conflict_poses=timeline.conflict_poses,
        single_poses=timeline.single_poses,
        requested_stamps=None if requested is None else len(requested),
        skipped_stamps=plan.skipped_stamps + (
            int(plan.counts[reasons != ''].sum()) if requested is not None else 0),
        skipped_motions=tuple(
            SkippedMotion(p, int(timeline.stamps_ns[timeline.starts[p]]),
                          int(timeline.stamps_ns[timeline.stops[p] - 1]),
                          int(timeline.stops[p] - timeline.starts[p]), reasons[p])
            for p in np.flatnonzero(reasons != '').tolist()),
        frames=frames)
    return PreparedStream(output=output, frames=frames, plan=plan, anchor_ns=anchor,
                          motions=motions, skipped_rows=poses.skipped, report=report,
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
        As ``prepare_stream`` returns it.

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
