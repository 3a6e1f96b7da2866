"""
Bag in, bag out: every keyframe message on one topic becomes a trajectory message.

The library half of ``ratmotion_bag`` (the CLI is :mod:`ratmotion_ros.bag_tool.cli`): it raises
:class:`BagToolError` with a full message for anything that stops the run, and returns a
:class:`BagSummary` otherwise. Invalid keyframe messages are skipped and counted, not fatal.

The output is written into a hidden temporary directory beside the output path and renamed into
place only once the writer has closed it, so an interrupted or failed run leaves nothing that
looks like a complete bag: the temporary directory is removed on any exception, Ctrl-C included.
"""

from concurrent.futures import ThreadPoolExecutor
from dataclasses import dataclass
import os
from pathlib import Path
import re
import shutil
import tempfile
import time

from msg_adapters.rosbags_msgs import TYPESTORE
from rosbags.interfaces import MessageDefinitionFormat
from rosbags.rosbag2 import Reader
from rosbags.rosbag2 import ReaderError
from rosbags.rosbag2 import StoragePlugin
from rosbags.rosbag2 import Writer
from rosbags.rosbag2 import WriterError

from .conversion import CODECS
from .conversion import convert_messages
from .writeback import start_writeback
from ..core import SCHEMES

STORAGES = {'sqlite3': StoragePlugin.SQLITE3, 'mcap': StoragePlugin.MCAP}
# Messages are read in batches of at most this many (of every selected topic) or, past the
# message that crosses it, this many bytes: one core call per batch, bounded memory. For 1,000
# PoseArrays of 100 keyframes (benchmarks/bench_bag_tool.py), batches of 128 took the tool
# 0.25 s at best and 0.29 s in the median of 7 runs here, against 0.27 and 0.33 s with 64
# and 0.27 and 0.32 s with 256.
BATCH_MESSAGES = 128
BATCH_BYTES = 4 << 20
# rosbag2 metadata version 9 is the one ROS 2 Jazzy writes.
BAG_VERSION = 9
# A fully qualified ROS 2 topic name: '/'-separated tokens that do not start with a digit.
_TOPIC_NAME = re.compile(r'(/[A-Za-z_][A-Za-z0-9_]*)+')


class BagToolError(Exception):
    """A run that cannot start or finish: bad arguments, unreadable input, unwritable output."""


@dataclass(frozen=True)
class SkippedMessage:
    """
    A keyframe message that produced no trajectory.

    Attributes
    ----------
    index : int
        Position of the message among the topic's messages, from 0.
    timestamp_ns : int
        Its receive timestamp in the bag.
    reason : str
        Why it was skipped.

    """

    index: int
    timestamp_ns: int
    reason: str


@dataclass(frozen=True)
class BagSummary:
    """
    Outcome of :func:`process_bag`.

    Attributes
    ----------
    output_bag : str
        The bag written.
    topic, msgtype, output_topic : str
        Input topic, its message type (also the output's) and the output topic.
    processed : int
        Keyframe messages read.
    written : int
        Trajectory messages written.
    skipped : tuple of SkippedMessage
        Messages that gave no trajectory, with their reasons.
    output_poses : int
        Poses in all trajectories together.
    perturbed_knots : int
        Knots whose curvature data the core changed, over all messages.
    fallback_segments : int
        Segments built by the fallback construction, over all messages.
    adjusted_messages : int
        Messages with at least one perturbed knot or fallback segment.
    warnings : tuple of str
        The core's notes, each prefixed with the message index.
    copied : int
        Messages of other topics copied byte for byte.
    elapsed_s : float
        Wall time of the run.

    """

    output_bag: str
    topic: str
    msgtype: str
    output_topic: str
    processed: int
    written: int
    skipped: tuple
    output_poses: int
    perturbed_knots: int
    fallback_segments: int
    adjusted_messages: int
    warnings: tuple
    copied: int
    elapsed_s: float


def _check_arguments(topic, output_topic, scheme, samples_per_segment, storage):
    for name, value in (('topic', topic), ('output topic', output_topic)):
        if not isinstance(value, str) or not _TOPIC_NAME.fullmatch(value):
            raise BagToolError(f'{name} {value!r} is not a fully qualified ROS 2 topic name '
                               '(like /keyframes)')
    if scheme not in SCHEMES:
        raise BagToolError(f'scheme {scheme!r} is not one of {", ".join(SCHEMES)}')
    if isinstance(samples_per_segment, bool) or not isinstance(samples_per_segment, int) \
            or samples_per_segment < 1:
        raise BagToolError(
            f'samples per segment must be an integer >= 1, got {samples_per_segment!r}')
    if storage not in STORAGES:
        raise BagToolError(f'storage {storage!r} is not one of {", ".join(STORAGES)}')


def _open_reader(input_bag):
    if not input_bag.exists():
        raise BagToolError(f'input bag {input_bag} does not exist')
    try:
        reader = Reader(input_bag)
        reader.open()
    except (ReaderError, OSError) as error:
        raise BagToolError(f'cannot read input bag {input_bag}: {error}') from None
    return reader


