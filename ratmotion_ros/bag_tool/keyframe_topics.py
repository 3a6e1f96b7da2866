"""
A keyframe topic: every PoseArray or Path message becomes one trajectory message of its type.

The messages follow the node's rules (:mod:`ratmotion_ros.keyframe_messages`). The core's
per-call overhead dominates for the short keyframe sequences a bag holds, so messages are
read in batches (of every topic written, in the input's order), decoded, and solved and
sampled together in ``sample_motions`` calls (:func:`convert_messages`); the trajectories are
then encoded and written one at a time. The size of every trajectory is known from the
keyframe count before anything is computed, so a message whose output would exceed the cap is
skipped, and no core call samples more than the cap.
"""

from dataclasses import dataclass
from typing import Iterator, Sequence, Union

from msg_adapters import AdapterError
from msg_adapters.rosbags_msgs import TYPESTORE

from .errors import BagToolError
from .reader import definition
from .reader import read_messages
from .summary import Tally
from ..core import MotionInputError
from ..core import sample_count
from ..core import sample_motions
from ..keyframe_messages import decode_keyframes
from ..keyframe_messages import KeyframeMessage
from ..limits import MAX_OUTPUT_BYTES

# Messages are read in batches of at most this many (of every selected topic) or, past the
# message that crosses it, this many bytes: few core calls per batch, bounded memory
# (doc/design-notes.md, Bag tool).
BATCH_MESSAGES = 128
BATCH_BYTES = 4 << 20
# A receive time before 1970: rosbag2's sqlite3 storage can hold it, its mcap storage cannot
# (log times are unsigned). Such a message is written to neither.
NEGATIVE_RECEIVE = 'its receive time is negative, which no bag log time can hold'


@dataclass(frozen=True)
class Conversion:
    """
    What became of one keyframe message.

    Attributes
    ----------
    data : bytes or None
        The serialized trajectory message, None if the input was skipped.
    skip_reason : str
        Why the input was skipped; empty if it was converted.
    output_poses : int
        Poses in the trajectory (0 if skipped).
    perturbed_knots : tuple of int
        Knots whose curvature data the core changed.
    fallback_segments : tuple of int
        Segments built by the fallback construction.
    fallback_reasons : tuple of str
        The core's reason for each of ``fallback_segments``.
    warnings : tuple of str
        The core's notes on the input.

    """

    data: bytes = None
    skip_reason: str = ''
    output_poses: int = 0
    perturbed_knots: tuple = ()
    fallback_segments: tuple = ()
    fallback_reasons: tuple = ()
    warnings: tuple = ()


@dataclass(frozen=True)
class _Decoded:
    """A keyframe message ready for the core, and the size its trajectory will have."""

    keyframes: KeyframeMessage
    output_bytes: int


def _decoded(msgtype, data, samples_per_segment, scheme, max_output_bytes):
    """Return the message as ``_Decoded``, or the reason (str) to skip it without computing."""
    try:
        keyframes = decode_keyframes(msgtype, data)
    except AdapterError as error:
        return str(error)
    # Fewer than 2 keyframes give no trajectory; the core says why.
    poses = sample_count(max(keyframes.count, 1), samples_per_segment, scheme)
    output_bytes = keyframes.trajectory_size(poses)
    if output_bytes > max_output_bytes:
        return (f'its trajectory of {poses} poses would take {output_bytes} bytes; the output '
                f'cap is {max_output_bytes} bytes (max output bytes)')
    return _Decoded(keyframes, output_bytes)


def convert_messages(msgtype: str, messages: Sequence[bytes], scheme: str,
                     samples_per_segment: int, max_output_bytes: int = MAX_OUTPUT_BYTES, *,
                     estimation: str = 'auto') -> Iterator[Conversion]:
    """
    Interpolate serialized keyframe messages of one type into serialized trajectories.

    The messages are decoded by this call. The iterator it returns solves and samples them in
    runs whose trajectories add up to at most ``max_output_bytes`` (one ``sample_motions``
    call per run) and encodes one trajectory per step, so a caller that writes each one out
    before the next holds at most one run's samples and one encoded message at a time.

    Parameters
    ----------
    msgtype : str
        One of ``keyframe_messages.KEYFRAME_TYPES``: ``geometry_msgs/msg/PoseArray`` or
        ``nav_msgs/msg/Path`` (whose pose stamps must increase strictly).
    messages : sequence of bytes-like
        CDR of the messages.
    scheme : str
        Interpolation scheme, one of the core's ``SCHEMES``.
    samples_per_segment : int
        Samples per segment, at least 1.
    max_output_bytes : int
        Largest encoded trajectory message; a message whose trajectory would be larger is
        skipped before it is computed.
    estimation : str
        How the core estimates the keyframes' derivatives, one of its ``ESTIMATIONS``.

    Returns
    -------
    iterator of Conversion
        Per message, in order: the trajectory and the core's report, or the reason the message
        was skipped (not CDR of the type; a trajectory over ``max_output_bytes``; keyframes
        the core rejects: NaN, zero quaternion, fewer than two poses, times not increasing; or
        a trajectory its message type cannot hold, such as stamps past the int32 seconds).

    """
    decoded = [_decoded(msgtype, data, samples_per_segment, scheme, max_output_bytes)
               for data in messages]
    return _converted(decoded, scheme, samples_per_segment, max_output_bytes, estimation)


def _runs(decoded, max_output_bytes):
    """Split ``decoded`` into consecutive runs whose trajectories fit ``max_output_bytes``."""
    run, run_bytes = [], 0
    for item in decoded:
        size = item.output_bytes if isinstance(item, _Decoded) else 0
        if run and run_bytes + size > max_output_bytes:
            yield run
            run, run_bytes = [], 0
        run.append(item)
        run_bytes += size
    if run:
        yield run


