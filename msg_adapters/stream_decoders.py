"""
Raw CDR of pose streams -> numpy: recorded robot motion in.

Decoders for single messages and for whole streams:

- ``geometry_msgs/msg/PoseWithCovarianceStamped`` (the pose part), ``nav_msgs/msg/Odometry``
  (pose and twist; covariances are not kept), ``geometry_msgs/msg/TransformStamped`` and
  ``tf2_msgs/msg/TFMessage``; ``geometry_msgs/msg/PoseStamped`` singly is in
  :mod:`msg_adapters.cdr`.
- ``*_batch_to_numpy(messages)`` decode many serialized messages of one type into one stacked
  container of :mod:`msg_adapters.stream_data`. Messages that share the first message's byte
  layout (same size, byte order and frame id lengths: the usual case) are joined and read as
  one numpy record array; the others are decoded one by one. Both ways make the same checks.
- ``header_stamps_batch_to_numpy`` reads the header stamps of messages of any type that starts
  with a header, without decoding the rest.

The encoders are in :mod:`msg_adapters.stream_encoders`; the byte layouts both share in
:mod:`msg_adapters.stream_layouts`.
"""

from itertools import compress
from operator import itemgetter
from typing import Sequence, Tuple

from msg_adapters.cdr_io import BYTE_ORDERS
from msg_adapters.cdr_io import BytesLike
from msg_adapters.cdr_io import decode_texts
from msg_adapters.cdr_io import ENCAPSULATION_SIZE
from msg_adapters.cdr_io import HEADER_FIXED
from msg_adapters.cdr_io import MIN_STRING_SIZE
from msg_adapters.cdr_io import read_stamped_sequence
from msg_adapters.cdr_io import Reader
from msg_adapters.cdr_io import record_dtype
from msg_adapters.cdr_io import stamped_fields
from msg_adapters.cdr_io import stamped_record_size
from msg_adapters.cdr_io import StampedRows
from msg_adapters.errors import CdrError
from msg_adapters.pose_data import joined_stamps
from msg_adapters.pose_data import PoseStampedData
from msg_adapters.stamps import NS_PER_S
from msg_adapters.stream_data import MalformedMessage
from msg_adapters.stream_data import OdometryData
from msg_adapters.stream_data import OdometryStream
from msg_adapters.stream_data import PoseStream
from msg_adapters.stream_data import TransformStampedData
from msg_adapters.stream_data import TransformStream
from msg_adapters.stream_layouts import KEPT_ANGULAR
from msg_adapters.stream_layouts import KEPT_LINEAR
from msg_adapters.stream_layouts import ODOMETRY
from msg_adapters.stream_layouts import POSE
from msg_adapters.stream_layouts import POSE_STAMPED
from msg_adapters.stream_layouts import POSE_WITH_COVARIANCE
from msg_adapters.stream_layouts import TF_ITEM
from msg_adapters.stream_layouts import TF_MESSAGE
from msg_adapters.stream_layouts import TRANSFORM_STAMPED
import numpy as np


__all__ = [
    'header_stamps_batch_to_numpy',
    'odometry_batch_to_numpy',
    'odometry_to_numpy',
    'pose_stamped_batch_to_numpy',
    'pose_with_covariance_stamped_batch_to_numpy',
    'pose_with_covariance_stamped_to_numpy',
    'tf_message_batch_to_numpy',
    'tf_message_to_numpy',
    'transform_stamped_batch_to_numpy',
    'transform_stamped_to_numpy',
]


# Byte layouts (frame id lengths, byte order, size) read as blocks before the rest of a batch
# is decoded message by message.
_MAX_LAYOUTS = 4


def _read_flat(data, kind):
    """Decode one message of ``kind``: its header, its other strings and its kept values."""
    reader = Reader(data, kind.typename)
    header = reader.header()
    texts = tuple(reader.string(name) for name in kind.strings[1:])
    values = reader.values(1, kind.width, kind.values)[0, list(kind.kept)]
    reader.finish()
    return header, texts, values


