"""
Raw CDR bytes of pose messages <-> numpy, as rosbag2 stores them and ``raw=True`` delivers.

A serialized ROS 2 message starts with a 4-byte encapsulation header: ``00 01`` for little-endian
CDR, ``00 00`` for big-endian, then two option bytes. Decoding honours either byte order;
encoding writes little-endian with zero padding. Alignment is counted from the byte after the
encapsulation header: 4 for the int32/uint32 fields and string lengths, 8 for float64.

Pose arrays are read and written as whole numpy blocks. A ``nav_msgs/msg/Path`` repeats a header
with a variable-length frame id per pose; when every frame id has the same length (the usual
case) the poses form a fixed-stride record array, read or written in one numpy call, and the
code falls back to pose-by-pose otherwise.
"""

import struct

from msg_adapters.errors import CdrError
from msg_adapters.header import Header
from msg_adapters.header import header_or_default
from msg_adapters.pose_data import checked_path_message
from msg_adapters.pose_data import checked_poses
from msg_adapters.pose_data import joined_stamps
from msg_adapters.pose_data import PathData
from msg_adapters.pose_data import pose_rows
from msg_adapters.pose_data import PoseArrayData
from msg_adapters.pose_data import PoseStampedData
from msg_adapters.pose_data import split_pose_rows
from msg_adapters.pose_data import split_stamps
import numpy as np

_ENCAPSULATION_LE = b'\x00\x01\x00\x00'
_BYTE_ORDERS = {0: '>', 1: '<'}
# The 4-byte fields, compiled once: the format parsing otherwise costs more than the read.
_SCALARS = {order + code: struct.Struct(order + code) for order in '<>' for code in 'iI'}
# rosbags accepts up to 3 bytes past the last field: DDS pads messages to a multiple of 4.
_MAX_TRAILING = 3
_POSE_DOUBLES = 7
_POSE_SIZE = 8 * _POSE_DOUBLES
# sec, nanosec, frame id length: the fixed part of a header before the frame id bytes.
_HEADER_FIXED = 12

_POSE = 'geometry_msgs/msg/Pose'
_POSE_STAMPED = 'geometry_msgs/msg/PoseStamped'
_POSE_ARRAY = 'geometry_msgs/msg/PoseArray'
_PATH = 'nav_msgs/msg/Path'


def _pad(offset, alignment):
    return -offset % alignment


class _Reader:
    """Cursor over one serialized message; offsets are absolute byte positions in ``data``."""

    def __init__(self, data, typename):
        try:
            self.buffer = memoryview(data).cast('B')
        except TypeError:
            raise CdrError(f'{typename}: expected bytes-like CDR data, got '
                           f'{type(data).__name__}') from None
        self.typename = typename
        if len(self.buffer) < 4:
            raise CdrError(f'{typename}: {len(self.buffer)} bytes is shorter than the 4-byte '
                           'CDR encapsulation header')
        kind = bytes(self.buffer[:2])
        if kind[0] != 0 or kind[1] not in _BYTE_ORDERS:
            raise CdrError(f'{typename}: unsupported CDR encapsulation 0x{kind.hex()} (expected '
                           '0x0000 big-endian or 0x0001 little-endian plain CDR)')
        self.order = _BYTE_ORDERS[kind[1]]
        self.pos = 4

    def fail(self, what, size):
        raise CdrError(f'{self.typename}: truncated at byte {self.pos} reading {what}: needs '
                       f'{size} bytes, {len(self.buffer) - self.pos} left')

    def align(self, alignment):
        self.pos += _pad(self.pos - 4, alignment)

    def scalar(self, code, what):
        self.pos += -(self.pos - 4) % 4
        if self.pos + 4 > len(self.buffer):
            self.fail(what, 4)
        value, = _SCALARS[self.order + code].unpack_from(self.buffer, self.pos)
        self.pos += 4
        return value

    def string(self, what):
        length = self.scalar('I', what + ' length')
        if length == 0:
            raise CdrError(f'{self.typename}: {what} at byte {self.pos - 4} has length 0; a CDR '
                           'string counts its terminating NUL')
        if self.pos + length > len(self.buffer):
            self.fail(what, length)
        raw = bytes(self.buffer[self.pos:self.pos + length])
        if raw[-1] != 0:
            raise CdrError(f'{self.typename}: {what} at byte {self.pos} lacks its NUL terminator')
        self.pos += length
        try:
            return raw[:-1].decode('utf-8')
        except UnicodeDecodeError as exc:
            raise CdrError(f'{self.typename}: {what} is not UTF-8: {exc}') from None

    def header(self, what='header'):
        sec = self.scalar('i', what + '.stamp.sec')
        nanosec = self.scalar('I', what + '.stamp.nanosec')
        return Header(sec, nanosec, self.string(what + '.frame_id'))

    def poses(self, count, what):
        """Read ``count`` poses as a ``(count, 7)`` native float64 array."""
        if count:
            self.align(8)
        size = count * _POSE_SIZE
        if self.pos + size > len(self.buffer):
            self.fail(what, size)
        values = np.frombuffer(self.buffer, self.order + 'f8', count * _POSE_DOUBLES, self.pos)
        self.pos += size
        return values.reshape(count, _POSE_DOUBLES)

    def finish(self):
        trailing = len(self.buffer) - self.pos
        if trailing > _MAX_TRAILING:
            raise CdrError(f'{self.typename}: {trailing} bytes left after the last field at byte '
                           f'{self.pos}; the data is not a {self.typename}')


