"""
Numpy views of pose streams: many stamped messages of one type, stacked row by row.

Recorded robot motion comes as streams of stamped messages (``PoseStamped``,
``PoseWithCovarianceStamped``, ``Odometry``, ``TransformStamped``, ``TFMessage``). The batch
decoders of :mod:`msg_adapters.stream_decoders` return one of these containers for a stream;
:class:`OdometryData` and :class:`TransformStampedData` are the values of single messages.
Arrays are validated and read-only, as in :mod:`msg_adapters.pose_data`.
"""

import dataclasses
from dataclasses import dataclass
from itertools import chain
from typing import Any, Dict, Optional, Sequence, Tuple, Union

from msg_adapters.errors import AdapterError
from msg_adapters.header import check_header
from msg_adapters.header import Header
from msg_adapters.pose_data import checked_frame_ids
from msg_adapters.pose_data import checked_rows
from msg_adapters.pose_data import checked_stamps
from msg_adapters.pose_data import float_array
from msg_adapters.pose_data import set_checked
import numpy as np


def _check_str(value, name):
    if not isinstance(value, str):
        raise AdapterError(f'{name} must be a str, got {type(value).__name__} {value!r}')


def _message_indices(value, count):
    indices = np.arange(count, dtype=np.int64) if value is None else np.array(value)
    if indices.dtype.kind not in 'iu' or indices.shape != (count,):
        raise AdapterError(f'message_indices must be {count} integers, got dtype '
                           f'{indices.dtype} and shape {indices.shape}')
    indices = indices.astype(np.int64)
    indices.setflags(write=False)
    return indices


def _skipped(value):
    skipped = tuple(value)
    if set(map(type, skipped)) - {MalformedMessage}:
        raise AdapterError('skipped must hold MalformedMessage values')
    return skipped


def _check_stream(stream, fields):
    """Validate the fields common to the streams, then ``fields``: (name, width) row arrays."""
    count = len(np.asarray(stream.stamps_ns).reshape(-1))
    set_checked(stream, 'stamps_ns', checked_stamps(stream.stamps_ns, count, True, False))
    set_checked(stream, 'frame_ids', checked_frame_ids(stream.frame_ids, count))
    for name, width in fields:
        set_checked(stream, name, checked_rows(getattr(stream, name), name, count, width, True))
    set_checked(stream, 'message_indices', _message_indices(stream.message_indices, count))
    set_checked(stream, 'skipped', _skipped(stream.skipped))


@dataclass(frozen=True)
class MalformedMessage:
    """
    A message a batch decoder skipped.

    Attributes
    ----------
    index : int
        Position of the message in the sequence given to the decoder.
    reason : str
        What was wrong with it: the text of its ``CdrError``.

    """

    index: int
    reason: str


@dataclass(frozen=True, eq=False)
class PoseStream:
    """
    Stamped poses of a ``PoseStamped`` or ``PoseWithCovarianceStamped`` stream, one per message.

    Attributes
    ----------
    stamps_ns : ndarray of int64, shape (M,)
        Header stamps in nanoseconds (``sec * 10**9 + nanosec``).
    frame_ids : tuple of str, length M
        Header frame ids; a single ``str`` passed here applies to every row.
    positions : ndarray, shape (M, 3)
        Positions (x, y, z).
    quat_xyzw : ndarray, shape (M, 4)
        Orientations (x, y, z, w), as stored (not normalised).
    message_indices : ndarray of int64, shape (M,)
        Index of every row's message in the decoded sequence; ``arange(M)`` if omitted.
    skipped : tuple of MalformedMessage
        Messages left out, when the decoder was asked to skip malformed ones.

    """

    stamps_ns: np.ndarray
    frame_ids: Tuple[str, ...]
    positions: np.ndarray
    quat_xyzw: np.ndarray
    message_indices: Optional[np.ndarray] = None
    skipped: Tuple[MalformedMessage, ...] = ()

    def __post_init__(self) -> None:
        """Validate every field and copy the arrays read-only."""
        _check_stream(self, (('positions', 3), ('quat_xyzw', 4)))


@dataclass(frozen=True, eq=False)
class OdometryStream:
    """
    A ``nav_msgs/msg/Odometry`` stream, one row per message; covariances are not kept.

    Attributes
    ----------
    stamps_ns : ndarray of int64, shape (M,)
        Header stamps in nanoseconds.
    frame_ids : tuple of str, length M
        Header frame ids: the frame of the poses.
    child_frame_ids : tuple of str, length M
        The frame of the twists.
    positions : ndarray, shape (M, 3)
        Positions (x, y, z) in the header frame.
    quat_xyzw : ndarray, shape (M, 4)
        Orientations (x, y, z, w), as stored.
    linear : ndarray, shape (M, 3)
        Linear velocities in the child frame.
    angular : ndarray, shape (M, 3)
        Angular velocities in the child frame.
    message_indices : ndarray of int64, shape (M,)
        Index of every row's message in the decoded sequence; ``arange(M)`` if omitted.
    skipped : tuple of MalformedMessage
        Messages left out, when the decoder was asked to skip malformed ones.

    """

    stamps_ns: np.ndarray
    frame_ids: Tuple[str, ...]
    child_frame_ids: Tuple[str, ...]
    positions: np.ndarray
    quat_xyzw: np.ndarray
    linear: np.ndarray
    angular: np.ndarray
    message_indices: Optional[np.ndarray] = None
    skipped: Tuple[MalformedMessage, ...] = ()

    def __post_init__(self) -> None:
        """Validate every field and copy the arrays read-only."""
        _check_stream(self, (('positions', 3), ('quat_xyzw', 4), ('linear', 3), ('angular', 3)))
        set_checked(self, 'child_frame_ids', checked_frame_ids(
            self.child_frame_ids, len(self.stamps_ns), 'child_frame_ids'))