def _flat_rows(data, kind):
    header, texts, values = _read_flat(data, kind)
    return StampedRows(np.array([header.stamp_ns], np.int64),
                       tuple((text,) for text in (header.frame_id,) + texts), values[None])


def _read_tf(data):
    reader = Reader(data, TF_MESSAGE)
    count = reader.sequence_length('transforms', stamped_record_size(2, POSE))
    rows = read_stamped_sequence(reader, count, TF_ITEM, POSE)
    reader.finish()
    return rows


def pose_with_covariance_stamped_to_numpy(data: BytesLike) -> PoseStampedData:
    """
    Decode the pose part of a serialized ``geometry_msgs/msg/PoseWithCovarianceStamped``.

    Parameters
    ----------
    data : bytes-like
        CDR data with its encapsulation header, either byte order.

    Returns
    -------
    PoseStampedData
        Header, position and orientation; the covariance is not kept.

    Raises
    ------
    CdrError
        Truncated or malformed data.

    """
    header, _, values = _read_flat(data, POSE_WITH_COVARIANCE)
    return PoseStampedData(header, values[:3], values[3:POSE])


def odometry_to_numpy(data: BytesLike) -> OdometryData:
    """
    Decode a serialized ``nav_msgs/msg/Odometry``.

    Parameters
    ----------
    data : bytes-like
        CDR data with its encapsulation header, either byte order.

    Returns
    -------
    OdometryData
        Header, child frame, pose and twist; the covariances are not kept.

    Raises
    ------
    CdrError
        Truncated or malformed data.

    """
    header, (child_frame_id,), values = _read_flat(data, ODOMETRY)
    return OdometryData(header, child_frame_id, values[:3], values[3:POSE],
                        values[KEPT_LINEAR], values[KEPT_ANGULAR])


def transform_stamped_to_numpy(data: BytesLike) -> TransformStampedData:
    """
    Decode a serialized ``geometry_msgs/msg/TransformStamped``.

    Parameters
    ----------
    data : bytes-like
        CDR data with its encapsulation header, either byte order.

    Returns
    -------
    TransformStampedData
        Header, child frame, translation and rotation.

    Raises
    ------
    CdrError
        Truncated or malformed data.

    """
    header, (child_frame_id,), values = _read_flat(data, TRANSFORM_STAMPED)
    return TransformStampedData(header, child_frame_id, values[:3], values[3:POSE])


def tf_message_to_numpy(data: BytesLike) -> TransformStream:
    """
    Decode a serialized ``tf2_msgs/msg/TFMessage``.

    Parameters
    ----------
    data : bytes-like
        CDR data with its encapsulation header, either byte order.

    Returns
    -------
    TransformStream
        Every transform with its stamp and frames; ``message_indices`` all 0.

    Raises
    ------
    CdrError
        Truncated or malformed data.

    """
    rows = _read_tf(data)
    return TransformStream(rows.stamps_ns, rows.texts[0], rows.texts[1], rows.values[:, :3],
                           rows.values[:, 3:], np.zeros(len(rows.stamps_ns), np.int64))


# Batch decoding ------------------------------------------------------------------------------

def _same_layout(messages, template, fields):
    """
    View the messages of the template's size as records of ``fields``.

    Returns
    -------
    indices : ndarray of intp, shape (B,)
        The messages viewed.
    records : ndarray, shape (B,)
        Their records.
    ok : ndarray of bool, shape (B,)
        Which have the template's encapsulation; the callers check the rest of the layout.

    """
    size = len(template)
    sizes = np.fromiter(map(len, messages), np.int64, len(messages))
    same = sizes == size
    if same.all():
        indices = np.arange(len(messages))
        joined = b''.join(messages)
    else:
        indices = np.flatnonzero(same)
        joined = b''.join(compress(messages, same.tolist()))
    order = BYTE_ORDERS[template[1]]
    records = np.frombuffer(joined, record_dtype(fields, -ENCAPSULATION_SIZE, order, size))
    ok = (records['encapsulation'][:, 0] == 0) & (records['encapsulation'][:, 1] == template[1])
    return indices, records, ok