class _Writer:
    """Little-endian CDR serializer collecting byte blocks."""

    def __init__(self):
        self.parts = [_ENCAPSULATION_LE]
        self.size = 0

    def raw(self, block):
        self.parts.append(block)
        self.size += len(block)

    def align(self, alignment):
        padding = _pad(self.size, alignment)
        if padding:
            self.raw(bytes(padding))

    def scalar(self, code, value):
        self.align(4)
        self.raw(_SCALARS['<' + code].pack(value))

    def string(self, encoded):
        self.scalar('I', len(encoded) + 1)
        self.raw(encoded + b'\x00')

    def header(self, header):
        self.scalar('i', header.sec)
        self.scalar('I', header.nanosec)
        self.string(header.frame_id.encode('utf-8'))

    def poses(self, values):
        if len(values):
            self.align(8)
        # A view: getvalue's join is the only copy of the (large) pose block.
        self.raw(np.ascontiguousarray(values, '<f8').reshape(-1).view(np.uint8))

    def getvalue(self):
        return b''.join(self.parts)


def _stamped_pose_dtype(order, string_length, start):
    """
    Record of one PoseStamped in a Path whose frame id (with NUL) is ``string_length`` long.

    ``start`` is the record's offset from the end of the encapsulation header; the padding
    before the pose depends on it modulo 8.
    """
    pose_offset = _HEADER_FIXED + string_length
    pose_offset += _pad(start + pose_offset, 8)
    return np.dtype({
        'names': ['sec', 'nanosec', 'length', 'frame_id', 'pose'],
        'formats': [order + 'i4', order + 'u4', order + 'u4', ('u1', (string_length,)),
                    (order + 'f8', (_POSE_DOUBLES,))],
        'offsets': [0, 4, 8, _HEADER_FIXED, pose_offset],
        'itemsize': pose_offset + _POSE_SIZE,
    })


def _decode_frame_ids(rows, reader):
    """Decode ``(N, L)`` NUL-stripped frame id bytes, each distinct value once."""
    if rows.shape[1] == 0:
        return ('',) * len(rows)
    if np.all(rows == rows[0]):
        # One frame for the whole path, the usual case: nothing to sort.
        unique, inverse = rows[:1], np.zeros(len(rows), np.intp)
    else:
        unique, inverse = np.unique(
            np.ascontiguousarray(rows).view('V%d' % rows.shape[1]).ravel(), return_inverse=True)
    try:
        texts = [value.tobytes().decode('utf-8') for value in unique]
    except UnicodeDecodeError as exc:
        raise CdrError(f'{reader.typename}: a pose frame_id is not UTF-8: {exc}') from None
    return tuple(np.array(texts, dtype=object)[inverse.ravel()].tolist())


