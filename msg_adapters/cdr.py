"""
Raw CDR bytes of pose messages <-> numpy, as rosbag2 stores them and ``raw=True`` delivers.

Decoding honours either byte order; encoding writes little-endian with zero padding
(:mod:`msg_adapters.cdr_io` holds the rules). Every declared length is checked against the
bytes that remain before anything of that length is allocated.

Pose arrays are read and written as whole numpy blocks. A ``nav_msgs/msg/Path`` repeats a header
with a variable-length frame id per pose; when every frame id has the same length (the usual
case) the poses form a fixed-stride record array, read or written in one numpy call, and the
code falls back to pose-by-pose otherwise.
"""

from typing import Optional, Sequence, Tuple, Union

from msg_adapters.cdr_io import BytesLike
from msg_adapters.cdr_io import ENCAPSULATION_SIZE
from msg_adapters.cdr_io import encoded_text
from msg_adapters.cdr_io import HEADER_FIXED
from msg_adapters.cdr_io import pad
from msg_adapters.cdr_io import read_stamped_sequence
from msg_adapters.cdr_io import Reader
from msg_adapters.cdr_io import record_block
from msg_adapters.cdr_io import stamped_fields
from msg_adapters.cdr_io import stamped_record_size
from msg_adapters.cdr_io import StampedItem
from msg_adapters.cdr_io import Writer
from msg_adapters.header import Header
from msg_adapters.header import header_or_default
from msg_adapters.pose_data import checked_path_message
from msg_adapters.pose_data import checked_pose
from msg_adapters.pose_data import checked_poses
from msg_adapters.pose_data import PathData
from msg_adapters.pose_data import pose_rows
from msg_adapters.pose_data import PoseArrayData
from msg_adapters.pose_data import PoseStampedData
from msg_adapters.pose_data import split_pose_rows
from msg_adapters.pose_data import split_stamps
import numpy as np
from numpy.typing import ArrayLike

_POSE_DOUBLES = 7
_POSE_SIZE = 8 * _POSE_DOUBLES
# The least bytes of one PoseStamped in a Path: header with a 1-byte frame id, and the pose.
_MIN_STAMPED_POSE = stamped_record_size(1, _POSE_DOUBLES)
_PATH_ITEM = StampedItem('poses', ('header.frame_id',), 'pose')

_POSE = 'geometry_msgs/msg/Pose'
_POSE_STAMPED = 'geometry_msgs/msg/PoseStamped'
_POSE_ARRAY = 'geometry_msgs/msg/PoseArray'
_PATH = 'nav_msgs/msg/Path'


def pose_to_numpy(data: BytesLike) -> Tuple[np.ndarray, np.ndarray]:
    """
    Decode a serialized ``geometry_msgs/msg/Pose``.

    Parameters
    ----------
    data : bytes-like
        CDR data with its encapsulation header, either byte order.

    Returns
    -------
    position : ndarray, shape (3,)
        Position (x, y, z).
    quat_xyzw : ndarray, shape (4,)
        Orientation (x, y, z, w).

    Raises
    ------
    CdrError
        Truncated or malformed data.

    """
    reader = Reader(data, _POSE)
    values = reader.values(1, _POSE_DOUBLES, 'pose')
    reader.finish()
    return values[0, :3].astype(np.float64), values[0, 3:].astype(np.float64)


def pose_stamped_to_numpy(data: BytesLike) -> PoseStampedData:
    """
    Decode a serialized ``geometry_msgs/msg/PoseStamped``.

    Parameters
    ----------
    data : bytes-like
        CDR data with its encapsulation header, either byte order.

    Returns
    -------
    PoseStampedData
        Header, position and orientation.

    Raises
    ------
    CdrError
        Truncated or malformed data.

    """
    reader = Reader(data, _POSE_STAMPED)
    header = reader.header()
    values = reader.values(1, _POSE_DOUBLES, 'pose')
    reader.finish()
    return PoseStampedData(header, values[0, :3], values[0, 3:])


def pose_array_to_numpy(data: BytesLike) -> PoseArrayData:
    """
    Decode a serialized ``geometry_msgs/msg/PoseArray``.

    Parameters
    ----------
    data : bytes-like
        CDR data with its encapsulation header, either byte order.

    Returns
    -------
    PoseArrayData
        Header, positions ``(N, 3)`` and orientations ``(N, 4)``.

    Raises
    ------
    CdrError
        Truncated or malformed data.

    """
    reader = Reader(data, _POSE_ARRAY)
    header = reader.header()
    count = reader.sequence_length('poses', _POSE_SIZE)
    values = reader.values(count, _POSE_DOUBLES, 'poses')
    reader.finish()
    return PoseArrayData.from_rows(header, values)


