"""
Bag in, bag out: keyframe messages, or a whole pose stream, of one topic become trajectories.

The library half of ``ratmotion_bag`` (the CLI is :mod:`ratmotion_ros.bag_tool.cli`): it raises
:class:`BagToolError` with a full message for anything that stops the run,
:class:`NothingWrittenError` when no output message could be written, and returns a
:class:`BagSummary` otherwise. Invalid keyframe messages, and messages whose trajectory would
exceed the output cap or cannot be encoded, are skipped and listed, not fatal.

A PoseArray or Path topic is read in batches and each message converted on its own
(:mod:`.conversion`). A stream topic is read whole (its messages are one motion, in the order of
their stamps), prepared by :mod:`.streams` and written chunk by chunk, merged in time with the
copied topics, which a second pass over the bag reads.

The output is written into a hidden staging directory beside the output path, named
``.ratmotion_bag.PID.RANDOM.partial`` after the writing process, and renamed into place
only once the writer has closed it, so an interrupted or failed run leaves nothing that looks
like a complete bag: the staging directory is removed on any exception, Ctrl-C included. One
that a killed process left behind is removed by :func:`remove_stale_staging`.
"""

from bisect import bisect_right
from contextlib import suppress
from dataclasses import dataclass
import errno
import math
import os
from pathlib import Path
import re
import shutil
import sqlite3
import tempfile
import time

from msg_adapters.rosbags_msgs import TYPESTORE
from msg_adapters.stamps import MAX_DURATION_NS
from msg_adapters.stamps import NS_PER_S
from msg_adapters.stream_data import join_streams
import numpy as np
from rosbags.interfaces import MessageDefinitionFormat
from rosbags.interfaces import Nodetype
from rosbags.rosbag2 import Reader
from rosbags.rosbag2 import ReaderError
from rosbags.rosbag2 import StoragePlugin
from rosbags.rosbag2 import Writer
from rosbags.rosbag2 import WriterError

from .bulk_write import write_messages
from .conversion import CODECS
from .conversion import Conversion
from .conversion import convert_messages
from .conversion import OWN_OUTPUT_TYPES
from .conversion import smallest_output_bytes
from .stream_input import CHILDLESS_TYPES
from .stream_input import decode_stream
from .stream_input import FRAME_PAIR_TYPES
from .stream_input import header_stamps
from .stream_input import join_header_stamps
from .stream_input import requested_stamps
from .stream_input import STAMPS
from .stream_input import STATIC_TOPIC
from .stream_input import STREAM_TYPES
from .stream_input import StreamInputError
from .stream_input import TF_MESSAGE
from .stream_outputs import Frames
from .stream_outputs import OUTPUTS
from .streams import DEFAULT_CHILD_FRAME
from .streams import DEFAULT_MAX_GAP_S
from .streams import encoded_messages
from .streams import fit_stream
from .streams import plan_stream
from .streams import stream_reports
from .streams import StreamOptions
from ..core import ESTIMATIONS
from ..core import SCHEMES
from ..core.constants import DEGENERATE_FALLBACK, FALLBACK_REASONS, PAUSE_FALLBACK
from ..limits import MAX_OUTPUT_BYTES

STORAGES = {'sqlite3': StoragePlugin.SQLITE3, 'mcap': StoragePlugin.MCAP}
# Messages are read in batches of at most this many (of every selected topic) or, past the
# message that crosses it, this many bytes: few core calls per batch, bounded memory
# (doc/design-notes.md, Bag tool).
BATCH_MESSAGES = 128
BATCH_BYTES = 4 << 20
# A stream topic's messages are decoded in batches of at most this many (or BATCH_BYTES) as
# they are read: its rows are kept, its bytes are not.
STREAM_BATCH_MESSAGES = 1 << 16
# rosbag2 metadata version 9 is the one ROS 2 Jazzy writes.
BAG_VERSION = 9
# A fully qualified ROS 2 topic name: '/'-separated tokens that do not start with a digit.
_TOPIC_NAME = re.compile(r'(/[A-Za-z_][A-Za-z0-9_]*)+')
# A staging directory: the tool's name, the writer's pid, mkdtemp's 8 random characters.
_STAGING_PREFIX = '.ratmotion_bag.'
_STAGING_SUFFIX = '.partial'
_STAGING = re.compile(r'\.ratmotion_bag\.(?P<pid>[0-9]+)\.[a-z0-9_]{8}\.partial')
# The longest name the writer gives a file of the bag, after the bag's name, per storage.
_LONGEST_SUFFIX = {'sqlite3': '.db3-journal', 'mcap': '.mcap'}
# SQLite's unix VFS opens no longer path (MAX_PATHNAME in sqlite3.c).
SQLITE_MAX_PATH = 512
# The finest --rate: one sample a nanosecond, the resolution of a stamp. The coarsest: one a
# span of ROS times, the longest period that stamps' nanosecond arithmetic holds. --max-gap
# lies in the same range of durations.
MAX_RATE_HZ = 1e9
MAX_GAP_S = MAX_DURATION_NS / NS_PER_S
MIN_RATE_HZ = 1.0 / MAX_GAP_S
MIN_GAP_S = 1.0 / NS_PER_S
# A receive time before 1970: rosbag2's sqlite3 storage can hold it, its mcap storage cannot
# (log times are unsigned). Such a message is written to neither.
NEGATIVE_RECEIVE = 'its receive time is negative, which no bag log time can hold'
# Every --output-type: the keyframe types' own, then the streams'.
OUTPUT_TYPES = tuple(OWN_OUTPUT_TYPES.values()) + tuple(
    name for name in OUTPUTS if name not in OWN_OUTPUT_TYPES.values())


