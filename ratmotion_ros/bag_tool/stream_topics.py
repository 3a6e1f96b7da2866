"""
A stream topic: read whole and decoded as it comes, resampled, written merged with the copies.

Its messages are one stream (its motions in the order of their stamps), read with the at
stamps topic and the static topic in one pass over the bag and decoded in batches
(:class:`_TopicBatches`), prepared by :mod:`ratmotion_ros.streams.resample` and written chunk by
chunk, merged in time with the copied topics, which a second pass over the bag reads.
"""

from bisect import bisect_right
from dataclasses import dataclass
import shutil

from msg_adapters.rosbags_msgs import TYPESTORE
from msg_adapters.stream_data import join_streams
import numpy as np

from .bulk_write import write_messages
from .errors import BagToolError
from .keyframe_topics import BATCH_BYTES
from .keyframe_topics import copy_connections
from .reader import read_messages
from .staging import os_reason
from .summary import SkippedMessage
from .summary import Tally
from ..streams.errors import StreamInputError
from ..streams.poses import decode_stream
from ..streams.poses import header_stamps
from ..streams.poses import join_header_stamps
from ..streams.poses import requested_stamps
from ..streams.poses import STATIC_TOPIC
from ..streams.poses import TF_MESSAGE
from ..streams.resample import encoded_messages
from ..streams.resample import fit_stream
from ..streams.resample import plan_stream
from ..streams.resample import stream_reports

# A stream topic's messages are decoded in batches of at most this many (or BATCH_BYTES) as
# they are read: its rows are kept, its bytes are not.
STREAM_BATCH_MESSAGES = 1 << 16


class _TopicBatches:
    """
    One topic's messages, decoded a batch at a time as they are read.

    Only the decoded rows are kept (a pose stream's poses, a camera topic's header stamps),
    never all of the messages' bytes at once.
    """

    def __init__(self, decode):
        self.decode = decode
        self.parts, self.counts, self.receive = [], [], []
        self.pending, self.pending_bytes = [], 0

    def add(self, timestamp, data):
        """Take one message; decode the batch once it is full."""
        self.receive.append(timestamp)
        if self.decode is None:
            return
        self.pending.append(data)
        self.pending_bytes += len(data)
        if len(self.pending) >= STREAM_BATCH_MESSAGES or self.pending_bytes >= BATCH_BYTES:
            self.flush()

    def flush(self):
        """Decode the messages held (at least one batch, empty if the topic is)."""
        if self.decode is not None and (self.pending or not self.parts):
            self.parts.append(self.decode(self.pending))
            self.counts.append(len(self.pending))
        self.pending, self.pending_bytes = [], 0

    @property
    def receive_ns(self):
        """Return the receive stamps of every message, ``(M,)`` int64."""
        return np.array(self.receive, np.int64)


def read_stream_topics(reader, run, stream_topic=True):
    """
    Read the stream topic, the at stamps topic and the static topic, decoding as they come.

    Parameters
    ----------
    reader : rosbags.rosbag2.Reader
        The input bag, open.
    run : Run
        What to read.
    stream_topic : bool
        Whether to read the stream topic itself (else only the other two).

    Returns
    -------
    StreamRead

    """
    msgtype = run.inputs[0].msgtype
    stream = _TopicBatches(lambda batch: decode_stream(msgtype, batch))
    at_header = run.at_stamps and run.stream.stamps == 'header'
    at = _TopicBatches(
        (lambda batch: header_stamps(run.at_stamps[0].msgtype, batch)) if at_header else None)
    static = _TopicBatches(lambda batch: decode_stream(TF_MESSAGE, batch))
    topics = ((stream, {c.id for c in run.inputs} if stream_topic else set()),
              (at, {c.id for c in run.at_stamps}), (static, {c.id for c in run.static}))
    selected = [c for c in reader.connections if any(c.id in ids for _, ids in topics)]
    for connection, timestamp, data in read_messages(reader, selected, run.input_bag):
        # The at stamps topic may be the stream topic itself.
        for batches, ids in topics:
            if connection.id in ids:
                batches.add(timestamp, data)
    for batches, _ in topics:
        batches.flush()
    requested, requested_skipped = None, ()
    if run.at_stamps:
        header = join_header_stamps(at.parts, at.counts) if at_header else None
        requested, requested_skipped = requested_stamps(header, at.receive_ns,
                                                        run.stream.stamps)
    return StreamRead(
        stream=join_streams(stream.parts, stream.counts) if stream_topic else None,
        receive_ns=stream.receive_ns,
        requested=requested, requested_skipped=requested_skipped,
        static=join_streams(static.parts, static.counts) if run.static else None)