def _read_stamped_poses_uniform(reader, count):
    """
    Read ``count`` PoseStamped records in one block, or return None if they differ in size.

    The guess that every frame id is as long as the first is checked on every record's length
    field: if all agree, each record starts where the guess put it, by induction.
    """
    start = reader.pos
    if start + _HEADER_FIXED > len(reader.buffer):
        return None
    length, = struct.unpack_from(reader.order + 'I', reader.buffer, start + 8)
    if length == 0:
        return None
    record = _stamped_pose_dtype(reader.order, length, start - 4)
    if start + count * record.itemsize > len(reader.buffer):
        return None
    records = np.frombuffer(reader.buffer, record, count, start)
    if np.any(records['length'] != length) or np.any(records['frame_id'][:, -1] != 0):
        return None
    reader.pos = start + count * record.itemsize
    frame_ids = _decode_frame_ids(records['frame_id'][:, :-1], reader)
    stamps = joined_stamps(records['sec'], records['nanosec'])
    return stamps, frame_ids, records['pose']


def _read_stamped_poses(reader, count, first):
    """Read ``count`` PoseStamped records one by one, the first being pose ``first``."""
    stamps = np.empty(count, np.int64)
    frame_ids = []
    values = np.empty((count, _POSE_DOUBLES))
    for index in range(count):
        header = reader.header(f'poses[{first + index}].header')
        stamps[index] = header.stamp_ns
        frame_ids.append(header.frame_id)
        values[index] = reader.poses(1, f'poses[{first + index}].pose')[0]
    return stamps, tuple(frame_ids), values


def pose_to_numpy(data):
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
    reader = _Reader(data, _POSE)
    values = reader.poses(1, 'pose')
    reader.finish()
    return values[0, :3].astype(np.float64), values[0, 3:].astype(np.float64)


def pose_stamped_to_numpy(data):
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
    reader = _Reader(data, _POSE_STAMPED)
    header = reader.header()
    values = reader.poses(1, 'pose')
    reader.finish()
    return PoseStampedData(header, values[0, :3], values[0, 3:])


def pose_array_to_numpy(data):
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
    reader = _Reader(data, _POSE_ARRAY)
    header = reader.header()
    count = reader.scalar('I', 'poses length')
    values = reader.poses(count, 'poses')
    reader.finish()
    return PoseArrayData.from_rows(header, values)


def path_to_numpy(data):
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
    reader = _Reader(data, _PATH)
    header = reader.header()
    count = reader.scalar('I', 'poses length')
    # The first record may start 4 bytes off the 8-byte grid that all later ones share, so its
    # padding can differ: it is read on its own, the rest in one block when they allow it.
    first = _read_stamped_poses(reader, min(count, 1), 0)
    rest = _read_stamped_poses_uniform(reader, count - 1) if count > 1 else None
    if rest is None:
        rest = _read_stamped_poses(reader, max(count - 1, 0), 1)
    reader.finish()
    stamps = np.concatenate((first[0], rest[0]))
    values = np.concatenate((first[2], rest[2]))
    return PathData(header, *split_pose_rows(values), stamps, first[1] + rest[1])


def numpy_to_pose(position, quat_xyzw):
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
    pose = PoseStampedData(Header(), position, quat_xyzw)
    writer = _Writer()
    writer.poses(pose_rows(pose.position, pose.quat_xyzw)[None])
    return writer.getvalue()


def numpy_to_pose_stamped(position, quat_xyzw, header=None):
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
    pose = PoseStampedData(header_or_default(header), position, quat_xyzw)
    writer = _Writer()
    writer.header(pose.header)
    writer.poses(pose_rows(pose.position, pose.quat_xyzw)[None])
    return writer.getvalue()


def numpy_to_pose_array(positions, quat_xyzw, header=None):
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
    header = header_or_default(header)
    positions, quat_xyzw = checked_poses(positions, quat_xyzw)
    writer = _Writer()
    writer.header(header)
    writer.scalar('I', len(positions))
    writer.poses(pose_rows(positions, quat_xyzw))
    return writer.getvalue()


