"""
CDR reading and writing primitives shared by :mod:`msg_adapters.cdr` and the stream codecs.

A serialized ROS 2 message starts with a 4-byte encapsulation header: ``00 01`` for little-endian
CDR, ``00 00`` for big-endian, then two option bytes. Reading honours either byte order; writing
is little-endian with zero padding. Alignment is counted from the byte after the encapsulation
header: 4 for int32/uint32 fields, string and sequence lengths, 8 for float64.

Two ways to read and write share these rules: the cursor classes :class:`Reader` and
:class:`Writer`, field by field, and numpy record dtypes (:func:`record_dtype`) for blocks of
equally laid out records, read or written in one numpy call.
"""

from dataclasses import dataclass
import functools
from itertools import chain
import struct
from typing import cast, List, NoReturn, Optional, Sequence, SupportsIndex, Tuple, Union

from msg_adapters.errors import AdapterError
from msg_adapters.errors import CdrError
from msg_adapters.header import Header
from msg_adapters.pose_data import joined_stamps
from msg_adapters.stamps import NS_PER_S
import numpy as np

ENCAPSULATION_LE = b'\x00\x01\x00\x00'
ENCAPSULATION_SIZE = len(ENCAPSULATION_LE)
BYTE_ORDERS = {0: '>', 1: '<'}
# The 4-byte fields, compiled once: the format parsing otherwise costs more than the read.
_SCALARS = {order + code: struct.Struct(order + code) for order in '<>' for code in 'iI'}
# rosbags accepts up to 3 bytes past the last field: DDS pads messages to a multiple of 4.
MAX_TRAILING = 3
# What the decoders take: serialized messages as bytes, a bytearray or a memoryview.
BytesLike = Union[bytes, bytearray, memoryview]
# A field of a record dtype, as record_dtype takes it: name, type code or dtype, count.
RecordField = Tuple[str, Union[str, np.dtype], Optional[int]]
# sec, nanosec, frame id length: the fixed part of a header before the frame id bytes.
HEADER_FIXED = 12
# The smallest CDR string: its length field and the NUL terminator.
MIN_STRING_SIZE = 5


@dataclass(frozen=True)
class StampedItem:
    """
    Field names of a sequence element that is a header, more strings and float64 values.

    Attributes
    ----------
    sequence : str
        Name of the sequence, e.g. ``'poses'``.
    strings : tuple of str
        The strings' field names, ``'header.frame_id'`` first.
    values : str
        Name of the float64 values, e.g. ``'pose'``.

    """

    sequence: str
    strings: Tuple[str, ...]
    values: str


@dataclass(frozen=True, eq=False)
class StampedRows:
    """
    Records read as columns: one row per record.

    Attributes
    ----------
    stamps_ns : ndarray of int64, shape (R,)
        ``sec * 10**9 + nanosec`` of every header.
    texts : tuple of tuple of str
        One column per string field, each of length R.
    values : ndarray of float, shape (R, width)
        The float64 values, in the data's byte order.

    """

    stamps_ns: np.ndarray
    texts: Tuple[Tuple[str, ...], ...]
    values: np.ndarray


def pad(offset: int, alignment: int) -> int:
    """Return the padding that brings ``offset`` (after the encapsulation) to ``alignment``."""
    return -offset % alignment