@dataclass(frozen=True, eq=False)
class StreamRead:
    """
    What a stream run reads of its bag.

    Attributes
    ----------
    stream : PoseStream, OdometryStream or TransformStream or None
        The stream topic, decoded (None if it was not read).
    receive_ns : ndarray of int64, shape (messages,)
        Its receive stamps.
    requested : ndarray of int64 or None
        The sorted stamps of the at stamps topic, if any.
    requested_skipped : tuple of SkippedRow
        Its messages left out.
    static : TransformStream or None
        The static topic's transforms, for a TFMessage stream of a bag that has the topic.

    """

    stream: object
    receive_ns: np.ndarray
    requested: object
    requested_skipped: tuple
    static: object


def _stream_tally(prepared, receive_ns, processed):
    tally = Tally()
    tally.processed = processed
    tally.skipped = [SkippedMessage(row.index, int(receive_ns[row.index]), row.reason)
                     for row in prepared.skipped_rows]
    tally.output_poses = prepared.samples
    tally.output_msgtype = prepared.output.msgtype
    tally.stream = prepared.report
    return tally


def _tally_reports(tally, prepared, requested_skipped, at_topic):
    """Count what the core changed, once the output is written; then the topics' notes."""
    for label, report in stream_reports(prepared):
        tally.add_report(label, report.perturbed_knots, report.fallback_reasons,
                         report.warnings)
    side_topic_warnings(tally, requested_skipped, prepared.static_skipped, at_topic)


def side_topic_warnings(tally, requested_skipped, static_skipped, at_topic):
    """Note in ``tally`` the messages of the at stamps and static topics left out."""
    tally.warnings.extend(f'{at_topic} message {row.index}: skipped, {row.reason}'
                          for row in requested_skipped)
    tally.warnings.extend(f'{STATIC_TOPIC} message {row.index}: skipped, {row.reason}'
                          for row in static_skipped)


def copied_items(reader, copies, input_bag, tally):
    """
    Yield the messages to copy, in time order; count in ``tally`` those no bag can hold.

    Parameters
    ----------
    reader : rosbags.rosbag2.Reader
        The input bag, open.
    copies : dict
        The output connection of each input connection id to copy.
    input_bag : Path
        The input bag, for errors.
    tally : Tally
        Counts ``uncopied``.

    Yields
    ------
    timestamp : int
    connection : Connection
        Of the output bag.
    data : bytes

    """
    selected = [c for c in reader.connections if c.id in copies]
    if not selected:
        return
    for connection, timestamp, data in read_messages(reader, selected, input_bag):
        if timestamp < 0:
            tally.uncopied += 1
            continue
        yield timestamp, copies[connection.id], data