def path_to_numpy(data: BytesLike) -> PathData:
    """
    Decode a serialized ``nav_msgs/msg/Path``.

    Parameters
    ----------
    data : bytes-like
        CDR data with its encapsulation header, either byte order.

    Returns
    -------
    PathData
        Path header, positions ``(N, 3)``, orientations ``(N, 4)``, and every pose's stamp
        and frame id.

    Raises
    ------
    CdrError
        Truncated or malformed data.

    """
    reader = Reader(data, _PATH)
    header = reader.header()
    count = reader.sequence_length('poses', _MIN_STAMPED_POSE)
    rows = read_stamped_sequence(reader, count, _PATH_ITEM, _POSE_DOUBLES)
    reader.finish()
    positions, quat_xyzw = split_pose_rows(rows.values)
    return PathData(header, positions, quat_xyzw, rows.stamps_ns, rows.texts[0])


def numpy_to_pose(position: ArrayLike, quat_xyzw: ArrayLike) -> bytes:
    """
    Encode a ``geometry_msgs/msg/Pose`` as little-endian CDR.

    Parameters
    ----------
    position : array_like, shape (3,)
        Position (x, y, z).
    quat_xyzw : array_like, shape (4,)
        Orientation (x, y, z, w), written as given.

    Returns
    -------
    bytes
        CDR data with its encapsulation header.

    Raises
    ------
    AdapterError
        Arrays of the wrong shape or not numeric.

    """
    writer = Writer()
    writer.values(checked_pose(position, quat_xyzw)[None])
    return writer.getvalue()


def numpy_to_pose_stamped(position: ArrayLike, quat_xyzw: ArrayLike,
                          header: Optional[Header] = None) -> bytes:
    """
    Encode a ``geometry_msgs/msg/PoseStamped`` as little-endian CDR.

    Parameters
    ----------
    position : array_like, shape (3,)
        Position (x, y, z).
    quat_xyzw : array_like, shape (4,)
        Orientation (x, y, z, w), written as given.
    header : Header, optional
        Message header; stamp 0 and an empty frame id if omitted.

    Returns
    -------
    bytes
        CDR data with its encapsulation header.

    Raises
    ------
    AdapterError
        Arrays of the wrong shape or not numeric, or a header that is not a Header.

    """
    checked_header = header_or_default(header)
    writer = Writer()
    writer.header(checked_header)
    writer.values(checked_pose(position, quat_xyzw)[None])
    return writer.getvalue()


def numpy_to_pose_array(positions: ArrayLike, quat_xyzw: ArrayLike,
                        header: Optional[Header] = None) -> bytes:
    """
    Encode a ``geometry_msgs/msg/PoseArray`` as little-endian CDR.

    Parameters
    ----------
    positions : array_like, shape (N, 3)
        Positions (x, y, z).
    quat_xyzw : array_like, shape (N, 4)
        Orientations (x, y, z, w), written as given.
    header : Header, optional
        Message header; stamp 0 and an empty frame id if omitted.

    Returns
    -------
    bytes
        CDR data with its encapsulation header.

    Raises
    ------
    AdapterError
        Arrays of the wrong shape or length or not numeric, or a header that is not a Header.

    """
    checked_header = header_or_default(header)
    checked_positions, checked_quat = checked_poses(positions, quat_xyzw)
    writer = Writer()
    writer.header(checked_header)
    writer.scalar('I', len(checked_positions))
    writer.values(pose_rows(checked_positions, checked_quat))
    return writer.getvalue()


def _write_stamped_poses(writer, sec, nanosec, encoded, values):
    for index in range(len(values)):
        writer.scalar('i', sec[index])
        writer.scalar('I', nanosec[index])
        writer.string(encoded[index])
        writer.values(values[index:index + 1])


def _uniform_path_bytes(prefix, stamps_ns, positions, quat_xyzw, frame_rows):
    """
    Serialize a Path whose pose frame ids all have one byte length into one buffer.

    ``prefix`` is the CDR of the path header and pose count; ``frame_rows`` broadcasts to
    ``(N, L)`` NUL-less frame id bytes. The records are written field by field.
    """
    string_length = frame_rows.shape[-1] + 1
    message, groups = record_block(prefix, len(positions),
                                   stamped_fields((string_length,), _POSE_DOUBLES))
    sec, nanosec = split_stamps(stamps_ns)
    for records, rows in groups:
        records['sec'] = sec[rows]
        records['nanosec'] = nanosec[rows]
        records['length0'] = string_length
        records['text0'][:, :-1] = frame_rows[rows] if frame_rows.ndim == 2 else frame_rows
        records['values'][:, :3] = positions[rows]
        records['values'][:, 3:] = quat_xyzw[rows]
    return message.tobytes()