class Reader:
    """
    Cursor over one serialized message; ``pos`` is an absolute byte position in ``buffer``.

    Every read checks the bytes that remain first, and every declared length is checked against
    them before anything of that length is allocated.
    """

    def __init__(self, data: BytesLike, typename: str) -> None:
        try:
            self.buffer = memoryview(data).cast('B')
        except TypeError:
            raise CdrError(f'{typename}: expected bytes-like CDR data, got '
                           f'{type(data).__name__}') from None
        self.typename = typename
        if len(self.buffer) < ENCAPSULATION_SIZE:
            raise CdrError(f'{typename}: {len(self.buffer)} bytes is shorter than the 4-byte '
                           'CDR encapsulation header')
        kind = bytes(self.buffer[:2])
        if kind[0] != 0 or kind[1] not in BYTE_ORDERS:
            raise CdrError(f'{typename}: unsupported CDR encapsulation 0x{kind.hex()} (expected '
                           '0x0000 big-endian or 0x0001 little-endian plain CDR)')
        self.order = BYTE_ORDERS[kind[1]]
        self.pos = ENCAPSULATION_SIZE

    def left(self) -> int:
        """Return the bytes after ``pos``, never negative (``pos`` may be aligned past the end)."""
        return max(len(self.buffer) - self.pos, 0)

    def fail(self, what: str, size: int) -> NoReturn:
        """Raise the error of a read of ``size`` bytes for ``what`` past the end of the data."""
        raise CdrError(f'{self.typename}: truncated at byte {self.pos}: expected {size} bytes of '
                       f'{what}, found {self.left()} (the data ends at byte {len(self.buffer)})')

    def align(self, alignment: int) -> None:
        """Skip the padding before a field of ``alignment``."""
        self.pos += pad(self.pos - ENCAPSULATION_SIZE, alignment)

    def scalar(self, code: str, what: str) -> int:
        """Read an int32 (``code`` ``'i'``) or uint32 (``'I'``)."""
        self.align(4)
        if self.pos + 4 > len(self.buffer):
            self.fail(what, 4)
        value, = _SCALARS[self.order + code].unpack_from(self.buffer, self.pos)
        self.pos += 4
        return value

    def sequence_length(self, what: str, element_size: int) -> int:
        """
        Read a sequence length and check that its elements can fit the bytes left.

        ``element_size`` is the least number of bytes one element occupies.
        """
        start = self.pos + pad(self.pos - ENCAPSULATION_SIZE, 4)
        count = self.scalar('I', what + ' length')
        if count * element_size > self.left():
            raise CdrError(
                f'{self.typename}: truncated or corrupt {what} length at byte {start}: '
                f'expected at most {self.left() // element_size} elements of at least '
                f'{element_size} bytes in the {self.left()} bytes left, found a declared length '
                f'of {count}')
        return count

    def string(self, what: str) -> str:
        """Read a string: length (NUL included), UTF-8 bytes, NUL."""
        start = self.pos + pad(self.pos - ENCAPSULATION_SIZE, 4)
        length = self.scalar('I', what + ' length')
        if length == 0:
            raise CdrError(f'{self.typename}: {what} at byte {start}: expected a length of at '
                           'least 1 (a CDR string counts its NUL terminator), found 0')
        if self.pos + length > len(self.buffer):
            self.fail(what, length)
        raw = bytes(self.buffer[self.pos:self.pos + length])
        if raw[-1] != 0:
            raise CdrError(f'{self.typename}: {what} at byte {self.pos}: expected a NUL '
                           f'terminator at byte {self.pos + length - 1}, found 0x{raw[-1]:02x}')
        try:
            text = raw[:-1].decode('utf-8')
        except UnicodeDecodeError as exc:
            raise CdrError(f'{self.typename}: {what} at byte {self.pos}: expected UTF-8 text, '
                           f'found {_shortened(raw[:-1])} ({exc.reason} at byte '
                           f'{self.pos + exc.start})') from None
        self.pos += length
        return text

    def stamp(self, what: str) -> Tuple[int, int]:
        """
        Read a ``builtin_interfaces/msg/Time`` as ``(sec, nanosec)``.

        Its nanoseconds must lie below 10**9, as the type defines them: a stored ``nanosec``
        past that is not summed into the seconds silently.
        """
        sec = self.scalar('i', what + '.sec')
        start = self.pos
        nanosec = self.scalar('I', what + '.nanosec')
        if nanosec >= NS_PER_S:
            raise CdrError(f'{self.typename}: {what}.nanosec at byte {start} is {nanosec}; a '
                           'builtin_interfaces/msg/Time holds fewer than 10^9 nanoseconds')
        return sec, nanosec

    def header(self, what: str = 'header') -> Header:
        """Read a ``std_msgs/msg/Header``."""
        sec, nanosec = self.stamp(what + '.stamp')
        return Header(sec, nanosec, self.string(what + '.frame_id'))

    def values(self, count: int, width: int, what: str) -> np.ndarray:
        """Read ``count`` rows of ``width`` float64 as a ``(count, width)`` view of the data."""
        if count:
            self.align(8)
        size = count * width * 8
        if self.pos + size > len(self.buffer):
            self.fail(what, size)
        values = np.frombuffer(self.buffer, self.order + 'f8', count * width, self.pos)
        self.pos += size
        return values.reshape(count, width)

    def finish(self) -> None:
        """Check that at most the DDS padding follows the last field."""
        trailing = len(self.buffer) - self.pos
        if trailing > MAX_TRAILING:
            raise CdrError(f'{self.typename}: expected at most {MAX_TRAILING} bytes of padding '
                           f'after the last field (byte {self.pos}), found {trailing}; the data '
                           f'is not a {self.typename}')