class BagToolError(Exception):
    """A run that cannot start or finish: bad arguments, unreadable input, unwritable output."""


class NothingWrittenError(BagToolError):
    """
    A run that read its input but could write no output message; no output bag is left.

    Attributes
    ----------
    summary : BagSummary
        What the run found, with every message or motion skipped and why.

    """

    def __init__(self, summary):
        hint = summary.stream.burst_hint if summary.stream is not None else ''
        super().__init__(f'no output message could be written to {summary.output_topic}; no '
                         f'output bag was left at {summary.output_bag}'
                         + (f' ({hint})' if hint else ''))
        self.summary = summary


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
        Segments built by the fallback construction for a reason other than degenerate data
        or a pause (expected paths, counted apart), over all messages.
    adjusted_messages : int
        Messages (motions, for a stream topic) with at least one perturbed knot or one of the
        ``fallback_segments``.
    warnings : tuple of str
        The core's notes, each prefixed with the message index.
    copied : int
        Messages of other topics copied byte for byte.
    elapsed_s : float
        Wall time of the run.
    output_msgtype : str
        The output's message type (the input's for PoseArray and Path).
    stream : StreamReport or None
        For a stream topic: its keyframes, motions, gaps, duplicates, conflicts, requested
        stamps and skipped motions.
    fallback_reasons : tuple of (str, int)
        The ``fallback_segments`` by the core's reason (e.g. ``('shape', 1)``), sorted by
        reason.
    degenerate_segments, pause_segments : int
        The segments that fell back on degenerate data (a rotation about one fixed axis, as
        every planar motion has) or at a pause.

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
    output_msgtype: str = ''
    stream: object = None
    fallback_reasons: tuple = ()
    degenerate_segments: int = 0
    pause_segments: int = 0


@dataclass(frozen=True)
class ConversionOptions:
    """
    How every keyframe message of a run is converted.

    Attributes
    ----------
    scheme : str
        Interpolation scheme, one of the core's ``SCHEMES``.
    samples_per_segment : int
        Samples per segment.
    max_output_bytes : int
        Largest encoded trajectory message.
    estimation : str
        How the core estimates the keyframes' derivatives, one of its ``ESTIMATIONS``.

    """

    scheme: str
    samples_per_segment: int
    max_output_bytes: int
    estimation: str


@dataclass(frozen=True)
class RemovedStaging:
    """
    A staging directory of a process that no longer runs, removed by a later run.

    Attributes
    ----------
    path : str
        The directory.
    pid : int
        The process that created it.

    """

    path: str
    pid: int


def _is_count(value):
    return isinstance(value, int) and not isinstance(value, bool) and value >= 1


@dataclass(frozen=True)
class StreamArguments:
    """
    The stream options of a run as given: None for every one left out.

    Attributes
    ----------
    output_type : str or None
    stamps : str or None
    frames : tuple of str or None
    max_gap : float or None
    rate : float or None
    at_stamps : str or None
    child_frame : str or None

    """

    output_type: str = None
    stamps: str = None
    frames: tuple = None
    max_gap: float = None
    rate: float = None
    at_stamps: str = None
    child_frame: str = None

    def given(self):
        """Return the names of the options given, output type aside."""
        return [name.replace('_', ' ') for name in ('stamps', 'frames', 'max_gap', 'rate',
                                                    'at_stamps', 'child_frame')
                if getattr(self, name) is not None]


def _is_real(value):
    return isinstance(value, (int, float)) and not isinstance(value, bool) and \
        math.isfinite(value)