def numpy_to_path(positions: ArrayLike, quat_xyzw: ArrayLike, stamps_ns: ArrayLike,
                  header: Optional[Header] = None,
                  frame_ids: Union[str, Sequence[str], None] = None) -> bytes:
    """
    Encode a ``nav_msgs/msg/Path`` as little-endian CDR.

    Parameters
    ----------
    positions : array_like, shape (N, 3)
        Positions (x, y, z).
    quat_xyzw : array_like, shape (N, 4)
        Orientations (x, y, z, w), written as given.
    stamps_ns : array_like of int, shape (N,)
        Stamp of every pose in nanoseconds.
    header : Header, optional
        Header of the path; stamp 0 and an empty frame id if omitted.
    frame_ids : str or sequence of str, optional
        Frame id of every pose, or one for all; the path header's frame id if omitted.

    Returns
    -------
    bytes
        CDR data with its encapsulation header.

    Raises
    ------
    AdapterError
        Arrays of the wrong shape or length or type, or a header that is not a Header.

    """
    checked = checked_path_message(positions, quat_xyzw, stamps_ns, header, frame_ids)
    return _path_bytes(*checked)


def _path_bytes(header, positions, quat_xyzw, stamps_ns, frame_ids):
    """``numpy_to_path`` of checked arguments."""
    writer = Writer()
    writer.header(header)
    count = len(positions)
    writer.scalar('I', count)
    if not count:
        return writer.getvalue()
    if frame_ids.count(frame_ids[0]) == count:
        # One frame for the whole path, the node's and bag tool's case: nothing to index.
        row = np.frombuffer(encoded_text(frame_ids[0], 'frame_ids'), np.uint8)
        return _uniform_path_bytes(writer.getvalue(), stamps_ns, positions, quat_xyzw, row)
    # Each distinct frame id is encoded once and the poses index into them; dict.fromkeys and
    # map over a bound dict method run in C, not as a Python loop over the poses.
    distinct = list(dict.fromkeys(frame_ids))
    position = {text: index for index, text in enumerate(distinct)}
    inverse = np.fromiter(map(position.__getitem__, frame_ids), np.intp, count)
    encoded = [encoded_text(text, 'frame_ids') for text in distinct]
    if len({len(block) for block in encoded}) == 1:
        table = np.frombuffer(b''.join(encoded), np.uint8).reshape(len(encoded), -1)
        return _uniform_path_bytes(writer.getvalue(), stamps_ns, positions, quat_xyzw,
                                   table[inverse])
    sec, nanosec = split_stamps(stamps_ns)
    _write_stamped_poses(writer, sec, nanosec, [encoded[index] for index in inverse.tolist()],
                         pose_rows(positions, quat_xyzw))
    return writer.getvalue()


def _stamped_pose_end(offset, frame_length):
    """Offset after one PoseStamped that starts at ``offset`` (after the encapsulation)."""
    offset += pad(offset, 4) + HEADER_FIXED + frame_length + 1
    return offset + pad(offset, 8) + _POSE_SIZE


def _header_end(frame_id):
    return HEADER_FIXED + len(encoded_text(frame_id, 'frame_id')) + 1


def pose_array_size(count: int, frame_id: str) -> int:
    """
    Byte size of the CDR ``numpy_to_pose_array`` writes, computed without encoding.

    Parameters
    ----------
    count : int
        Number of poses.
    frame_id : str
        Frame id of the header.

    Returns
    -------
    int
        Bytes, encapsulation header included.

    """
    offset = _header_end(frame_id)
    offset += pad(offset, 4) + 4
    if count:
        offset += pad(offset, 8) + count * _POSE_SIZE
    return ENCAPSULATION_SIZE + offset


def path_size(count: int, frame_id: str) -> int:
    """
    Byte size of the CDR ``numpy_to_path`` writes when every pose has the header's frame id.

    Each pose repeats the frame id, so a long frame id multiplies the output.

    Parameters
    ----------
    count : int
        Number of poses.
    frame_id : str
        Frame id of the header and of every pose.

    Returns
    -------
    int
        Bytes, encapsulation header included.

    """
    frame_length = len(encoded_text(frame_id, 'frame_id'))
    offset = _header_end(frame_id)
    offset += pad(offset, 4) + 4
    if count:
        first = _stamped_pose_end(offset, frame_length)
        # Every record after the first starts on the 8-byte grid: they all have one size.
        offset = first + (count - 1) * (_stamped_pose_end(first, frame_length) - first)
    return ENCAPSULATION_SIZE + offset