def _shortened(raw):
    return repr(raw) if len(raw) <= 40 else repr(raw[:40])[:-1] + "...'"


class Writer:
    """Little-endian CDR serializer collecting byte blocks."""

    def __init__(self) -> None:
        self.parts: List[BytesLike] = [ENCAPSULATION_LE]
        self.size = 0

    def raw(self, block: BytesLike) -> None:
        """Append bytes as they are."""
        self.parts.append(block)
        self.size += len(block)

    def align(self, alignment: int) -> None:
        """Write the zero padding before a field of ``alignment``."""
        padding = pad(self.size, alignment)
        if padding:
            self.raw(bytes(padding))

    def scalar(self, code: str, value: SupportsIndex) -> None:
        """Write an int32 (``code`` ``'i'``) or uint32 (``'I'``)."""
        self.align(4)
        self.raw(_SCALARS['<' + code].pack(value))

    def string(self, encoded: bytes) -> None:
        """Write a string from its UTF-8 bytes."""
        self.scalar('I', len(encoded) + 1)
        self.raw(encoded + b'\x00')

    def header(self, header: Header) -> None:
        """Write a ``std_msgs/msg/Header``."""
        self.scalar('i', header.sec)
        self.scalar('I', header.nanosec)
        self.string(encoded_text(header.frame_id, 'header.frame_id'))

    def values(self, values: np.ndarray) -> None:
        """Write rows of float64 as one block."""
        if len(values):
            self.align(8)
        # A view (``data``, the array's memoryview): getvalue's join is the only copy of the
        # (large) block.
        self.raw(np.ascontiguousarray(values, '<f8').reshape(-1).view(np.uint8).data)

    def getvalue(self) -> bytes:
        """Return the message."""
        return b''.join(self.parts)


_SIZES = {'u1': 1, 'i4': 4, 'u4': 4, 'f8': 8}
# Built once: a dtype's construction costs more than placing it in a record.
_DTYPES = {(order, code): np.dtype(order + code) for order in '<>' for code in _SIZES}


def record_dtype(fields: Sequence[RecordField], start: int, order: str = '<',
                 itemsize: Optional[int] = None) -> np.dtype:
    """
    Return the numpy record dtype of CDR fields laid out from offset ``start``.

    Parameters
    ----------
    fields : sequence of (str, str or numpy.dtype, int or None)
        Name, type (``'u1'``, ``'i4'``, ``'u4'``, ``'f8'``, or a record dtype placed without
        padding) and element count of every field; count None is a scalar, a count of 0 takes
        no bytes and no padding, as CDR writes an empty sequence.
    start : int
        Offset of the record counted after the encapsulation header (``-4``: the record
        includes the encapsulation header); the padding depends on it.
    order : str
        ``'<'`` or ``'>'``.
    itemsize : int, optional
        Record size; the end of the last field if omitted.

    Returns
    -------
    numpy.dtype

    """
    return _record_dtype(tuple(fields), start, order, itemsize)


@functools.lru_cache(maxsize=256)
def _record_dtype(fields: Tuple[RecordField, ...], start: int, order: str,
                  itemsize: Optional[int]) -> np.dtype:
    """``record_dtype``, made once per layout: a stream's batches share a few layouts."""
    names, formats, offsets = [], [], []
    offset = 0
    for name, code, count in fields:
        if isinstance(code, np.dtype):
            element, size = code, code.itemsize
        else:
            element, size = _DTYPES[order, code], _SIZES[code]
            if count != 0:
                offset += pad(start + offset, size)
        names.append(name)
        formats.append(element if count is None else (element, (count,)))
        offsets.append(offset)
        offset += size * (1 if count is None else count)
    return np.dtype({'names': names, 'formats': formats, 'offsets': offsets,
                     'itemsize': offset if itemsize is None else itemsize})