def _block(messages, template, fields, lengths, counts, kept=None):
    """
    Read the messages laid out as ``template`` in one numpy pass.

    Parameters
    ----------
    messages : list of bytes
        The serialized messages.
    template : bytes
        A message that decoded, whose layout the others are compared with.
    fields : list
        Message fields for :func:`record_dtype`: the encapsulation, any sequence length, and
        one or two groups of stamped records (``'first'``, then ``'rest'``), in the template's
        byte order.
    lengths : list of list of int
        Stored string lengths of the records of every group.
    counts : dict
        Expected values of the sequence length fields.
    kept : list of int, optional
        The float64 values of a record to return; all if omitted.

    Returns
    -------
    indices : ndarray of intp, shape (B,)
        The messages read.
    rows : StampedRows
        Their records, message by message, values in native float64.

    """
    indices, records, ok = _same_layout(messages, template, fields)
    for name, value in counts.items():
        ok &= records[name] == value
    # Each group as (B, k) records: one record, or the k after the first.
    groups = [records['first'][:, None]] + (
        [records['rest']] if 'rest' in records.dtype.names else [])
    for group, group_lengths in zip(groups, lengths):
        # A stamp past its nanoseconds: the message is decoded alone, which names the fault.
        ok &= np.all(group['nanosec'] < NS_PER_S, axis=1)
        for index, length in enumerate(group_lengths):
            ok &= np.all(group[f'length{index}'] == length, axis=1)
            ok &= np.all(group[f'text{index}'][..., -1] == 0, axis=1)
    columns = []
    for index in range(len(lengths[0])):
        texts = []
        for group in groups:
            rows = group[f'text{index}'][..., :-1]
            column, invalid = decode_texts(rows.reshape(group.size, rows.shape[-1]))
            ok[invalid // group.shape[1]] = False
            texts.append(np.array(column, dtype=object).reshape(group.shape))
        columns.append(np.concatenate(texts, axis=1))
    if not ok.all():
        groups = [group[ok] for group in groups]
        columns = [column[ok] for column in columns]
    stamps = np.concatenate([joined_stamps(g['sec'], g['nanosec']) for g in groups], axis=1)
    values = np.concatenate([g['values'] if kept is None else g['values'][..., kept]
                             for g in groups], axis=1)
    texts = tuple(tuple(column.ravel().tolist()) for column in columns)
    return indices[ok], StampedRows(stamps.ravel(), texts,
                                    values.reshape(-1, values.shape[-1]).astype(np.float64))


def _flat_block(messages, kind, template):
    header, texts, _ = _read_flat(template, kind)
    lengths = [len(text.encode('utf-8')) + 1 for text in (header.frame_id,) + texts]
    order = BYTE_ORDERS[template[1]]
    fields = [('encapsulation', 'u1', ENCAPSULATION_SIZE),
              ('first', record_dtype(stamped_fields(lengths, kind.width), 0, order), None)]
    return _block(messages, template, fields, [lengths], {}, list(kind.kept))


def _tf_block(messages, template):
    rows = _read_tf(template)
    lengths = [[len(text.encode('utf-8')) + 1 for text in pair] for pair in zip(*rows.texts)]
    count = len(lengths)
    fields = [('encapsulation', 'u1', ENCAPSULATION_SIZE), ('length', 'u4', None)]
    if not count:
        indices, records, ok = _same_layout(messages, template, fields)
        ok &= records['length'] == 0
        return indices[ok], rows
    if count > 2 and any(pair != lengths[1] for pair in lengths[2:]):
        # The records after the first differ in layout: no single record type for them.
        return None
    order = BYTE_ORDERS[template[1]]
    first = record_dtype(stamped_fields(lengths[0], POSE), 4, order)
    fields.append(('first', first, None))
    if count > 1:
        fields.append(('rest', record_dtype(stamped_fields(lengths[1], POSE),
                                            4 + first.itemsize, order), count - 1))
    return _block(messages, template, fields, lengths[:2], {'length': count})


def _decode_batch(messages, read_one, read_block, strings, width, skip_malformed):
    """
    Decode every message, in one block where the layouts allow it, else one by one.

    Returns
    -------
    rows : StampedRows
        The records of every decoded message, in message order.
    indices : ndarray of int64
        The message of every record.
    skipped : tuple of MalformedMessage

    """
    try:
        messages = list(messages)
    except TypeError:
        raise CdrError(f'messages must be a sequence of bytes-like CDR data, got '
                       f'{type(messages).__name__}') from None
    parts = []
    pending = np.arange(len(messages))
    # Only bytes objects are joined: their len() is their size in bytes.
    if messages and not set(map(type, messages)) - {bytes, bytearray}:
        pending = _read_blocks(messages, read_one, read_block, parts)
    skipped = []
    for index in pending.tolist():
        try:
            rows = read_one(messages[index])
        except CdrError as exc:
            if not skip_malformed:
                raise CdrError(f'messages[{index}]: {exc}') from None
            skipped.append(MalformedMessage(index, str(exc)))
            continue
        parts.append((np.full(len(rows.stamps_ns), index, np.int64), rows))
    return _joined(parts, strings, width) + (tuple(skipped),)


def _read_blocks(messages, read_one, read_block, parts):
    """
    Read the messages in blocks of one layout each, up to ``_MAX_LAYOUTS`` layouts.

    Each block's template is the first message left that decodes. Appends ``(message indices,
    StampedRows)`` to ``parts`` and returns the indices of the messages left.
    """
    pending = np.arange(len(messages))
    for _ in range(_MAX_LAYOUTS):
        batch = messages if len(pending) == len(messages) else [
            messages[index] for index in pending.tolist()]
        template = _first_decodable(batch, read_one)
        block = None if template is None else read_block(batch, batch[template])
        if block is None:
            break
        indices, rows = block
        per_message = len(rows.stamps_ns) // max(len(indices), 1)
        parts.append((np.repeat(pending[indices], per_message), rows))
        pending = np.delete(pending, indices)
        if not len(pending):
            break
    return pending


def _first_decodable(messages, read_one):
    """Index of the first message that decodes: the template of the block, or None."""
    for index, data in enumerate(messages):
        try:
            read_one(data)
        except CdrError:
            continue
        return index
    return None


def _joined(parts, strings, width):
    if len(parts) == 1:
        indices, rows = parts[0]
        return rows, indices.astype(np.int64)
    if not parts:
        return StampedRows(np.zeros(0, np.int64), ((),) * strings, np.zeros((0, width))), \
            np.zeros(0, np.int64)
    indices = np.concatenate([part[0] for part in parts])
    order = np.argsort(indices, kind='stable')
    texts = tuple(
        tuple(np.concatenate([np.array(part[1].texts[column], dtype=object) for part in parts])
              [order].tolist())
        for column in range(strings))
    return StampedRows(
        np.concatenate([part[1].stamps_ns for part in parts])[order], texts,
        np.concatenate([part[1].values.astype(np.float64) for part in parts])[order]), \
        indices[order].astype(np.int64)


def _flat_batch(messages, kind, skip_malformed):
    return _decode_batch(messages, lambda data: _flat_rows(data, kind),
                         lambda batch, template: _flat_block(batch, kind, template),
                         len(kind.strings), kind.width, skip_malformed)


def pose_stamped_batch_to_numpy(messages: Sequence[BytesLike],
                                skip_malformed: bool = False) -> PoseStream:
    """
    Decode many serialized ``geometry_msgs/msg/PoseStamped`` into one stream.

    Parameters
    ----------
    messages : sequence of bytes-like
        Serialized messages (CDR with the encapsulation header, either byte order).
    skip_malformed : bool
        Leave out malformed messages, listed in ``skipped``; otherwise the first one raises.

    Returns
    -------
    PoseStream
        One row per message.

    Raises
    ------
    CdrError
        A malformed message (unless skipped), its index in ``messages`` first in the text.

    """
    rows, indices, skipped = _flat_batch(messages, POSE_STAMPED, skip_malformed)
    return PoseStream(rows.stamps_ns, rows.texts[0], rows.values[:, :3], rows.values[:, 3:],
                      indices, skipped)


def pose_with_covariance_stamped_batch_to_numpy(messages: Sequence[BytesLike],
                                                skip_malformed: bool = False) -> PoseStream:
    """
    Decode the poses of many serialized ``geometry_msgs/msg/PoseWithCovarianceStamped``.

    Parameters
    ----------
    messages : sequence of bytes-like
        Serialized messages (CDR with the encapsulation header, either byte order).
    skip_malformed : bool
        Leave out malformed messages, listed in ``skipped``; otherwise the first one raises.

    Returns
    -------
    PoseStream
        One row per message; the covariances are not kept.

    Raises
    ------
    CdrError
        A malformed message (unless skipped), its index in ``messages`` first in the text.

    """
    rows, indices, skipped = _flat_batch(messages, POSE_WITH_COVARIANCE, skip_malformed)
    return PoseStream(rows.stamps_ns, rows.texts[0], rows.values[:, :3],
                      rows.values[:, 3:POSE], indices, skipped)


def odometry_batch_to_numpy(messages: Sequence[BytesLike],
                            skip_malformed: bool = False) -> OdometryStream:
    """
    Decode many serialized ``nav_msgs/msg/Odometry`` (pose and twist) into one stream.

    Parameters
    ----------
    messages : sequence of bytes-like
        Serialized messages (CDR with the encapsulation header, either byte order).
    skip_malformed : bool
        Leave out malformed messages, listed in ``skipped``; otherwise the first one raises.

    Returns
    -------
    OdometryStream
        One row per message; the covariances are not kept.

    Raises
    ------
    CdrError
        A malformed message (unless skipped), its index in ``messages`` first in the text.

    """
    rows, indices, skipped = _flat_batch(messages, ODOMETRY, skip_malformed)
    values = rows.values
    return OdometryStream(rows.stamps_ns, rows.texts[0], rows.texts[1], values[:, :3],
                          values[:, 3:POSE], values[:, KEPT_LINEAR],
                          values[:, KEPT_ANGULAR],
                          indices, skipped)


def transform_stamped_batch_to_numpy(messages: Sequence[BytesLike],
                                     skip_malformed: bool = False) -> TransformStream:
    """
    Decode many serialized ``geometry_msgs/msg/TransformStamped`` into one stream.

    Parameters
    ----------
    messages : sequence of bytes-like
        Serialized messages (CDR with the encapsulation header, either byte order).
    skip_malformed : bool
        Leave out malformed messages, listed in ``skipped``; otherwise the first one raises.

    Returns
    -------
    TransformStream
        One row per message.

    Raises
    ------
    CdrError
        A malformed message (unless skipped), its index in ``messages`` first in the text.

    """
    rows, indices, skipped = _flat_batch(messages, TRANSFORM_STAMPED, skip_malformed)
    return TransformStream(rows.stamps_ns, rows.texts[0], rows.texts[1], rows.values[:, :3],
                           rows.values[:, 3:], indices, skipped)


def tf_message_batch_to_numpy(messages: Sequence[BytesLike],
                              skip_malformed: bool = False) -> TransformStream:
    """
    Decode the transforms of many serialized ``tf2_msgs/msg/TFMessage`` into one stream.

    Parameters
    ----------
    messages : sequence of bytes-like
        Serialized messages (CDR with the encapsulation header, either byte order).
    skip_malformed : bool
        Leave out malformed messages, listed in ``skipped``; otherwise the first one raises.

    Returns
    -------
    TransformStream
        One row per transform; ``message_indices`` gives its message.

    Raises
    ------
    CdrError
        A malformed message (unless skipped), its index in ``messages`` first in the text.

    """
    rows, indices, skipped = _decode_batch(messages, _read_tf, _tf_block, 2, POSE,
                                           skip_malformed)
    return TransformStream(rows.stamps_ns, rows.texts[0], rows.texts[1], rows.values[:, :3],
                           rows.values[:, 3:], indices, skipped)


# The encapsulation, the header's stamp and its frame id's length and NUL: the least a message
# that starts with a header has.
_HEADER_HEAD = ENCAPSULATION_SIZE + HEADER_FIXED
_HEADER_LEAST = ENCAPSULATION_SIZE + HEADER_FIXED - 4 + MIN_STRING_SIZE


def header_stamps_batch_to_numpy(
        messages: Sequence[BytesLike], typename: str, skip_malformed: bool = False,
) -> Tuple[np.ndarray, np.ndarray, Tuple[MalformedMessage, ...]]:
    """
    Header stamps of many serialized messages of any type whose first field is a header.

    Only the stamp is read: ``sensor_msgs/msg/Image``, ``CameraInfo``, ``PointCloud2`` and
    every other type that starts with a ``std_msgs/msg/Header`` give their stamps without
    being decoded. The checks are those of the fields read: the encapsulation and the length
    of a header, and its ``nanosec`` (below 10**9, as in the other decoders).

    Parameters
    ----------
    messages : sequence of bytes-like
        Serialized messages (CDR with the encapsulation header, either byte order).
    typename : str
        Their type, for the error texts.
    skip_malformed : bool
        Leave out malformed messages, listed in ``skipped``; otherwise the first one raises.

    Returns
    -------
    stamps_ns : ndarray of int64, shape (M,)
        ``sec * 10**9 + nanosec`` of every message read.
    message_indices : ndarray of int64, shape (M,)
        Index of each in ``messages``.
    skipped : tuple of MalformedMessage

    Raises
    ------
    CdrError
        A malformed message (unless skipped), its index in ``messages`` first in the text.

    """
    try:
        messages = [memoryview(data).cast('B') for data in messages]
    except TypeError:
        raise CdrError(f'messages must be a sequence of bytes-like CDR data, got '
                       f'{type(messages).__name__}') from None
    sizes = np.fromiter(map(len, messages), np.int64, len(messages))
    long_enough = sizes >= _HEADER_LEAST
    heads = np.zeros((len(messages), _HEADER_HEAD), np.uint8)
    if long_enough.any():
        joined = b''.join(map(itemgetter(slice(_HEADER_HEAD)),
                              compress(messages, long_enough.tolist())))
        heads[long_enough] = np.frombuffer(joined, np.uint8).reshape(-1, _HEADER_HEAD)
    little = heads[:, 1] == 1
    encapsulation = (heads[:, 0] == 0) & (heads[:, 1] <= 1)
    fields = heads[:, ENCAPSULATION_SIZE:].copy()
    # Big-endian fields read as little-endian once their bytes are reversed.
    fields[~little] = fields[~little].reshape(-1, 3, 4)[:, :, ::-1].reshape(-1, 12)
    values = fields.view('<u4')
    sec, nanosec = values[:, 0].view('<i4'), values[:, 1]
    ok = long_enough & encapsulation & (nanosec < NS_PER_S)
    skipped = []
    for index in np.flatnonzero(~ok).tolist():
        reason = _header_fault(typename, sizes[index], heads[index], nanosec[index])
        if not skip_malformed:
            raise CdrError(f'messages[{index}]: {reason}')
        skipped.append(MalformedMessage(index, reason))
    indices = np.flatnonzero(ok).astype(np.int64)
    return joined_stamps(sec[ok], nanosec[ok]), indices, tuple(skipped)


def _header_fault(typename, size, head, nanosec):
    if size < _HEADER_LEAST:
        return (f'{typename}: {size} bytes is shorter than the {_HEADER_LEAST} bytes of a CDR '
                'encapsulation and a header')
    if head[0] == 0 and head[1] <= 1:
        return (f'{typename}: header.stamp.nanosec at byte 8 is {nanosec}; a '
                'builtin_interfaces/msg/Time holds fewer than 10^9 nanoseconds')
    return (f'{typename}: unsupported CDR encapsulation 0x{bytes(head[:2]).hex()} (expected '
            '0x0000 big-endian or 0x0001 little-endian plain CDR)')