def _write_stamped_poses(writer, sec, nanosec, encoded, values):
    for index in range(len(values)):
        writer.scalar('i', sec[index])
        writer.scalar('I', nanosec[index])
        writer.string(encoded[index])
        writer.poses(values[index:index + 1])


def _uniform_path_bytes(prefix, stamps_ns, positions, quat_xyzw, frame_rows):
    """
    Serialize a Path whose pose frame ids all have one byte length into one buffer.

    ``prefix`` is the CDR of the path header and pose count; ``frame_rows`` broadcasts to
    ``(N, L)`` NUL-less frame id bytes. The first record may start 4 bytes off the 8-byte grid
    that all later ones share, so it gets its own record layout; the others are one strided
    record array written field by field.
    """
    count = len(positions)
    string_length = frame_rows.shape[-1] + 1
    first = _stamped_pose_dtype('<', string_length, len(prefix) - 4)
    rest = _stamped_pose_dtype('<', string_length, len(prefix) - 4 + first.itemsize)
    split = len(prefix) + first.itemsize
    # Zeros are the padding.
    message = np.zeros(split + (count - 1) * rest.itemsize, np.uint8)
    message[:len(prefix)] = np.frombuffer(prefix, np.uint8)
    sec, nanosec = split_stamps(stamps_ns)
    for records, rows in ((message[len(prefix):split].view(first), slice(0, 1)),
                          (message[split:].view(rest), slice(1, None))):
        records['sec'] = sec[rows]
        records['nanosec'] = nanosec[rows]
        records['length'] = string_length
        records['frame_id'][:, :-1] = frame_rows[rows] if frame_rows.ndim == 2 else frame_rows
        records['pose'][:, :3] = positions[rows]
        records['pose'][:, 3:] = quat_xyzw[rows]
    return message.tobytes()


def numpy_to_path(positions, quat_xyzw, stamps_ns, header=None, frame_ids=None):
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
    header, positions, quat_xyzw, stamps_ns, frame_ids = checked_path_message(
        positions, quat_xyzw, stamps_ns, header, frame_ids)
    writer = _Writer()
    writer.header(header)
    count = len(positions)
    writer.scalar('I', count)
    if not count:
        return writer.getvalue()
    if frame_ids.count(frame_ids[0]) == count:
        # One frame for the whole path, the node's and bag tool's case: nothing to index.
        row = np.frombuffer(frame_ids[0].encode('utf-8'), np.uint8)
        return _uniform_path_bytes(writer.getvalue(), stamps_ns, positions, quat_xyzw, row)
    # Each distinct frame id is encoded once and the poses index into them; dict.fromkeys and
    # map over a bound dict method run in C, not as a Python loop over the poses.
    distinct = list(dict.fromkeys(frame_ids))
    position = {text: index for index, text in enumerate(distinct)}
    inverse = np.fromiter(map(position.__getitem__, frame_ids), np.intp, count)
    encoded = [text.encode('utf-8') for text in distinct]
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
    offset += _pad(offset, 4) + _HEADER_FIXED + frame_length + 1
    return offset + _pad(offset, 8) + _POSE_SIZE


def _header_end(frame_id):
    return _HEADER_FIXED + len(frame_id.encode('utf-8')) + 1


def pose_array_size(count, frame_id):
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
    offset += _pad(offset, 4) + 4
    if count:
        offset += _pad(offset, 8) + count * _POSE_SIZE
    return len(_ENCAPSULATION_LE) + offset


def path_size(count, frame_id):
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
    frame_length = len(frame_id.encode('utf-8'))
    offset = _header_end(frame_id)
    offset += _pad(offset, 4) + 4
    if count:
        first = _stamped_pose_end(offset, frame_length)
        # Every record after the first starts on the 8-byte grid: they all have one size.
        offset = first + (count - 1) * (_stamped_pose_end(first, frame_length) - first)
    return len(_ENCAPSULATION_LE) + offset