def _check_stream_arguments(stream):
    if stream.output_type is not None and stream.output_type not in OUTPUT_TYPES:
        raise BagToolError(f'output type {stream.output_type!r} is not one of '
                           f'{", ".join(OUTPUT_TYPES)}')
    if stream.stamps is not None and stream.stamps not in STAMPS:
        raise BagToolError(f'stamps {stream.stamps!r} is not one of {", ".join(STAMPS)}')
    frames = stream.frames
    if frames is not None and (isinstance(frames, str) or not isinstance(frames, (tuple, list))
                               or len(frames) != 2 or
                               not all(isinstance(f, str) and f for f in frames)):
        raise BagToolError(f'frames must be two non-empty frame ids (PARENT CHILD), got '
                           f'{frames!r}')
    if stream.max_gap is not None and not (_is_real(stream.max_gap) and
                                           MIN_GAP_S <= stream.max_gap <= MAX_GAP_S):
        raise BagToolError(f'max gap must be a finite number of seconds in [{MIN_GAP_S:g}, '
                           f'{MAX_GAP_S:.0f}] (1 ns to the span of ROS times), got '
                           f'{stream.max_gap!r}')
    if stream.rate is not None and not (_is_real(stream.rate) and
                                        MIN_RATE_HZ <= stream.rate <= MAX_RATE_HZ):
        raise BagToolError(f'rate must be a finite number of Hz in [{MIN_RATE_HZ:g}, '
                           f'{MAX_RATE_HZ:g}] (a period of 1 ns to {MAX_GAP_S:.0f} s, the '
                           f'span of ROS times), got {stream.rate!r}')
    if stream.at_stamps is not None and (not isinstance(stream.at_stamps, str) or
                                         not _TOPIC_NAME.fullmatch(stream.at_stamps)):
        raise BagToolError(f'at stamps topic {stream.at_stamps!r} is not a fully qualified ROS 2 '
                           'topic name (like /camera/image_raw)')
    if stream.rate is not None and stream.at_stamps is not None:
        raise BagToolError('rate and at stamps exclude each other: give one of them')
    if stream.child_frame is not None and (not isinstance(stream.child_frame, str) or
                                           not stream.child_frame):
        raise BagToolError(f'child frame must be a non-empty frame id, got '
                           f'{stream.child_frame!r}')


def _stream_options(msgtype, topic, stream, options):
    """Check the stream options against the topic's type; the StreamOptions of a stream."""
    if msgtype in CODECS:
        own = OWN_OUTPUT_TYPES[msgtype]
        if stream.output_type not in (None, own):
            raise BagToolError(f'output type {stream.output_type} needs a stream topic; topic '
                               f'{topic} has type {msgtype}, whose output is {own}')
        if stream.given():
            raise BagToolError(f'{", ".join(stream.given())} apply to stream topics '
                               f'({", ".join(STREAM_TYPES)}); topic {topic} has type {msgtype}')
        smallest = smallest_output_bytes(options.samples_per_segment)
        if smallest > options.max_output_bytes:
            raise BagToolError(
                f'samples per segment {options.samples_per_segment} is too large: a message of '
                f'just 2 keyframes would give {options.samples_per_segment + 1} poses, '
                f'{smallest} bytes, and the output cap is {options.max_output_bytes} bytes '
                '(max output bytes)')
        return None
    keyframes_only = {name: keyframe_type for keyframe_type, name in OWN_OUTPUT_TYPES.items()
                      if name not in OUTPUTS}
    if stream.output_type in keyframes_only:
        raise BagToolError(f'output type {stream.output_type} is for '
                           f'{keyframes_only[stream.output_type]} topics; topic {topic} has '
                           f'type {msgtype}')
    if stream.frames is not None and msgtype not in FRAME_PAIR_TYPES:
        raise BagToolError(f'frames select a transform of {" or ".join(FRAME_PAIR_TYPES)} '
                           f'topics; topic {topic} has type {msgtype}')
    if stream.child_frame is not None and msgtype not in CHILDLESS_TYPES:
        raise BagToolError(f'child frame names the moving frame of {" or ".join(CHILDLESS_TYPES)}'
                           f' topics; topic {topic} has type {msgtype}, which names its own')
    output_type = stream.output_type or 'pose_stamped'
    smallest = OUTPUTS[output_type].message_bytes(1, Frames('', ''))
    if smallest > options.max_output_bytes:
        raise BagToolError(f'max output bytes {options.max_output_bytes} is too small: a '
                           f'{OUTPUTS[output_type].msgtype} message of one sample takes '
                           f'{smallest} bytes or more')
    return StreamOptions(
        output_type=output_type, stamps=stream.stamps or 'header',
        frames=None if stream.frames is None else tuple(stream.frames),
        max_gap_s=DEFAULT_MAX_GAP_S if stream.max_gap is None else float(stream.max_gap),
        rate_hz=None if stream.rate is None else float(stream.rate),
        child_frame=stream.child_frame or DEFAULT_CHILD_FRAME, scheme=options.scheme,
        estimation=options.estimation, samples_per_segment=options.samples_per_segment,
        max_output_bytes=options.max_output_bytes)


def _check_arguments(topic, output_topic, options, storage):
    for name, value in (('topic', topic), ('output topic', output_topic)):
        if not isinstance(value, str) or not _TOPIC_NAME.fullmatch(value):
            raise BagToolError(f'{name} {value!r} is not a fully qualified ROS 2 topic name '
                               '(like /keyframes)')
    if options.scheme not in SCHEMES:
        raise BagToolError(f'scheme {options.scheme!r} is not one of {", ".join(SCHEMES)}')
    if options.estimation not in ESTIMATIONS:
        raise BagToolError(f'estimation {options.estimation!r} is not one of '
                           f'{", ".join(ESTIMATIONS)}')
    if not _is_count(options.samples_per_segment):
        raise BagToolError('samples per segment must be an integer >= 1, got '
                           f'{options.samples_per_segment!r}')
    if not _is_count(options.max_output_bytes):
        raise BagToolError('max output bytes must be an integer >= 1, got '
                           f'{options.max_output_bytes!r}')
    if storage not in STORAGES:
        raise BagToolError(f'storage {storage!r} is not one of {", ".join(STORAGES)}')


