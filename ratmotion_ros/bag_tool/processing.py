"""
Bag in, bag out: keyframe messages, or a whole pose stream, of one topic become trajectories.

The library half of ``ratmotion_bag`` (the CLI is :mod:`ratmotion_ros.bag_tool.cli`):
:func:`process_bag` opens the reader, selects the connections, writes the output into a
staging directory (:mod:`.staging`) from a keyframe topic (:mod:`.keyframe_topics`) or a stream
topic (:mod:`.stream_topics`) and renames it into place. It raises :class:`BagToolError` with a
full message for anything that stops the run, :class:`NothingWrittenError` when no output
message could be written, and returns a :class:`BagSummary` otherwise. Invalid keyframe
messages, and messages whose trajectory would exceed the output cap or cannot be encoded, are
skipped and listed, not fatal.
"""

from contextlib import suppress
from dataclasses import dataclass
import os
from pathlib import Path
import shutil
import sqlite3
import time
from typing import Callable, Optional

from rosbags.rosbag2 import Writer
from rosbags.rosbag2 import WriterError

from .errors import BagToolError
from .errors import NothingWrittenError
from .keyframe_topics import write_keyframe_topic
from .live_topics import write_live_stream_topic
from .options import BagOptions
from .options import check_options
from .options import STORAGES
from .options import stream_options
from .reader import at_stamps_connections
from .reader import input_connections
from .reader import open_reader
from .reader import static_connections
from .staging import os_reason
from .staging import staging_dir
from .stream_topics import write_stream_topic
from .summary import bag_summary
from .summary import BagSummary
from ..streams.resample import StreamOptions

# rosbag2 metadata version 9 is the one ROS 2 Jazzy writes.
BAG_VERSION = 9


@dataclass(frozen=True)
class Run:
    """
    Everything one write of the output bag needs.

    Attributes
    ----------
    input_bag, output_bag : Path
    options : BagOptions
    inputs : list of Connection
        The input topic's connections.
    at_stamps : list of Connection
        The at stamps topic's, if any.
    static : list of Connection
        The static topic's, for a TFMessage stream.
    stream : StreamOptions or None
        The stream options resolved; None for a keyframe topic.
    progress : callable or None

    """

    input_bag: Path
    output_bag: Path
    options: BagOptions
    inputs: list
    at_stamps: list
    static: list
    stream: Optional[StreamOptions]
    progress: Optional[Callable[[int, int], None]]


def _write_staged(reader, bag_dir, run):
    """Write the output bag at ``bag_dir``; abort the writer on any exception."""
    writer = Writer(bag_dir, version=BAG_VERSION, storage_plugin=STORAGES[run.options.storage])
    writer.open()
    try:
        write = (write_keyframe_topic if run.stream is None else
                 write_stream_topic if run.stream.lookahead is None else
                 write_live_stream_topic)
        tally = write(reader, writer, run)
        writer.close()
    except BaseException:
        # Closes the storage file, whatever the writer got through. The error that stopped
        # the run is the one to report, not a failing abort's.
        with suppress(Exception):
            writer.abort()
        raise
    return tally


def process_bag(input_bag: 'os.PathLike[str] | str', output_bag: 'os.PathLike[str] | str',
                options: BagOptions = BagOptions(),
                progress: Optional[Callable[[int, int], None]] = None) -> BagSummary:
    """
    Write a bag of the trajectories of a topic: per keyframe message, or of a whole stream.

    A PoseArray or Path topic gives one trajectory message of its type per valid message. A
    stream topic (PoseStamped, PoseWithCovarianceStamped, Odometry, TransformStamped,
    TFMessage) forms timed motions, split at gaps, resampled and written as the stream's
    ``output_type`` (see doc/bag-tool.md). The stream options (``output_type`` aside) apply
    to stream topics only; None leaves each at its default.

    Parameters
    ----------
    input_bag : str or os.PathLike
        A rosbag2 directory (any version rosbags reads, sqlite3 or mcap) or a single
        ``.db3`` / ``.mcap`` file.
    output_bag : str or os.PathLike
        The bag directory to create; it must not exist.
    options : BagOptions
        The run's topics, fit, stream options and storage (``BagOptions.of`` takes the flat
        names of ``ratmotion_bag``'s options).
    progress : callable, optional
        Called as ``progress(done, total)`` after every message written, copied or skipped
        (for a stream: every output message written or message copied, once the stream is
        read and fitted).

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
        Bad options (a ``samples_per_segment`` whose smallest trajectory exceeds
        ``max_output_bytes`` among them, stream options for a keyframe topic), a missing,
        unreadable or damaged input, an unknown topic or one of an unsupported type, a frame
        pair the topic does not hold (TFMessage: that no chain joins), an existing output,
        or a failure to write (a full disk, an output name too long). Nothing is left behind
        then.

    """
    start = time.perf_counter()
    check_options(options)
    input_bag, output_bag = Path(input_bag), Path(output_bag)
    topics = options.topics
    reader = open_reader(input_bag)
    try:
        inputs = input_connections(reader, input_bag, topics.topic)
        msgtype = inputs[0].msgtype
        stream = stream_options(msgtype, topics.topic, options.stream, options.fit)
        at_stamps = [] if options.stream.at_stamps is None else at_stamps_connections(
            reader, input_bag, options.stream.at_stamps, stream.stamps)
        run = Run(input_bag, output_bag, options, inputs, at_stamps,
                  static_connections(reader, msgtype, topics.topic), stream, progress)
        staging = staging_dir(output_bag, options.storage)
        try:
            tally = _write_staged(reader, staging / output_bag.name, run)
            summary = bag_summary(tally, output_bag, topics.topic, msgtype,
                                  topics.output_topic, start)
            if not tally.written:
                raise NothingWrittenError(summary)
            # A rename cannot refuse to replace an empty directory, so check just before it.
            if output_bag.exists():
                raise BagToolError(f'output bag {output_bag} appeared while writing; not '
                                   'overwriting it')
            os.rename(staging / output_bag.name, output_bag)
        except (WriterError, OSError, sqlite3.Error) as error:
            raise BagToolError(f'cannot write output bag {output_bag}: {os_reason(error)}; '
                               'nothing was written') from None
        finally:
            shutil.rmtree(staging, ignore_errors=True)
    finally:
        with suppress(Exception):
            reader.close()
    return summary