def _input_connections(reader, input_bag, topic):
    connections = [c for c in reader.connections if c.topic == topic]
    if not connections:
        available = ', '.join(f'{c.topic} ({c.msgtype})' for c in reader.connections) or 'none'
        raise BagToolError(f'topic {topic} is not in {input_bag}; its topics: {available}')
    msgtypes = sorted({c.msgtype for c in connections})
    if len(msgtypes) > 1 or msgtypes[0] not in CODECS:
        raise BagToolError(f'topic {topic} has type {" and ".join(msgtypes)}; supported: '
                           f'{" or ".join(CODECS)}')
    return connections


def _definition(connection):
    """Message definition and type hash to write for a copied connection."""
    msgdef, digest = connection.msgdef, connection.digest
    if msgdef.format != MessageDefinitionFormat.NONE and msgdef.data and digest:
        return msgdef.data, digest
    # Bags before rosbag2 version 7 store no type hash, and some no definition: Jazzy's
    # typestore knows the standard types.
    if connection.msgtype not in TYPESTORE.fielddefs:
        raise BagToolError(
            f'cannot copy topic {connection.topic}: the bag stores no message definition or '
            f'type hash for {connection.msgtype}, and it is not a standard ROS 2 Jazzy type; '
            'run without --copy-other-topics')
    return (TYPESTORE.generate_msgdef(connection.msgtype, ros_version=2)[0],
            TYPESTORE.hash_rihs01(connection.msgtype))


def _staging_dir(output_bag):
    if output_bag.exists() or output_bag.is_symlink():
        raise BagToolError(f'output bag {output_bag} exists already; not overwriting it')
    parent = output_bag.parent
    if not parent.is_dir():
        raise BagToolError(f'directory {parent} of the output bag does not exist')
    try:
        return Path(tempfile.mkdtemp(prefix=f'.{output_bag.name}.', suffix='.partial',
                                     dir=parent))
    except OSError as error:
        raise BagToolError(f'cannot write into {parent}: {error}') from None


class _Tally:
    """Counts of a run, turned into a BagSummary at the end."""

    def __init__(self):
        self.processed = self.written = self.copied = self.output_poses = 0
        self.perturbed_knots = self.fallback_segments = self.adjusted_messages = 0
        self.skipped = []
        self.warnings = []

    def add(self, conversion, timestamp):
        index = self.processed
        self.processed += 1
        if conversion.data is None:
            self.skipped.append(SkippedMessage(index, timestamp, conversion.skip_reason))
            return
        self.written += 1
        self.output_poses += conversion.output_poses
        self.perturbed_knots += len(conversion.perturbed_knots)
        self.fallback_segments += len(conversion.fallback_segments)
        self.adjusted_messages += bool(conversion.perturbed_knots or
                                       conversion.fallback_segments)
        self.warnings.extend(f'message {index}: {text}' for text in conversion.warnings)


class _BatchWriter:
    """
    Messages in read order, held until a batch is full, then converted and written in order.

    The keyframe messages of a batch are converted (decoded, solved, sampled and encoded) on
    the worker thread while this thread writes the batch before them: the core's compiled
    loops and sqlite release the GIL, so both cores work. The other topics' messages are held
    with their batch so that the output is written in the input's order.
    """

    def __init__(self, writer, output, inputs, copies, options, progress, total, executor):
        self.writer, self.output, self.copies = writer, output, copies
        self.msgtype = inputs[0].msgtype
        self.input_ids = {c.id for c in inputs}
        self.options, self.progress, self.total = options, progress, total
        self.executor = executor
        self.tally = _Tally()
        self.held = []
        self.held_bytes = 0
        self.pending = None
        self.done = 0

    def add(self, connection, timestamp, data):
        self.held.append((connection.id in self.input_ids, connection.id, timestamp, data))
        self.held_bytes += len(data)
        if len(self.held) >= BATCH_MESSAGES or self.held_bytes >= BATCH_BYTES:
            self.flush()

    def flush(self):
        """Start converting the held messages, then write the batch before them."""
        held, self.held, self.held_bytes = self.held, [], 0
        inputs = [data for is_input, _, _, data in held if is_input]
        converting = self.executor.submit(_converted, self.msgtype, inputs, self.options)
        self._write_pending()
        self.pending = held, converting

    def finish(self):
        """Convert and write everything still held."""
        if self.held:
            self.flush()
        self._write_pending()

    def _write_pending(self):
        if self.pending is None:
            return
        (held, converting), self.pending = self.pending, None
        conversions = iter(converting.result())
        for is_input, connection_id, timestamp, data in held:
            if is_input:
                conversion = next(conversions)
                self.tally.add(conversion, timestamp)
                if conversion.data is not None:
                    self.writer.write(self.output, timestamp, conversion.data)
            else:
                self.writer.write(self.copies[connection_id], timestamp, data)
                self.tally.copied += 1
            self.done += 1
            if self.progress is not None:
                self.progress(self.done, self.total)
        start_writeback(self.writer.path)


