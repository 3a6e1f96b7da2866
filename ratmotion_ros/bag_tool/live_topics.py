"""
A stream topic with ``--lookahead``: resampled as it is read, as the node resamples it live.

The stream's messages go through :class:`ratmotion_ros.streams.live.LiveStream` in the bag's
order, a batch at a time, so that the output is the node's on the same messages. The at
stamps topic and the static topic are read first (their stamps and transforms only): every
stamp asked for is known before the stream, so none is late. The output is written as it is
made, merged in time with the copied topics; a per-motion type (path, multi_dof) is written
when its motion ends.
"""

from array import array
from collections import Counter

from msg_adapters.rosbags_msgs import TYPESTORE
from msg_adapters.stamps import duration_ns
import numpy as np

from .errors import BagToolError
from .keyframe_topics import copy_connections
from .reader import read_messages
from .stream_topics import copied_items
from .stream_topics import MergedWriter
from .stream_topics import read_stream_topics
from .stream_topics import side_topic_warnings
from .summary import SkippedMessage
from .summary import Tally
from ..streams.errors import StreamInputError
from ..streams.live import LiveOptions
from ..streams.live import LiveStream
from ..streams.outputs import OUTPUTS
from ..streams.outputs import Samples
from ..streams.plans import grid_period_ns
from ..streams.resample import EdgeReport
from ..streams.resample import SkippedMotion
from ..streams.resample import StreamReport

# Stream messages taken by the live stream at a time.
LIVE_BATCH_MESSAGES = 1 << 12


def live_options(msgtype, options, requested):
    """Return the LiveOptions of a stream run (``StreamOptions``)."""
    return LiveOptions(
        msgtype=msgtype, stamps=options.stamps, frames=options.frames,
        child_frame=options.child_frame, max_gap_ns=duration_ns(options.max_gap_s),
        lookahead=options.lookahead, scheme=options.scheme, estimation=options.estimation,
        period_ns=None if options.rate_hz is None else grid_period_ns(options.rate_hz),
        samples_per_segment=(options.samples_per_segment
                             if options.rate_hz is None and not requested else None),
        kinematics=OUTPUTS[options.output_type].kinematics)


class _Motions:
    """Collect the samples of each motion written as one message (path, multi_dof)."""

    def __init__(self, output, cap):
        self.output, self.cap = output, cap
        self.motion, self.parts, self.count = None, [], 0
        self.skipped = []
        self.samples = 0

    def add(self, samples, motions, frames):
        """Take samples in time order; yield ``(stamps, [message])`` of the motions ended."""
        bounds = np.flatnonzero(np.diff(motions)) + 1
        for lo, hi in zip(np.concatenate([[0], bounds]).tolist(),
                          np.append(bounds, len(motions)).tolist()):
            if self.motion is not None and motions[lo] != self.motion:
                yield from self.finish(frames)
            self.motion = int(motions[lo])
            self.parts.append(_part(samples, lo, hi))
            self.count += hi - lo

    def finish(self, frames):
        """Yield the message of the motion being collected, if it fits the cap."""
        if self.motion is None:
            return
        parts, count, motion = self.parts, self.count, self.motion
        self.motion, self.parts, self.count = None, [], 0
        size = self.output.message_bytes(count, frames)
        if size > self.cap:
            self.skipped.append((motion, int(parts[0].stamps_ns[0]),
                                 int(parts[-1].stamps_ns[-1]), count, size))
            return
        samples = Samples(np.concatenate([p.stamps_ns for p in parts]),
                          np.concatenate([p.positions for p in parts]),
                          np.concatenate([p.quat_xyzw for p in parts]),
                          _joined_kinematics([p.kinematics for p in parts]))
        self.samples += count
        yield samples.stamps_ns[:1], [self.output.encode(samples, frames)]


def _part(samples, lo, hi):
    kinematics = samples.kinematics
    if kinematics is not None:
        kinematics = type(kinematics)(*(getattr(kinematics, name)[lo:hi] for name in
                                        ('velocity', 'angular_velocity', 'acceleration',
                                         'angular_acceleration')))
    return Samples(samples.stamps_ns[lo:hi], samples.positions[lo:hi],
                   samples.quat_xyzw[lo:hi], kinematics)


def _joined_kinematics(parts):
    if parts[0] is None:
        return None
    return type(parts[0])(*(np.concatenate([getattr(p, name) for p in parts]) for name in
                            ('velocity', 'angular_velocity', 'acceleration',
                             'angular_acceleration')))


def _chunks(live, read, output, motions, progress):
    """Push the stream through ``live``; yield ``(stamps, messages)`` in time order."""
    batch, stamps = [], []

    def encoded(step):
        for samples, numbers in ((step.grid, step.grid_motions),
                                 (step.requested, step.requested_motions)):
            if samples is None:
                continue
            if motions is None:
                yield samples.stamps_ns, output.encode(samples, live.frames)
            else:
                yield from motions.add(samples, numbers, live.frames)

    for timestamp, data in read:
        batch.append(data)
        stamps.append(timestamp)
        if len(batch) >= LIVE_BATCH_MESSAGES:
            yield from encoded(live.push(batch, np.array(stamps, np.int64)))
            progress(len(batch))
            batch, stamps = [], []
    yield from encoded(live.push(batch, np.array(stamps, np.int64)))
    progress(len(batch))
    yield from encoded(live.close())
    if motions is not None:
        yield from motions.finish(live.frames)


