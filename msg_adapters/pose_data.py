"""
Numpy views of pose messages: validated, read-only arrays next to the message header.

``PoseStampedData``, ``PoseArrayData`` and ``PathData`` are what the ``*_to_numpy`` functions
return and what the ``numpy_to_*`` functions build from, whichever message representation
(rclpy objects, rosbags objects or CDR bytes) is on the other side.
"""

from dataclasses import dataclass

from msg_adapters.errors import AdapterError
from msg_adapters.header import Header
import numpy as np

_NS_PER_S = 1_000_000_000
_INT32_MIN = -2 ** 31
_INT32_MAX = 2 ** 31 - 1


def _frozen_float_array(value, name, shape):
    """Copy ``value`` into a read-only float64 array of ``shape`` (``-1``: any length)."""
    try:
        array = np.array(value, dtype=np.float64)
    except (TypeError, ValueError) as exc:
        raise AdapterError(f'{name} must be numeric, got {exc}') from None
    if shape[0] == -1 and array.ndim == 1 and array.size == 0:
        # An empty list has shape (0,); it is the natural spelling of zero poses.
        array = array.reshape(0, shape[1])
    if array.ndim != len(shape) or any(
            want not in (-1, got) for want, got in zip(shape, array.shape)):
        wanted = '(N, %d)' % shape[1] if shape[0] == -1 else str(shape)
        raise AdapterError(f'{name} must have shape {wanted}, got {array.shape}')
    array.setflags(write=False)
    return array


def _check_header(header):
    if not isinstance(header, Header):
        raise AdapterError(f'header must be a Header, got {type(header).__name__}')


def _set(instance, name, value):
    # The dataclasses are frozen; their validated copies are stored through object.__setattr__.
    object.__setattr__(instance, name, value)


def _set_poses(instance, positions, quat_xyzw):
    positions = _frozen_float_array(positions, 'positions', (-1, 3))
    quat_xyzw = _frozen_float_array(quat_xyzw, 'quat_xyzw', (-1, 4))
    if len(positions) != len(quat_xyzw):
        raise AdapterError(f'positions and quat_xyzw must have the same length, got '
                           f'{len(positions)} and {len(quat_xyzw)}')
    _set(instance, 'positions', positions)
    _set(instance, 'quat_xyzw', quat_xyzw)


@dataclass(frozen=True, eq=False)
class PoseStampedData:
    """
    One ``geometry_msgs/msg/PoseStamped`` as numpy.

    Attributes
    ----------
    header : Header
        The message header.
    position : ndarray, shape (3,)
        Position (x, y, z).
    quat_xyzw : ndarray, shape (4,)
        Orientation quaternion (x, y, z, w), as stored (not normalised).

    """

    header: Header
    position: np.ndarray
    quat_xyzw: np.ndarray

    def __post_init__(self):
        """Validate the header and copy the arrays read-only."""
        _check_header(self.header)
        _set(self, 'position', _frozen_float_array(self.position, 'position', (3,)))
        _set(self, 'quat_xyzw', _frozen_float_array(self.quat_xyzw, 'quat_xyzw', (4,)))


@dataclass(frozen=True, eq=False)
class PoseArrayData:
    """
    One ``geometry_msgs/msg/PoseArray`` as numpy.

    Attributes
    ----------
    header : Header
        The message header.
    positions : ndarray, shape (N, 3)
        Positions (x, y, z), N >= 0.
    quat_xyzw : ndarray, shape (N, 4)
        Orientation quaternions (x, y, z, w), as stored (not normalised).

    """

    header: Header
    positions: np.ndarray
    quat_xyzw: np.ndarray

    def __post_init__(self):
        """Validate the header and copy the arrays read-only."""
        _check_header(self.header)
        _set_poses(self, self.positions, self.quat_xyzw)


@dataclass(frozen=True, eq=False)
class PathData:
    """
    One ``nav_msgs/msg/Path`` as numpy: each pose with its own stamp and frame id.

    Attributes
    ----------
    header : Header
        The header of the path message.
    positions : ndarray, shape (N, 3)
        Positions (x, y, z), N >= 0.
    quat_xyzw : ndarray, shape (N, 4)
        Orientation quaternions (x, y, z, w), as stored (not normalised).
    stamps_ns : ndarray of int64, shape (N,)
        Stamp of every pose's header in nanoseconds (``sec * 10**9 + nanosec``).
    frame_ids : tuple of str, length N
        Frame id of every pose's header. A single ``str`` passed here applies to every pose.

    """

    header: Header
    positions: np.ndarray
    quat_xyzw: np.ndarray
    stamps_ns: np.ndarray
    frame_ids: tuple

    def __post_init__(self):
        """Validate every field and copy the arrays read-only."""
        _check_header(self.header)
        _set_poses(self, self.positions, self.quat_xyzw)
        count = len(self.positions)
        stamps = np.asarray(self.stamps_ns)
        if stamps.size == 0:
            stamps = stamps.reshape(0).astype(np.int64)
        if stamps.dtype.kind not in 'iu':
            raise AdapterError(
                f'stamps_ns must hold integer nanoseconds, got dtype {stamps.dtype}')
        if stamps.shape != (count,):
            raise AdapterError(f'stamps_ns must have shape ({count},), got {stamps.shape}')
        if count and (stamps.min() < _INT32_MIN * _NS_PER_S
                      or stamps.max() >= (_INT32_MAX + 1) * _NS_PER_S):
            raise AdapterError('stamps_ns must fit an int32 sec field, got values in '
                               f'[{stamps.min()}, {stamps.max()}]')
        stamps = stamps.astype(np.int64)
        stamps.setflags(write=False)
        _set(self, 'stamps_ns', stamps)
        frame_ids = self.frame_ids
        if isinstance(frame_ids, str):
            frame_ids = (frame_ids,) * count
        try:
            frame_ids = tuple(frame_ids)
        except TypeError:
            raise AdapterError('frame_ids must be a str or a sequence of str, got '
                               f'{type(self.frame_ids).__name__}') from None
        if len(frame_ids) != count:
            raise AdapterError(f'frame_ids must hold {count} frame ids, got {len(frame_ids)}')
        # map(type, ...) runs in C: no Python-level loop over the poses.
        if set(map(type, frame_ids)) - {str}:
            raise AdapterError('frame_ids must all be str')
        _set(self, 'frame_ids', frame_ids)

    @property
    def stamps_sec_nanosec(self):
        """Stamps split as the messages store them: ``(sec int64 (N,), nanosec int64 (N,))``."""
        return np.divmod(self.stamps_ns, _NS_PER_S)