def _converted(msgtype, messages, options):
    # Encoding here too measured faster than on the writing thread: 0.24 s against 0.25 to
    # 0.28 s in the median for the benchmark's 1,000 messages.
    return list(convert_messages(msgtype, messages, *options))


def _write(reader, writer, inputs, copy_other_topics, output_topic, options, progress):
    input_ids = {c.id for c in inputs}
    output = writer.add_connection(output_topic, inputs[0].msgtype, typestore=TYPESTORE,
                                   offered_qos_profiles=inputs[0].ext.offered_qos_profiles)
    copies = {}
    if copy_other_topics:
        for connection in reader.connections:
            if connection.id in input_ids:
                continue
            if connection.topic == output_topic:
                raise BagToolError(f'output topic {output_topic} is also a topic of the input '
                                   'bag that --copy-other-topics would copy')
            msgdef, digest = _definition(connection)
            copies[connection.id] = writer.add_connection(
                connection.topic, connection.msgtype, msgdef=msgdef, rihs01=digest,
                serialization_format=connection.ext.serialization_format,
                offered_qos_profiles=connection.ext.offered_qos_profiles)
    selected = [c for c in reader.connections if c.id in input_ids or c.id in copies]
    executor = ThreadPoolExecutor(max_workers=1, thread_name_prefix='ratmotion_bag')
    try:
        batches = _BatchWriter(writer, output, inputs, copies, options, progress,
                               sum(c.msgcount for c in selected), executor)
        for connection, timestamp, data in reader.messages(selected):
            batches.add(connection, timestamp, data)
        batches.finish()
    finally:
        # On an error or Ctrl-C: drop the batch not started, wait for the one running.
        executor.shutdown(cancel_futures=True)
    return batches.tally


def process_bag(input_bag, output_bag, *, topic='/keyframes', output_topic='/trajectory',
                scheme='g2', samples_per_segment=20, storage='sqlite3', copy_other_topics=False,
                progress=None):
    """
    Write a bag with one trajectory message per valid keyframe message of ``topic``.

    Parameters
    ----------
    input_bag : str or os.PathLike
        A rosbag2 directory (any version rosbags reads, sqlite3 or mcap) or a single
        ``.db3`` / ``.mcap`` file.
    output_bag : str or os.PathLike
        The bag directory to create; it must not exist.
    topic : str
        Topic of ``geometry_msgs/msg/PoseArray`` or ``nav_msgs/msg/Path`` keyframes.
    output_topic : str
        Topic of the trajectories, of the input's type.
    scheme : str
        Interpolation scheme, one of the core's ``SCHEMES``.
    samples_per_segment : int
        Samples per segment: N + 1 keyframes give N * samples_per_segment + 1 poses.
    storage : str
        Storage of the output bag, ``'sqlite3'`` or ``'mcap'``.
    copy_other_topics : bool
        Also copy every other topic's messages byte for byte, with their types, definitions
        and QoS profiles (the keyframe topic itself is not copied).
    progress : callable, optional
        Called as ``progress(done, total)`` after every message written, copied or skipped.

    Returns
    -------
    BagSummary
        Counts, skipped messages with their reasons, and the core's reports.

    Raises
    ------
    BagToolError
        Bad arguments, a missing or unreadable input, an unknown topic or one of an
        unsupported type, an existing output, or a failure to write.

    """
    start = time.perf_counter()
    _check_arguments(topic, output_topic, scheme, samples_per_segment, storage)
    input_bag, output_bag = Path(input_bag), Path(output_bag)
    reader = _open_reader(input_bag)
    try:
        inputs = _input_connections(reader, input_bag, topic)
        staging = _staging_dir(output_bag)
        try:
            writer = Writer(staging / output_bag.name, version=BAG_VERSION,
                            storage_plugin=STORAGES[storage])
            writer.open()
            try:
                tally = _write(reader, writer, inputs, copy_other_topics, output_topic,
                               (scheme, samples_per_segment), progress)
            except BaseException:
                writer.abort()
                raise
            writer.close()
            # A rename cannot refuse to replace an empty directory, so check just before it.
            if output_bag.exists():
                raise BagToolError(f'output bag {output_bag} appeared while writing; not '
                                   'overwriting it')
            os.rename(staging / output_bag.name, output_bag)
        except (ReaderError, WriterError, OSError) as error:
            raise BagToolError(f'failed writing {output_bag} from {input_bag}: {error}') \
                from None
        finally:
            shutil.rmtree(staging, ignore_errors=True)
    finally:
        reader.close()
    return BagSummary(
        output_bag=str(output_bag), topic=topic, msgtype=inputs[0].msgtype,
        output_topic=output_topic, processed=tally.processed, written=tally.written,
        skipped=tuple(tally.skipped), output_poses=tally.output_poses,
        perturbed_knots=tally.perturbed_knots, fallback_segments=tally.fallback_segments,
        adjusted_messages=tally.adjusted_messages, warnings=tuple(tally.warnings),
        copied=tally.copied, elapsed_s=time.perf_counter() - start)