def _unreadable(input_bag, error):
    # One line: a YAML parser's message spans several.
    detail = ' '.join(str(error).split()) or 'no detail'
    if isinstance(error, (ReaderError, OSError)):
        # rosbags' and the system's own texts say what is missing or refused.
        return BagToolError(f'cannot read input bag {input_bag}: {detail}')
    return BagToolError(f'cannot read input bag {input_bag}: expected a rosbag2 bag, found '
                        f'damaged or truncated data ({type(error).__name__}: {detail})')


def _open_reader(input_bag):
    try:
        if not input_bag.exists():
            raise BagToolError(f'input bag {input_bag} does not exist')
        if input_bag.is_dir() and not (input_bag / 'metadata.yaml').exists():
            raise BagToolError(f'cannot read input bag {input_bag}: expected a rosbag2 bag '
                               'directory, with a metadata.yaml, found none')
        reader = Reader(input_bag)
        reader.open()
    # The storage parses the input's bytes: whatever it raises is a fault of the input
    # (ReaderError, OSError, UnicodeDecodeError, apsw errors, MemoryError of a damaged length).
    except BagToolError:
        raise
    except Exception as error:  # noqa: B902
        raise _unreadable(input_bag, error) from None
    return reader


def _read_messages(reader, connections, input_bag):
    """Yield the reader's messages of ``connections``; a storage failure is a BagToolError."""
    messages = reader.messages(connections)
    while True:
        try:
            item = next(messages)
        except StopIteration:
            return
        # As in _open_reader: a damaged storage file can fail in any way while it is read.
        except Exception as error:  # noqa: B902
            raise _unreadable(input_bag, error) from None
        yield item


def _input_connections(reader, input_bag, topic):
    connections = [c for c in reader.connections if c.topic == topic]
    if not connections:
        available = ', '.join(f'{c.topic} ({c.msgtype})' for c in reader.connections) or 'none'
        raise BagToolError(f'topic {topic} is not in {input_bag}; its topics: {available}')
    msgtypes = sorted({c.msgtype for c in connections})
    if len(msgtypes) > 1 or msgtypes[0] not in CODECS and msgtypes[0] not in STREAM_TYPES:
        raise BagToolError(f'topic {topic} has type {" and ".join(msgtypes)}; supported: '
                           f'{", ".join(CODECS)} (keyframes) or {", ".join(STREAM_TYPES)} '
                           '(streams)')
    return connections


def _at_stamps_connections(reader, input_bag, topic, stamps):
    connections = [c for c in reader.connections if c.topic == topic]
    if not connections:
        available = ', '.join(f'{c.topic} ({c.msgtype})' for c in reader.connections)
        raise BagToolError(f'at stamps topic {topic} is not in {input_bag}; its topics: '
                           f'{available}')
    msgtypes = sorted({c.msgtype for c in connections})
    if stamps == 'receive':
        return connections
    if len(msgtypes) > 1:
        raise BagToolError(f'at stamps topic {topic} has type {" and ".join(msgtypes)}; its '
                           'header stamps need one type (or use receive stamps)')
    fields = TYPESTORE.fielddefs.get(msgtypes[0])
    if fields is None:
        raise BagToolError(f'at stamps topic {topic} has type {msgtypes[0]}, which is not a '
                           'standard ROS 2 Jazzy type: its header cannot be found; use receive '
                           'stamps')
    if not fields[1] or fields[1][0][1] != (Nodetype.NAME, 'std_msgs/msg/Header'):
        raise BagToolError(f'at stamps topic {topic} has type {msgtypes[0]}, which does not '
                           'start with a std_msgs/msg/Header; use receive stamps')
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


def _pid_running(pid):
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except PermissionError:
        # Another user's process.
        return True
    except OverflowError:
        return False
    return True


def _stale_staging_pid(entry):
    """Return the pid of a dead process whose staging directory ``entry`` is, else None."""
    match = _STAGING.fullmatch(entry.name)
    if match is None or entry.is_symlink() or not entry.is_dir():
        return None
    pid = int(match['pid'])
    if _pid_running(pid):
        return None
    try:
        content = list(entry.iterdir())
    except OSError:
        return None
    if len(content) > 1 or content and (content[0].is_symlink() or not content[0].is_dir()):
        return None
    return pid