class MergedWriter:
    """
    Write the output's chunks and the copied messages merged in time.

    The order is ``heapq.merge``'s of the output's messages before the copies (at equal
    stamps, the output's first), each input in time order; the output's messages between two
    copies are written with one ``write_messages`` call.
    """

    def __init__(self, writer, output, copied, progress=None, total=0):
        """Write on ``writer``: ``output`` (a connection) and the ``copied`` items."""
        self.writer, self.output, self.progress, self.total = writer, output, progress, total
        self.copied = copied
        self.pending = next(copied, None)
        self.written = self.copies = 0

    def _advance(self, count):
        # The callback is called once per message written, as on the keyframe topics' path.
        if self.progress is not None:
            done = self.written + self.copies
            for step in range(done - count + 1, done + 1):
                self.progress(step, self.total)

    def _write_output(self, stamps, messages):
        write_messages(self.writer, self.output, stamps, messages)
        self.written += len(messages)
        self._advance(len(messages))

    def _write_copy(self):
        timestamp, connection, data = self.pending
        self.writer.write(connection, timestamp, data)
        self.copies += 1
        self._advance(1)
        self.pending = next(self.copied, None)

    def chunk(self, stamps, messages):
        """Write one chunk of the output, ``stamps`` (list of int) in time order."""
        lo = 0
        while self.pending is not None and self.pending[0] < stamps[-1]:
            hi = bisect_right(stamps, self.pending[0], lo)
            if hi > lo:
                self._write_output(stamps[lo:hi], messages[lo:hi])
                lo = hi
            self._write_copy()
        self._write_output(stamps[lo:], messages[lo:])

    def finish(self):
        """Write the copies after the output's last message."""
        while self.pending is not None:
            self._write_copy()


def _check_space(planned, output_bag):
    """Refuse an output larger than the free space of the output's file system, unwritten."""
    directory = output_bag.parent
    try:
        free = shutil.disk_usage(directory).free
    except OSError as error:
        raise BagToolError(f'cannot write into {directory}: {os_reason(error)}') from None
    if planned.output_bytes > free:
        raise BagToolError(
            f'the output would take at least {planned.output_bytes} bytes '
            f'({int(planned.plan.counts[planned.reasons == ""].sum())} samples of '
            f'{planned.output.msgtype}), more than the {free} bytes free in {directory}; '
            'nothing was computed')


def write_stream_topic(reader, writer, run):
    """
    Read the whole stream, resample it, and write it merged in time with the copies.

    Parameters
    ----------
    reader : rosbags.rosbag2.Reader
        The input bag, open.
    writer : rosbags.rosbag2.Writer
        The output bag, open.
    run : Run
        What to read and write (``processing.Run``).

    Returns
    -------
    Tally

    Raises
    ------
    BagToolError
        A stream that cannot be read as asked, or an output larger than the free space.

    """
    read = read_stream_topics(reader, run)
    try:
        planned = plan_stream(run.inputs[0].msgtype, read.stream, read.receive_ns, run.stream,
                              read.requested, read.static)
    except StreamInputError as error:
        raise BagToolError(f'topic {run.options.topics.topic}: {error}') from None
    _check_space(planned, run.output_bag)
    requested_skipped = read.requested_skipped
    receive_ns = read.receive_ns
    # The decoded messages, and the poses of the timeline, go before the motions are fitted.
    del read
    prepared = fit_stream(planned, run.stream)
    del planned
    tally = _stream_tally(prepared, receive_ns, len(receive_ns))
    output = writer.add_connection(run.options.topics.output_topic, prepared.output.msgtype,
                                   typestore=TYPESTORE,
                                   offered_qos_profiles=run.inputs[0].ext.offered_qos_profiles)
    copies = copy_connections(reader, writer, {c.id for c in run.inputs}, run)
    total = prepared.messages + sum(c.msgcount for c in reader.connections if c.id in copies)
    merged = MergedWriter(writer, output, copied_items(reader, copies, run.input_bag, tally),
                          run.progress, total)
    for chunk_ns, chunk in encoded_messages(prepared):
        merged.chunk(chunk_ns.tolist(), chunk)
    merged.finish()
    tally.written, tally.copied = merged.written, merged.copies
    _tally_reports(tally, prepared, requested_skipped, run.options.stream.at_stamps)
    return tally