def _report(live, options, requested, changes, cap_skipped):
    """Return the StreamReport of a live stream that has ended."""
    sources = live.sources
    timelines = [source.timeline.counts for source in sources]
    fits = [source.fit.counts for source in sources]
    dropped = Counter(live.dropped)
    backwards = sum(t.backwards for t in timelines)
    if backwards:
        dropped['backwards'] += backwards
    requests = live.requests
    edges = ()
    motions = sum(f.motions for f in fits)
    # The keyframes of each motion (a chain motion's are its edges': its samples' stamps).
    ended = {c.motion: c for c in changes} if live.chain is None else {}
    if live.chain is not None:
        motions = live.chain_motions
        pending = iter(zip(timelines, fits))
        reports = []
        for step in live.chain.steps:
            edge = step.edge
            if edge.static:
                reports.append(EdgeReport(edge.parent, edge.child, True, step.inverted))
                continue
            timeline, fit = next(pending)
            reports.append(EdgeReport(edge.parent, edge.child, False, step.inverted,
                                      keyframes=fit.keyframes, motions=fit.motions,
                                      gaps=fit.gaps, duplicates=timeline.duplicates,
                                      conflict_stamps=timeline.conflict_stamps,
                                      single_poses=fit.single_poses))
        edges = tuple(reports)
    return StreamReport(
        keyframes=sum(f.keyframes for f in fits), motions=motions,
        gaps=sum(f.gaps for f in fits), max_gap_s=options.max_gap_s,
        duplicates=sum(t.duplicates for t in timelines),
        conflict_stamps=sum(t.conflict_stamps for t in timelines),
        conflict_poses=sum(t.conflict_poses for t in timelines),
        single_poses=sum(f.single_poses for f in fits),
        requested_stamps=requests.requested if requested else None,
        skipped_stamps=requests.uncovered + requests.late + requests.overflow,
        skipped_motions=tuple(
            SkippedMotion(motion, ended[motion].first_ns if motion in ended else first,
                          ended[motion].last_ns if motion in ended else last,
                          ended[motion].keyframes if motion in ended else 0,
                          f'its message of {count} samples would take {size} bytes; the '
                          f'output cap is {options.max_output_bytes} bytes (max output bytes)')
            for motion, first, last, count, size in cap_skipped),
        frames=live.frames, edges=edges, stamps=options.stamps,
        dropped=tuple(sorted(dropped.items())))


def write_live_stream_topic(reader, writer, run):
    """
    Resample the stream as it is read, as the node would; write it merged with the copies.

    Parameters
    ----------
    reader : rosbags.rosbag2.Reader
        The input bag, open.
    writer : rosbags.rosbag2.Writer
        The output bag, open.
    run : Run
        What to read and write (``processing.Run``); ``run.stream.lookahead`` is set. The
        progress callback is called once per batch of stream messages read.

    Returns
    -------
    Tally

    Raises
    ------
    BagToolError
        A stream that cannot be read as asked.

    """
    options, topic = run.stream, run.options.topics.topic
    msgtype = run.inputs[0].msgtype
    side = read_stream_topics(reader, run, stream_topic=False)
    try:
        live = LiveStream(live_options(msgtype, options, side.requested is not None),
                          static=side.static, keep_skipped=True, max_pending=None)
    except StreamInputError as error:
        raise BagToolError(f'topic {topic}: {error}') from None
    if side.requested is not None:
        live.request(side.requested)
    output_type = OUTPUTS[options.output_type]
    tally = Tally()
    output = writer.add_connection(run.options.topics.output_topic, output_type.msgtype,
                                   typestore=TYPESTORE,
                                   offered_qos_profiles=run.inputs[0].ext.offered_qos_profiles)
    copies = copy_connections(reader, writer, {c.id for c in run.inputs}, run)
    merged = MergedWriter(writer, output, copied_items(reader, copies, run.input_bag, tally))
    total = sum(c.msgcount for c in run.inputs) + sum(
        c.msgcount for c in reader.connections if c.id in copies)
    receive = array('q')
    read_count = [0]

    def progress(count):
        read_count[0] += count
        if run.progress is not None:
            run.progress(read_count[0] + merged.copies, total)

    def stream_messages():
        for _, timestamp, data in read_messages(reader, run.inputs, run.input_bag):
            receive.append(timestamp)
            yield timestamp, data

    motions = None if output_type.per_sample else _Motions(output_type,
                                                           options.max_output_bytes)
    samples = 0
    for chunk_ns, chunk in _chunks(live, stream_messages(), output_type, motions, progress):
        merged.chunk(chunk_ns.tolist(), chunk)
        samples += len(chunk_ns) if output_type.per_sample else 0
    merged.finish()
    if live.chain is None and live.waiting:
        raise BagToolError(f'topic {topic}: {live.waiting}')
    tally.processed = live.messages
    tally.skipped = [SkippedMessage(row.index, receive[row.index], row.reason)
                     for row in live.skipped]
    tally.output_poses = samples if motions is None else motions.samples
    tally.output_msgtype = output_type.msgtype
    changes = [(label, change) for source, label in zip(live.sources, _labels(live))
               for change in source.fit.take_changes()]
    tally.stream = _report(live, options, side.requested is not None,
                           [change for _, change in changes],
                           [] if motions is None else motions.skipped)
    tally.written, tally.copied = merged.written, merged.copies
    for label, change in changes:
        reasons = np.repeat([r for r, _ in change.fallback_reasons],
                            [c for _, c in change.fallback_reasons])
        tally.add_report(f'{label}motion {change.motion}',
                         np.zeros(change.perturbed_knots, np.int64), reasons, ())
    side_topic_warnings(tally, side.requested_skipped,
                        () if side.static is None else
                        side.static.skipped, run.options.stream.at_stamps)
    return tally


def _labels(live):
    """Return the prefix of each source's motions in the reports: a chain's edge."""
    if live.chain is None:
        return ['']
    return [f'edge {edge.parent!r} -> {edge.child!r} ' for edge in live.chain.dynamic_edges]