def remove_stale_staging(output_bag):
    """
    Remove the staging directories that killed runs left beside ``output_bag``.

    A staging directory is stale when the process named by the pid in its name no longer runs
    (a run killed by SIGKILL, or a crashed machine). Only directories that hold nothing but the
    bag being written are removed.

    Parameters
    ----------
    output_bag : str or os.PathLike
        An output bag path; its parent directory is searched.

    Returns
    -------
    tuple of RemovedStaging
        The directories removed.

    """
    parent = Path(output_bag).parent
    try:
        entries = sorted(parent.iterdir())
    except OSError:
        return ()
    removed = []
    for entry in entries:
        try:
            pid = _stale_staging_pid(entry)
        except OSError:
            # Not ours to judge: an entry this process may not even look into.
            continue
        if pid is not None:
            shutil.rmtree(entry, ignore_errors=True)
            removed.append(RemovedStaging(str(entry), pid))
    return tuple(removed)


def _longest_name(output_bag, storage):
    """Bytes the output bag's name may have, and the limits that set it."""
    suffix = len(_LONGEST_SUFFIX[storage])
    name_max = os.pathconf(output_bag.parent, 'PC_NAME_MAX')
    longest, limits = name_max - suffix, f'file names of at most {name_max} bytes'
    if storage == 'sqlite3':
        # While written: PARENT/.ratmotion_bag.PID.RANDOM.partial/NAME/NAME.db3-journal.
        staging = len(os.fsencode(os.path.abspath(output_bag.parent))) + 1 + \
            len(f'{_STAGING_PREFIX}{os.getpid()}.') + 8 + len(_STAGING_SUFFIX)
        by_path = (SQLITE_MAX_PATH - staging - 2 - suffix) // 2
        if by_path < longest:
            longest = by_path
            limits = (f'SQLite opens paths of at most {SQLITE_MAX_PATH} bytes, and the storage '
                      'file is written two directories below the output directory; a shorter '
                      'directory or --storage mcap allows more')
    return longest, limits


def _check_name_length(output_bag, storage):
    name_bytes = len(os.fsencode(output_bag.name))
    longest, limits = _longest_name(output_bag, storage)
    if name_bytes > longest:
        raise BagToolError(
            f'output bag name {output_bag.name[:40]}... is {name_bytes} bytes long; in '
            f'{output_bag.parent} with {storage} storage it may have at most {longest} bytes '
            f'({limits})')


def _staging_dir(output_bag, storage):
    parent = output_bag.parent
    try:
        if parent.exists() and not parent.is_dir():
            raise BagToolError(f'{parent} is not a directory; the output bag needs an existing '
                               'directory to be written into')
        if not parent.is_dir():
            raise BagToolError(f'directory {parent} of the output bag does not exist')
        _check_name_length(output_bag, storage)
        if output_bag.exists() or output_bag.is_symlink():
            raise BagToolError(f'output bag {output_bag} exists already; not overwriting it')
        return Path(tempfile.mkdtemp(prefix=f'{_STAGING_PREFIX}{os.getpid()}.',
                                     suffix=_STAGING_SUFFIX, dir=parent))
    except OSError as error:
        raise BagToolError(f'cannot write into {parent}: {_os_reason(error)}') from None


def _os_reason(error):
    if isinstance(error, OSError) and error.errno == errno.ENOSPC or \
            isinstance(error, sqlite3.Error) and 'full' in str(error):
        return f'the disk is full ({error})'
    return str(error)


class _Tally:
    """Counts of a run, turned into a BagSummary at the end."""

    def __init__(self):
        self.processed = self.written = self.copied = self.output_poses = 0
        self.perturbed_knots = self.fallback_segments = self.adjusted_messages = 0
        self.skipped = []
        self.warnings = []
        self.output_msgtype = ''
        self.stream = None
        self.fallback_reasons = {}
        self.degenerate_segments = self.pause_segments = 0
        # Messages of other topics not copied: their receive times are negative.
        self.uncopied = 0

    def add(self, conversion, timestamp):
        index = self.processed
        self.processed += 1
        if conversion.data is None:
            self.skipped.append(SkippedMessage(index, timestamp, conversion.skip_reason))
            return
        self.written += 1
        self.output_poses += conversion.output_poses
        self.add_report(f'message {index}', conversion.perturbed_knots,
                        conversion.fallback_reasons, conversion.warnings)

    def add_report(self, label, perturbed_knots, fallback_reasons, warnings):
        """Count what the core changed in one motion; degenerate and pause segments apart."""
        # One comparison per reason, not a sort: a motion of a million segments may fall back
        # on every one (a planar robot's are all degenerate).
        fallback_reasons = np.asarray(fallback_reasons)
        unexpected = 0
        for reason in FALLBACK_REASONS:
            count = int(np.count_nonzero(fallback_reasons == reason))
            if not count:
                continue
            if reason == DEGENERATE_FALLBACK:
                self.degenerate_segments += count
            elif reason == PAUSE_FALLBACK:
                self.pause_segments += count
            else:
                self.fallback_reasons[reason] = self.fallback_reasons.get(reason, 0) + count
                unexpected += count
        self.perturbed_knots += len(perturbed_knots)
        self.fallback_segments += unexpected
        self.adjusted_messages += bool(len(perturbed_knots) or unexpected)
        self.warnings.extend(f'{label}: {text}' for text in warnings)


@dataclass(frozen=True)
class _Held:
    """A message read and held until its batch is converted and written."""

    is_input: bool
    connection_id: int
    timestamp: int
    data: bytes