def stamped_fields(string_lengths: Sequence[int], width: int) -> List[RecordField]:
    """
    List the fields of a header, more strings and ``width`` float64, for :func:`record_dtype`.

    ``string_lengths`` are the stored lengths (NUL included) of the header's frame id and of
    the strings after it; the fields are ``sec``, ``nanosec``, ``length<i>``, ``text<i>`` and
    ``values``.
    """
    fields: List[RecordField] = [('sec', 'i4', None), ('nanosec', 'u4', None)]
    for index, length in enumerate(string_lengths):
        fields += [(f'length{index}', 'u4', None), (f'text{index}', 'u1', length)]
    return fields + [('values', 'f8', width)]


def decode_texts(rows: np.ndarray) -> Tuple[Tuple[Optional[str], ...], np.ndarray]:
    """
    Decode ``(N, L)`` NUL-stripped UTF-8 rows, each distinct value once.

    Returns
    -------
    texts : tuple of str or None, length N
        The texts; None for a row that is not UTF-8.
    invalid : ndarray of intp
        The rows that are not UTF-8, usually none.

    """
    if rows.shape[1] == 0:
        return ('',) * len(rows), _NONE
    if len(rows) and np.all(rows == rows[0]):
        # One text for every row, the usual case: nothing to sort.
        unique, inverse = rows[:1], np.zeros(len(rows), np.intp)
    else:
        unique, inverse = np.unique(
            np.ascontiguousarray(rows).view('V%d' % rows.shape[1]).ravel(), return_inverse=True)
    texts = [_utf8_or_none(value.tobytes()) for value in unique]
    inverse = inverse.ravel()
    invalid = _NONE
    if None in texts:
        invalid = np.flatnonzero(np.isin(inverse, [i for i, t in enumerate(texts) if t is None]))
    return tuple(np.array(texts, dtype=object)[inverse].tolist()), invalid


_NONE = np.zeros(0, np.intp)


def _utf8_or_none(raw):
    try:
        return raw.decode('utf-8')
    except UnicodeDecodeError:
        return None


def encoded_text(text: object, name: str) -> bytes:
    """
    Encode a frame id or name given to an encoder as UTF-8.

    Raises
    ------
    AdapterError
        ``text`` is not a str, or is one that UTF-8 cannot encode (lone surrogates).

    """
    if not isinstance(text, str):
        raise AdapterError(f'{name} must be a str, got {type(text).__name__} {text!r}')
    try:
        return text.encode('utf-8')
    except UnicodeEncodeError as exc:
        raise AdapterError(f'{name} must be encodable as UTF-8, got {text!r} ({exc.reason} at '
                           f'character {exc.start})') from None


def stamped_record_size(string_count: int, width: int) -> int:
    """Return the least bytes of a header, ``string_count - 1`` more strings and ``width`` f8."""
    return 8 + string_count * MIN_STRING_SIZE + 8 * width


def read_stamped_records(reader: Reader, count: int, first: int, item: StampedItem,
                         width: int) -> StampedRows:
    """
    Read ``count`` records of a header, more strings and ``width`` float64, one by one.

    Parameters
    ----------
    reader : Reader
        Positioned at the first record.
    count : int
        Records to read; a length that passed ``Reader.sequence_length``, which bounds the
        allocation.
    first : int
        Index of the first record in its sequence, for the error texts.
    item : StampedItem
        Field names of a record.
    width : int
        Float64 values after the strings.

    Returns
    -------
    StampedRows

    """
    sec = np.empty(count, np.int64)
    nanosec = np.empty(count, np.int64)
    texts: Tuple[List[str], ...] = tuple([] for _ in item.strings)
    values = np.empty((count, width))
    for index in range(count):
        name = f'{item.sequence}[{first + index}].'
        sec[index], nanosec[index] = reader.stamp(name + 'header.stamp')
        for column, string in zip(texts, item.strings):
            column.append(reader.string(name + string))
        values[index] = reader.values(1, width, name + item.values)[0]
    return StampedRows(joined_stamps(sec, nanosec), tuple(map(tuple, texts)), values)