def _converted(decoded, scheme, samples_per_segment, max_output_bytes, estimation):
    """Yield the Conversion of every decoded message or skip reason, in order."""
    for run in _runs(decoded, max_output_bytes):
        valid = [item.keyframes for item in run if isinstance(item, _Decoded)]
        motions = iter(sample_motions(
            [(keyframes.positions, keyframes.quat_xyzw, keyframes.knots())
             for keyframes in valid], samples_per_segment, scheme=scheme, estimation=estimation))
        for item in run:
            if not isinstance(item, _Decoded):
                yield Conversion(skip_reason=item)
                continue
            yield _encoded(item.keyframes, next(motions))


def _encoded(keyframes, motion):
    if isinstance(motion, MotionInputError):
        return Conversion(skip_reason=str(motion))
    try:
        data = keyframes.trajectory(motion.u, motion.positions, motion.quat_xyzw)
    except AdapterError as error:
        return Conversion(skip_reason=f'its trajectory cannot be encoded: {error}')
    report = motion.report
    return Conversion(data=data, output_poses=len(motion.u),
                      perturbed_knots=tuple(report.perturbed_knots.tolist()),
                      fallback_segments=tuple(report.fallback_segments.tolist()),
                      fallback_reasons=tuple(report.fallback_reasons.tolist()),
                      warnings=report.warnings)


@dataclass(frozen=True)
class _Held:
    """A message read and held until its batch is converted and written."""

    is_input: bool
    connection_id: int
    timestamp: int
    data: Union[bytes, memoryview]


class _BatchWriter:
    """
    Messages in read order, held until a batch is full, then converted and written in order.

    The other topics' messages are held with their batch so that the output is written in
    the input's order.
    """

    def __init__(self, writer, output, inputs, copies, fit, progress, total):
        self.writer, self.output, self.copies = writer, output, copies
        self.msgtype = inputs[0].msgtype
        self.input_ids = {c.id for c in inputs}
        self.fit, self.progress, self.total = fit, progress, total
        self.tally = Tally()
        self.held = []
        self.held_bytes = 0
        self.done = 0

    def add(self, connection, timestamp, data):
        self.held.append(_Held(connection.id in self.input_ids, connection.id, timestamp, data))
        self.held_bytes += len(data)
        if len(self.held) >= BATCH_MESSAGES or self.held_bytes >= BATCH_BYTES:
            self.flush()

    def flush(self):
        """Convert and write the held messages."""
        held, self.held, self.held_bytes = self.held, [], 0
        fit = self.fit
        conversions = convert_messages(
            self.msgtype, [item.data for item in held if item.is_input], fit.scheme,
            fit.samples_per_segment, fit.max_output_bytes, estimation=fit.estimation)
        self.write(held, conversions)

    def write(self, held, conversions):
        """Write ``held`` in order: the keyframe messages as their ``conversions``."""
        for item in held:
            if item.is_input:
                conversion = next(conversions)
                if item.timestamp < 0 and conversion.data is not None:
                    conversion = Conversion(skip_reason=NEGATIVE_RECEIVE)
                self.tally.add(conversion, item.timestamp)
                if conversion.data is not None:
                    self.writer.write(self.output, item.timestamp, conversion.data)
            elif item.timestamp < 0:
                self.tally.uncopied += 1
            else:
                self.writer.write(self.copies[item.connection_id], item.timestamp, item.data)
                self.tally.copied += 1
            self.done += 1
            if self.progress is not None:
                self.progress(self.done, self.total)


def copy_connections(reader, writer, skipped_ids, run):
    """
    Map the id of every input connection to copy to its output connection.

    Parameters
    ----------
    reader : rosbags.rosbag2.Reader
        The input bag, open.
    writer : rosbags.rosbag2.Writer
        The output bag, open.
    skipped_ids : set of int
        The connections not to copy: the input topic's.
    run : Run
        The run (``processing.Run``): whether to copy, and the output topic.

    Returns
    -------
    dict of int to Connection

    Raises
    ------
    BagToolError
        The output topic is one that would be copied, or a copied connection has no
        definition to write.

    """
    copies = {}
    if not run.options.topics.copy_other_topics:
        return copies
    output_topic = run.options.topics.output_topic
    for connection in reader.connections:
        if connection.id in skipped_ids:
            continue
        if connection.topic == output_topic:
            raise BagToolError(f'output topic {output_topic} is also a topic of the input '
                               'bag that --copy-other-topics would copy')
        msgdef, digest = definition(connection)
        copies[connection.id] = writer.add_connection(
            connection.topic, connection.msgtype, msgdef=msgdef, rihs01=digest,
            serialization_format=connection.ext.serialization_format,
            offered_qos_profiles=connection.ext.offered_qos_profiles)
    return copies


def write_keyframe_topic(reader, writer, run):
    """
    Write the trajectories of a keyframe topic, and the copies, in the input's order.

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

    """
    input_ids = {c.id for c in run.inputs}
    output = writer.add_connection(run.options.topics.output_topic, run.inputs[0].msgtype,
                                   typestore=TYPESTORE,
                                   offered_qos_profiles=run.inputs[0].ext.offered_qos_profiles)
    copies = copy_connections(reader, writer, input_ids, run)
    selected = [c for c in reader.connections if c.id in input_ids or c.id in copies]
    batches = _BatchWriter(writer, output, run.inputs, copies, run.options.fit, run.progress,
                           sum(c.msgcount for c in selected))
    for connection, timestamp, data in read_messages(reader, selected, run.input_bag):
        batches.add(connection, timestamp, data)
    batches.flush()
    batches.tally.output_msgtype = run.inputs[0].msgtype
    return batches.tally