class _BatchWriter:
    """
    Messages in read order, held until a batch is full, then converted and written in order.

    The other topics' messages are held with their batch so that the output is written in
    the input's order.
    """

    def __init__(self, writer, output, inputs, copies, options, progress, total):
        self.writer, self.output, self.copies = writer, output, copies
        self.msgtype = inputs[0].msgtype
        self.input_ids = {c.id for c in inputs}
        self.options, self.progress, self.total = options, progress, total
        self.tally = _Tally()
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
        self.write(held, self.convert(held))

    def convert(self, held):
        """Return an iterator of the Conversion of every keyframe message of ``held``, in order."""
        options = self.options
        return convert_messages(self.msgtype, [item.data for item in held if item.is_input],
                                options.scheme, options.samples_per_segment,
                                options.max_output_bytes, estimation=options.estimation)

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


def _copies(reader, writer, skipped_ids, copy_other_topics, output_topic):
    """Map the id of every input connection to copy to its output connection."""
    copies = {}
    if not copy_other_topics:
        return copies
    for connection in reader.connections:
        if connection.id in skipped_ids:
            continue
        if connection.topic == output_topic:
            raise BagToolError(f'output topic {output_topic} is also a topic of the input '
                               'bag that --copy-other-topics would copy')
        msgdef, digest = _definition(connection)
        copies[connection.id] = writer.add_connection(
            connection.topic, connection.msgtype, msgdef=msgdef, rihs01=digest,
            serialization_format=connection.ext.serialization_format,
            offered_qos_profiles=connection.ext.offered_qos_profiles)
    return copies


def _write(reader, writer, run):
    input_ids = {c.id for c in run.inputs}
    output = writer.add_connection(run.output_topic, run.inputs[0].msgtype, typestore=TYPESTORE,
                                   offered_qos_profiles=run.inputs[0].ext.offered_qos_profiles)
    copies = _copies(reader, writer, input_ids, run.copy_other_topics, run.output_topic)
    selected = [c for c in reader.connections if c.id in input_ids or c.id in copies]
    batches = _BatchWriter(writer, output, run.inputs, copies, run.options, run.progress,
                           sum(c.msgcount for c in selected))
    for connection, timestamp, data in _read_messages(reader, selected, run.input_bag):
        batches.add(connection, timestamp, data)
    batches.flush()
    batches.tally.output_msgtype = run.inputs[0].msgtype
    return batches.tally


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


def _read_stream(reader, run):
    """
    Read the stream topic, the at stamps topic and the static topic, decoding as they come.

    Returns
    -------
    _StreamRead

    """
    msgtype = run.inputs[0].msgtype
    stream = _TopicBatches(lambda batch: decode_stream(msgtype, batch))
    at_header = run.at_stamps and run.stream.stamps == 'header'
    at = _TopicBatches(
        (lambda batch: header_stamps(run.at_stamps[0].msgtype, batch)) if at_header else None)
    static = _TopicBatches(lambda batch: decode_stream(TF_MESSAGE, batch))
    topics = ((stream, {c.id for c in run.inputs}), (at, {c.id for c in run.at_stamps}),
              (static, {c.id for c in run.static}))
    selected = [c for c in reader.connections if any(c.id in ids for _, ids in topics)]
    for connection, timestamp, data in _read_messages(reader, selected, run.input_bag):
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
    return _StreamRead(
        stream=join_streams(stream.parts, stream.counts), receive_ns=stream.receive_ns,
        requested=requested, requested_skipped=requested_skipped,
        static=join_streams(static.parts, static.counts) if run.static else None)