def read_stamped_block(reader: Reader, count: int, string_count: int,
                       width: int) -> Optional[StampedRows]:
    """
    Read ``count`` records like ``read_stamped_records`` in one block, or return None.

    The guess that every string is as long as in the first record is checked on every record's
    length fields: if all agree, each record starts where the guess put it, by induction. None
    (and ``reader`` unmoved) when the records differ in layout or hold a malformed string;
    the record-by-record reader then decodes them or names the fault.
    """
    start = reader.pos
    lengths = []
    offset = start + 8
    for _ in range(string_count):
        offset += pad(offset - ENCAPSULATION_SIZE, 4)
        if offset + 4 > len(reader.buffer):
            return None
        length, = _SCALARS[reader.order + 'I'].unpack_from(reader.buffer, offset)
        if length == 0 or offset + 4 + length > len(reader.buffer):
            return None
        lengths.append(length)
        offset += 4 + length
    record = record_dtype(stamped_fields(lengths, width), start - ENCAPSULATION_SIZE,
                          reader.order)
    if start + count * record.itemsize > len(reader.buffer):
        return None
    records = np.frombuffer(reader.buffer, record, count, start)
    # A stamp past its nanoseconds is a fault the record-by-record reader names.
    if np.any(records['nanosec'] >= NS_PER_S):
        return None
    texts: List[Tuple[str, ...]] = []
    for index, length in enumerate(lengths):
        rows = records[f'text{index}']
        if np.any(records[f'length{index}'] != length) or np.any(rows[:, -1] != 0):
            return None
        column, invalid = decode_texts(rows[:, :-1])
        if len(invalid):
            return None
        # No row is invalid: every text is a str.
        texts.append(cast(Tuple[str, ...], column))
    reader.pos = start + count * record.itemsize
    return StampedRows(joined_stamps(records['sec'], records['nanosec']), tuple(texts),
                       records['values'])


def read_stamped_sequence(reader: Reader, count: int, item: StampedItem,
                          width: int) -> StampedRows:
    """
    Read a sequence of ``count`` records like ``read_stamped_records``, in blocks where possible.

    The first record may start 4 bytes off the 8-byte grid that all later ones share, so its
    padding can differ: it is read on its own, the rest in one block when they allow it.

    Returns
    -------
    StampedRows
        Values in native float64.

    """
    first = read_stamped_records(reader, min(count, 1), 0, item, width)
    rest = read_stamped_block(reader, count - 1, len(item.strings), width) if count > 1 else None
    if rest is None:
        rest = read_stamped_records(reader, max(count - 1, 0), 1, item, width)
    values = np.concatenate((first.values, rest.values)).astype(np.float64, copy=False)
    return StampedRows(np.concatenate((first.stamps_ns, rest.stamps_ns)),
                       tuple(a + b for a, b in zip(first.texts, rest.texts)), values)


def record_block(prefix: bytes, count: int, fields: Sequence[RecordField]
                 ) -> Tuple[np.ndarray, Tuple[Tuple[np.ndarray, slice], ...]]:
    """
    Allocate a zeroed message: ``prefix`` then ``count >= 1`` records of ``fields``.

    The first record may start 4 bytes off the 8-byte grid that all later ones share, so it gets
    its own record layout; the later ones, which end on the grid, share one.

    Parameters
    ----------
    prefix : bytes
        The message up to the first record, encapsulation header included.
    count : int
        Number of records, at least 1.
    fields : sequence
        The record's fields, as :func:`record_dtype` takes them.

    Returns
    -------
    message : ndarray of uint8
        The message; zeros are the padding.
    groups : tuple of (ndarray, slice)
        Record views of the first record and of the others, each with the rows it holds.

    """
    start = len(prefix) - ENCAPSULATION_SIZE
    first = record_dtype(fields, start)
    rest = record_dtype(fields, start + first.itemsize)
    split = len(prefix) + first.itemsize
    message = np.zeros(split + (count - 1) * rest.itemsize, np.uint8)
    message[:len(prefix)] = np.frombuffer(prefix, np.uint8)
    return message, ((message[len(prefix):split].view(first), slice(0, 1)),
                     (message[split:].view(rest), slice(1, None)))


# Records cut per struct unpack call by split_records: fewer, larger calls.
_SPLIT_GROUP = 16


def split_records(records: np.ndarray) -> List[bytes]:
    """Return the bytes of every record of a record array, as separate messages."""
    # A struct of _SPLIT_GROUP fields of the record's size copies each message once, straight
    # into its bytes, with one unpack per group instead of one slice per message.
    data = np.ascontiguousarray(records).view(np.uint8).data
    size = records.dtype.itemsize
    grouped = len(records) // _SPLIT_GROUP * _SPLIT_GROUP * size
    return list(chain.from_iterable(chain(
        struct.Struct(f'{size}s' * _SPLIT_GROUP).iter_unpack(data[:grouped]),
        struct.Struct(f'{size}s').iter_unpack(data[grouped:]))))