@dataclass(frozen=True, eq=False)
class TransformStream:
    """
    Transforms of a ``TransformStamped`` or ``TFMessage`` stream, one row per transform.

    Attributes
    ----------
    stamps_ns : ndarray of int64, shape (M,)
        Header stamp of every transform in nanoseconds.
    frame_ids : tuple of str, length M
        Parent frame of every transform.
    child_frame_ids : tuple of str, length M
        Child frame of every transform.
    translations : ndarray, shape (M, 3)
        Translations (x, y, z).
    quat_xyzw : ndarray, shape (M, 4)
        Rotations (x, y, z, w), as stored.
    message_indices : ndarray of int64, shape (M,)
        Index of every transform's message in the decoded sequence: a ``TFMessage`` holds
        any number of transforms. ``arange(M)`` if omitted.
    skipped : tuple of MalformedMessage
        Messages left out, when the decoder was asked to skip malformed ones.

    """

    stamps_ns: np.ndarray
    frame_ids: Tuple[str, ...]
    child_frame_ids: Tuple[str, ...]
    translations: np.ndarray
    quat_xyzw: np.ndarray
    message_indices: Optional[np.ndarray] = None
    skipped: Tuple[MalformedMessage, ...] = ()

    def __post_init__(self) -> None:
        """Validate every field and copy the arrays read-only."""
        _check_stream(self, (('translations', 3), ('quat_xyzw', 4)))
        set_checked(self, 'child_frame_ids', checked_frame_ids(
            self.child_frame_ids, len(self.stamps_ns), 'child_frame_ids'))


@dataclass(frozen=True, eq=False)
class OdometryData:
    """
    One ``nav_msgs/msg/Odometry`` as numpy; covariances are not kept.

    Attributes
    ----------
    header : Header
        The message header: the frame of the pose.
    child_frame_id : str
        The frame of the twist.
    position : ndarray, shape (3,)
        Position (x, y, z).
    quat_xyzw : ndarray, shape (4,)
        Orientation (x, y, z, w), as stored.
    linear : ndarray, shape (3,)
        Linear velocity in the child frame.
    angular : ndarray, shape (3,)
        Angular velocity in the child frame.

    """

    header: Header
    child_frame_id: str
    position: np.ndarray
    quat_xyzw: np.ndarray
    linear: np.ndarray
    angular: np.ndarray

    def __post_init__(self) -> None:
        """Validate every field and copy the arrays read-only."""
        check_header(self.header)
        _check_str(self.child_frame_id, 'child_frame_id')
        for name, width in (('position', 3), ('quat_xyzw', 4), ('linear', 3), ('angular', 3)):
            set_checked(self, name, float_array(getattr(self, name), name, (width,), True))


@dataclass(frozen=True, eq=False)
class TransformStampedData:
    """
    One ``geometry_msgs/msg/TransformStamped`` as numpy.

    Attributes
    ----------
    header : Header
        The message header: stamp and parent frame.
    child_frame_id : str
        The child frame.
    translation : ndarray, shape (3,)
        Translation (x, y, z).
    quat_xyzw : ndarray, shape (4,)
        Rotation (x, y, z, w), as stored.

    """

    header: Header
    child_frame_id: str
    translation: np.ndarray
    quat_xyzw: np.ndarray

    def __post_init__(self) -> None:
        """Validate every field and copy the arrays read-only."""
        check_header(self.header)
        _check_str(self.child_frame_id, 'child_frame_id')
        set_checked(self, 'translation', float_array(self.translation, 'translation', (3,), True))
        set_checked(self, 'quat_xyzw', float_array(self.quat_xyzw, 'quat_xyzw', (4,), True))


# Any of the stream containers.
Stream = Union['PoseStream', 'OdometryStream', 'TransformStream']


def join_streams(streams: Sequence[Stream], message_counts: Sequence[int]) -> Stream:
    """
    Join streams decoded from consecutive batches of one topic's messages into one.

    Parameters
    ----------
    streams : sequence of PoseStream, OdometryStream or TransformStream
        One type, at least one; each decoded from a batch of messages.
    message_counts : sequence of int
        The messages of each batch: the message indices and skipped messages of each stream
        are counted on from the batches before it.

    Returns
    -------
    PoseStream, OdometryStream or TransformStream
        The rows of every stream in order, indices among all the messages.

    Raises
    ------
    AdapterError
        No stream, streams of different types, or not one message count per stream.

    """
    streams = tuple(streams)
    counts = [int(count) for count in message_counts]
    kinds = {type(stream) for stream in streams}
    if len(kinds) != 1 or not kinds <= {PoseStream, OdometryStream, TransformStream} \
            or len(counts) != len(streams):
        raise AdapterError(f'join_streams needs streams of one type and one message count '
                           f'each, got {[type(s).__name__ for s in streams]} and {counts}')
    if len(streams) == 1:
        return streams[0]
    offsets = np.concatenate([[0], np.cumsum(counts)[:-1]]).astype(np.int64)
    values: Dict[str, Any] = {}
    for field in dataclasses.fields(streams[0]):
        name = field.name
        parts = [getattr(stream, name) for stream in streams]
        if name == 'message_indices':
            values[name] = np.concatenate([part + offset for part, offset in zip(parts, offsets)])
        elif name == 'skipped':
            values[name] = tuple(MalformedMessage(m.index + int(offset), m.reason)
                                 for part, offset in zip(parts, offsets) for m in part)
        elif isinstance(parts[0], tuple):
            values[name] = tuple(chain.from_iterable(parts))
        else:
            values[name] = np.concatenate(parts)
    return type(streams[0])(**values)