@dataclass(frozen=True, eq=False)
class _StreamRead:
    """
    What a stream run reads of its bag.

    Attributes
    ----------
    stream : PoseStream, OdometryStream or TransformStream
        The stream topic, decoded.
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


def _static_connections(reader, msgtype, topic):
    """Return the static topic's connections, which complete a TFMessage stream's chains."""
    if msgtype != TF_MESSAGE or topic == STATIC_TOPIC:
        return []
    return [c for c in reader.connections
            if c.topic == STATIC_TOPIC and c.msgtype == TF_MESSAGE]


def _stream_tally(prepared, receive_ns, processed):
    tally = _Tally()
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
    tally.warnings.extend(f'{at_topic} message {row.index}: skipped, {row.reason}'
                          for row in requested_skipped)
    tally.warnings.extend(f'{STATIC_TOPIC} message {row.index}: skipped, {row.reason}'
                          for row in prepared.static_skipped)


def _copied_items(reader, copies, input_bag, tally):
    """Yield the messages to copy; count in ``tally`` those no bag can hold."""
    selected = [c for c in reader.connections if c.id in copies]
    if not selected:
        return
    for connection, timestamp, data in _read_messages(reader, selected, input_bag):
        if timestamp < 0:
            tally.uncopied += 1
            continue
        yield timestamp, copies[connection.id], data


class _MergedWriter:
    """
    The output's chunks and the copied messages written merged in time.

    The order is ``heapq.merge``'s of the output's messages before the copies (at equal
    stamps, the output's first), each input in time order; the output's messages between two
    copies are written with one ``write_messages`` call.
    """

    def __init__(self, writer, output, copied, progress, total):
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
        raise BagToolError(f'cannot write into {directory}: {_os_reason(error)}') from None
    if planned.output_bytes > free:
        raise BagToolError(
            f'the output would take at least {planned.output_bytes} bytes '
            f'({int(planned.plan.counts[planned.reasons == ""].sum())} samples of '
            f'{planned.output.msgtype}), more than the {free} bytes free in {directory}; '
            'nothing was computed')


def _write_stream(reader, writer, run):
    """Read the whole stream, resample it, and write it merged in time with the copies."""
    read = _read_stream(reader, run)
    try:
        planned = plan_stream(run.inputs[0].msgtype, read.stream, read.receive_ns, run.stream,
                              read.requested, read.static)
    except StreamInputError as error:
        raise BagToolError(f'topic {run.topic}: {error}') from None
    _check_space(planned, run.output_bag)
    requested_skipped = read.requested_skipped
    receive_ns = read.receive_ns
    # The decoded messages, and the poses of the timeline, go before the motions are fitted.
    del read
    prepared = fit_stream(planned, run.stream)
    del planned
    tally = _stream_tally(prepared, receive_ns, len(receive_ns))
    output = writer.add_connection(run.output_topic, prepared.output.msgtype,
                                   typestore=TYPESTORE,
                                   offered_qos_profiles=run.inputs[0].ext.offered_qos_profiles)
    copies = _copies(reader, writer, {c.id for c in run.inputs}, run.copy_other_topics,
                     run.output_topic)
    total = prepared.messages + sum(c.msgcount for c in reader.connections if c.id in copies)
    merged = _MergedWriter(writer, output, _copied_items(reader, copies, run.input_bag, tally),
                           run.progress, total)
    for chunk_ns, chunk in encoded_messages(prepared):
        merged.chunk(chunk_ns.tolist(), chunk)
    merged.finish()
    tally.written, tally.copied = merged.written, merged.copies
    _tally_reports(tally, prepared, requested_skipped, run.stream_arguments.at_stamps)
    return tally


@dataclass(frozen=True)
class _RunInputs:
    """Everything one write of the output bag needs from process_bag."""

    input_bag: Path
    output_bag: Path
    topic: str
    inputs: list
    at_stamps: list
    static: list
    output_topic: str
    copy_other_topics: bool
    options: ConversionOptions
    stream: StreamOptions
    stream_arguments: StreamArguments
    progress: object


def _write_staged(reader, bag_dir, storage, run):
    """Write the output bag at ``bag_dir``; abort the writer on any exception."""
    writer = Writer(bag_dir, version=BAG_VERSION, storage_plugin=STORAGES[storage])
    writer.open()
    try:
        tally = (_write if run.stream is None else _write_stream)(reader, writer, run)
        writer.close()
    except BaseException:
        # Closes the storage file, whatever the writer got through. The error that stopped
        # the run is the one to report, not a failing abort's.
        with suppress(Exception):
            writer.abort()
        raise
    return tally


def process_bag(input_bag, output_bag, *, topic='/keyframes', output_topic='/trajectory',
                scheme='g2', samples_per_segment=20, storage='sqlite3', copy_other_topics=False,
                max_output_bytes=MAX_OUTPUT_BYTES, estimation='auto', progress=None,
                output_type=None, stamps=None, frames=None, max_gap=None, rate=None,
                at_stamps=None, child_frame=None):
    """
    Write a bag of the trajectories of ``topic``: per keyframe message, or of a whole stream.

    A PoseArray or Path topic gives one trajectory message of its type per valid message. A
    stream topic (PoseStamped, PoseWithCovarianceStamped, Odometry, TransformStamped,
    TFMessage) forms timed motions, split at gaps, resampled and written as ``output_type``
    (see doc/bag-tool.md). The stream options (``output_type`` aside) apply to stream
    topics only; None leaves each at its default.

    Parameters
    ----------
    input_bag : str or os.PathLike
        A rosbag2 directory (any version rosbags reads, sqlite3 or mcap) or a single
        ``.db3`` / ``.mcap`` file.
    output_bag : str or os.PathLike
        The bag directory to create; it must not exist.
    topic : str
        Topic of keyframes (``geometry_msgs/msg/PoseArray``, ``nav_msgs/msg/Path``) or of a
        stream.
    output_topic : str
        Topic of the trajectories.
    scheme : str
        Interpolation scheme, one of the core's ``SCHEMES``.
    samples_per_segment : int
        Samples per segment: N + 1 keyframes give N * samples_per_segment + 1 poses (for a
        stream: of each motion, unless ``rate`` or ``at_stamps`` is given).
    storage : str
        Storage of the output bag, ``'sqlite3'`` or ``'mcap'``.
    copy_other_topics : bool
        Also copy every other topic's messages byte for byte, with their types, definitions
        and QoS profiles (the keyframe topic itself is not copied).
    max_output_bytes : int
        Largest encoded trajectory message (a Path's repeated frame ids included); a message
        whose trajectory would be larger is skipped before it is computed.
    estimation : str
        How the core estimates the keyframes' derivatives, one of its ``ESTIMATIONS``.
    progress : callable, optional
        Called as ``progress(done, total)`` after every message written, copied or skipped
        (for a stream: every output message written or message copied, once the stream is
        read and fitted).
    output_type : str, optional
        One of ``OUTPUT_TYPES``: the keyframe topic's own type (its default), or for a stream
        ``pose_stamped`` (default), ``odometry``, ``path``, ``multi_dof`` or ``tf``.
    stamps : str, optional
        ``'header'`` (default) or ``'receive'``: the stamps of the stream and of
        ``at_stamps``.
    frames : tuple of str, optional
        ``(parent, child)``: the transform of a TFMessage (required) or TransformStamped
        topic. A TFMessage topic without that pair gives the TF chain joining the frames
        through it and the bag's ``/tf_static`` topic, if any.
    max_gap : float, optional
        Seconds between two stamps beyond which the stream is split (default 0.5).
    rate : float, optional
        Resample every motion at this many Hz, on one grid from the stream's first stamp.
    at_stamps : str, optional
        Resample at the stamps of this topic's messages instead.
    child_frame : str, optional
        The moving frame of a PoseStamped or PoseWithCovarianceStamped stream, for the
        outputs that name one (default ``base_link``).

    Returns
    -------
    BagSummary
        Counts, skipped messages with their reasons, and the core's reports.

    Raises
    ------
    NothingWrittenError
        A run that wrote no trajectory message (every message skipped, an empty topic);
        its ``summary`` says why, and no output bag is left.
    BagToolError
        Bad arguments (``samples_per_segment`` whose smallest trajectory exceeds
        ``max_output_bytes`` among them, stream options for a keyframe topic), a missing,
        unreadable or damaged input, an unknown topic or one of an unsupported type, a frame
        pair the topic does not hold (TFMessage: that no chain joins), an existing output,
        or a failure to write (a full disk, an output name too long). Nothing is left behind
        then.

    """
    start = time.perf_counter()
    options = ConversionOptions(scheme, samples_per_segment, max_output_bytes, estimation)
    stream_arguments = StreamArguments(output_type, stamps, frames, max_gap, rate, at_stamps,
                                       child_frame)
    _check_arguments(topic, output_topic, options, storage)
    _check_stream_arguments(stream_arguments)
    input_bag, output_bag = Path(input_bag), Path(output_bag)
    reader = _open_reader(input_bag)
    try:
        inputs = _input_connections(reader, input_bag, topic)
        stream = _stream_options(inputs[0].msgtype, topic, stream_arguments, options)
        at_connections = [] if at_stamps is None else _at_stamps_connections(
            reader, input_bag, at_stamps, stream.stamps)
        static = _static_connections(reader, inputs[0].msgtype, topic)
        run = _RunInputs(input_bag, output_bag, topic, inputs, at_connections, static,
                         output_topic, copy_other_topics, options, stream, stream_arguments,
                         progress)
        staging = _staging_dir(output_bag, storage)
        try:
            tally = _write_staged(reader, staging / output_bag.name, storage, run)
            summary = _summary(tally, output_bag, topic, inputs[0].msgtype, output_topic, start)
            if not tally.written:
                raise NothingWrittenError(summary)
            # A rename cannot refuse to replace an empty directory, so check just before it.
            if output_bag.exists():
                raise BagToolError(f'output bag {output_bag} appeared while writing; not '
                                   'overwriting it')
            os.rename(staging / output_bag.name, output_bag)
        except (WriterError, OSError, sqlite3.Error) as error:
            raise BagToolError(f'cannot write output bag {output_bag}: {_os_reason(error)}; '
                               'nothing was written') from None
        finally:
            shutil.rmtree(staging, ignore_errors=True)
    finally:
        with suppress(Exception):
            reader.close()
    return summary


def _summary(tally, output_bag, topic, msgtype, output_topic, start):
    uncopied = (f'{tally.uncopied} messages of other topics were not copied: their receive '
                'times are negative, which no bag log time can hold',) if tally.uncopied else ()
    return BagSummary(
        output_bag=str(output_bag), topic=topic, msgtype=msgtype,
        output_topic=output_topic, processed=tally.processed, written=tally.written,
        skipped=tuple(tally.skipped), output_poses=tally.output_poses,
        perturbed_knots=tally.perturbed_knots, fallback_segments=tally.fallback_segments,
        adjusted_messages=tally.adjusted_messages, warnings=tuple(tally.warnings) + uncopied,
        copied=tally.copied, elapsed_s=time.perf_counter() - start,
        output_msgtype=tally.output_msgtype, stream=tally.stream,
        fallback_reasons=tuple(sorted(tally.fallback_reasons.items())),
        degenerate_segments=tally.degenerate_segments, pause_segments=tally.pause_segments)
