"""
Numpy views of pose messages: validated, read-only arrays next to the message header.

``PoseStampedData``, ``PoseArrayData`` and ``PathData`` are what the ``*_to_numpy`` functions
return and what the ``numpy_to_*`` functions build from, whichever message representation
(rclpy objects, rosbags objects or CDR bytes) is on the other side. The CDR encoders of
PoseArray and Path only read the arrays: they run the same validation through
``checked_poses`` and ``checked_path``, without the copies.
"""

from dataclasses import dataclass
from typing import Optional, Sequence, Tuple, Union

from msg_adapters.errors import AdapterError
from msg_adapters.header import check_header
from msg_adapters.header import Header
from msg_adapters.header import header_or_default
from msg_adapters.stamps import INT32_MAX
from msg_adapters.stamps import INT32_MIN
from msg_adapters.stamps import NS_PER_S
import numpy as np
from numpy.typing import ArrayLike

# x y z qx qy qz qw, as geometry_msgs/Pose stores them.
_POSE_VALUES = 7


def float_array(value: ArrayLike, name: str, shape: Tuple[int, ...], copy: bool) -> np.ndarray:
    """
    Check ``value`` as a float64 array of ``shape`` (``-1``: any length, first axis only).

    With ``copy`` the result is a read-only copy; without, it is ``value`` itself when that is
    already a float64 array, for callers that only read it (the encoders).
    """
    if not copy and type(value) is np.ndarray and value.dtype == np.float64 and \
            value.ndim == 2 and shape[0] == -1 and value.shape[1] == shape[1]:
        # The encoders' usual argument, checked without numpy's conversion machinery.
        return value
    try:
        array = np.array(value, dtype=np.float64, copy=True if copy else None)
    except (TypeError, ValueError) as exc:
        raise AdapterError(f'{name} must be numeric, got {exc}') from None
    if shape[0] == -1 and array.ndim == 1 and array.size == 0:
        # An empty list has shape (0,); it is the natural spelling of zero poses.
        array = array.reshape(0, shape[1])
    if array.ndim != len(shape) or any(
            want not in (-1, got) for want, got in zip(shape, array.shape)):
        wanted = '(N, %d)' % shape[1] if shape[0] == -1 else str(shape)
        raise AdapterError(f'{name} must have shape {wanted}, got {array.shape}')
    if copy:
        array.setflags(write=False)
    return array


def checked_rows(value: ArrayLike, name: str, count: int, width: int,
                 copy: bool = False) -> np.ndarray:
    """
    Check ``value`` as a ``(count, width)`` float64 array, e.g. positions or velocities.

    ``copy`` as for ``float_array``.

    Raises
    ------
    AdapterError
        Not numeric, or another shape.

    """
    array = float_array(value, name, (-1, width), copy)
    if len(array) != count:
        raise AdapterError(f'{name} must have shape ({count}, {width}), got {array.shape}')
    return array


def set_checked(instance: object, name: str, value: object) -> None:
    """
    Store the validated copy of a field in a frozen dataclass, in its ``__post_init__``.

    The containers are frozen: nothing changes them once they are made, so they store what
    their checks return through ``object.__setattr__``, once.
    """
    object.__setattr__(instance, name, value)


def checked_poses(positions: ArrayLike, quat_xyzw: ArrayLike,
                  copy: bool = False) -> Tuple[np.ndarray, np.ndarray]:
    """
    Validate the pose arrays of a PoseArray or Path.

    Parameters
    ----------
    positions : array_like, shape (N, 3)
        Positions (x, y, z).
    quat_xyzw : array_like, shape (N, 4)
        Orientations (x, y, z, w).
    copy : bool
        Return read-only copies; otherwise the inputs themselves where they are float64 arrays.

    Returns
    -------
    positions : ndarray of float64, shape (N, 3)
        The positions.
    quat_xyzw : ndarray of float64, shape (N, 4)
        The orientations.

    Raises
    ------
    AdapterError
        Arrays of the wrong shape or length or not numeric.

    """
    positions = float_array(positions, 'positions', (-1, 3), copy)
    quat_xyzw = float_array(quat_xyzw, 'quat_xyzw', (-1, 4), copy)
    if len(positions) != len(quat_xyzw):
        raise AdapterError(f'positions and quat_xyzw must have the same length, got '
                           f'{len(positions)} and {len(quat_xyzw)}')
    return positions, quat_xyzw


def checked_path(positions: ArrayLike, quat_xyzw: ArrayLike, stamps_ns: ArrayLike,
                 frame_ids: Union[str, Sequence[str]], copy: bool = False
                 ) -> Tuple[np.ndarray, np.ndarray, np.ndarray, Tuple[str, ...]]:
    """
    Validate the per-pose fields of a Path.

    Parameters
    ----------
    positions : array_like, shape (N, 3)
        Positions (x, y, z).
    quat_xyzw : array_like, shape (N, 4)
        Orientations (x, y, z, w).
    stamps_ns : array_like of int, shape (N,)
        Stamp of every pose in nanoseconds.
    frame_ids : str or sequence of str
        Frame id of every pose, or one for all.
    copy : bool
        Return read-only arrays of their own; otherwise the inputs themselves where they
        already have the right dtype.

    Returns
    -------
    positions : ndarray of float64, shape (N, 3)
        The positions.
    quat_xyzw : ndarray of float64, shape (N, 4)
        The orientations.
    stamps_ns : ndarray of int64, shape (N,)
        The stamps.
    frame_ids : tuple of str, length N
        The frame ids.

    Raises
    ------
    AdapterError
        Arrays of the wrong shape, length or dtype, stamps outside the int32 seconds range, or
        frame ids that are not str.

    """
    positions, quat_xyzw = checked_poses(positions, quat_xyzw, copy)
    count = len(positions)
    stamps = checked_stamps(stamps_ns, count, copy)
    return positions, quat_xyzw, stamps, checked_frame_ids(frame_ids, count)


def checked_stamps(stamps_ns: ArrayLike, count: int, copy: bool = False,
                   int32_seconds: bool = True, name: str = 'stamps_ns') -> np.ndarray:
    """
    Validate nanosecond stamps.

    Parameters
    ----------
    stamps_ns : array_like of int, shape (count,)
        Stamps in nanoseconds.
    count : int
        Number of stamps expected.
    copy : bool
        Return a read-only array of its own; otherwise ``stamps_ns`` itself if it is int64.
    int32_seconds : bool
        Require stamps that a message's int32 ``sec`` field can hold, as encoding does;
        stream containers built from stamps of any origin may hold others.
    name : str
        Argument name for the error texts.

    Returns
    -------
    ndarray of int64, shape (count,)

    Raises
    ------
    AdapterError
        Not integers, the wrong shape, or (``int32_seconds``) outside the int32 seconds range.

    """
    stamps = np.asarray(stamps_ns)
    if stamps.size == 0:
        stamps = stamps.reshape(0).astype(np.int64)
    if stamps.dtype.kind not in 'iu':
        raise AdapterError(f'{name} must hold integer nanoseconds, got dtype {stamps.dtype}')
    if stamps.shape != (count,):
        raise AdapterError(f'{name} must have shape ({count},), got {stamps.shape}')
    if int32_seconds and count and (stamps.min() < INT32_MIN * NS_PER_S
                                    or stamps.max() >= (INT32_MAX + 1) * NS_PER_S):
        raise AdapterError(f'{name} must fit an int32 sec field, got values in '
                           f'[{stamps.min()}, {stamps.max()}]')
    stamps = stamps.astype(np.int64, copy=copy)
    if copy:
        stamps.setflags(write=False)
    return stamps


def checked_frame_ids(frame_ids: Union[str, Sequence[str]], count: int,
                      name: str = 'frame_ids') -> Tuple[str, ...]:
    """
    Validate one frame id per message or pose, or one str for all.

    Returns
    -------
    tuple of str, length ``count``

    Raises
    ------
    AdapterError
        Not a str or a sequence of ``count`` str.

    """
    if isinstance(frame_ids, str):
        # One frame for every pose needs no per-pose check.
        return (frame_ids,) * count
    try:
        checked = tuple(frame_ids)
    except TypeError:
        raise AdapterError(f'{name} must be a str or a sequence of str, got '
                           f'{type(frame_ids).__name__}') from None
    if len(checked) != count:
        raise AdapterError(f'{name} must hold {count} frame ids, got {len(checked)}')
    # map(type, ...) runs in C: no Python-level loop over the poses.
    if set(map(type, checked)) - {str}:
        raise AdapterError(f'{name} must all be str')
    return checked


def split_stamps(stamps_ns: np.ndarray) -> Tuple[np.ndarray, np.ndarray]:
    """
    Split nanosecond stamps as the messages store them.

    Parameters
    ----------
    stamps_ns : ndarray of int64, shape (N,)
        Stamps in nanoseconds.

    Returns
    -------
    sec : ndarray of int64, shape (N,)
        Floor of the stamps in seconds.
    nanosec : ndarray of int64, shape (N,)
        Remainders in ``[0, 10**9)``.

    """
    return np.divmod(stamps_ns, NS_PER_S)


def joined_stamps(sec: np.ndarray, nanosec: np.ndarray) -> np.ndarray:
    """
    Join stamps as the messages store them into nanoseconds; the inverse of ``split_stamps``.

    Parameters
    ----------
    sec : ndarray of int, shape (N,)
        Seconds of the stamps.
    nanosec : ndarray of int, shape (N,)
        Nanoseconds of the stamps, as decoded (below 10**9).

    Returns
    -------
    ndarray of int64, shape (N,)
        ``sec * 10**9 + nanosec``.

    """
    return sec.astype(np.int64, copy=False) * NS_PER_S + nanosec


def pose_rows(positions: np.ndarray, quat_xyzw: np.ndarray) -> np.ndarray:
    """
    Join positions and orientations into the 7 values a pose message stores.

    Parameters
    ----------
    positions : ndarray, shape (..., 3)
        Positions (x, y, z).
    quat_xyzw : ndarray, shape (..., 4)
        Orientations (x, y, z, w).

    Returns
    -------
    ndarray, shape (..., 7)
        ``x, y, z, qx, qy, qz, qw`` of every pose: a read-only view when the two arrays are
        the column views ``split_pose_rows`` gives of one such array, else a new array.

    """
    rows = _shared_rows(positions, quat_xyzw)
    return np.concatenate((positions, quat_xyzw), axis=-1) if rows is None else rows


def checked_pose(position: ArrayLike, quat_xyzw: ArrayLike) -> np.ndarray:
    """
    Validate one pose as ``PoseStampedData`` does and join it into the 7 values a Pose stores.

    Parameters
    ----------
    position : array_like, shape (3,)
        Position (x, y, z).
    quat_xyzw : array_like, shape (4,)
        Orientation (x, y, z, w).

    Returns
    -------
    ndarray of float64, shape (7,)
        ``x, y, z, qx, qy, qz, qw``.

    Raises
    ------
    AdapterError
        Arrays of the wrong shape or not numeric.

    """
    return pose_rows(float_array(position, 'position', (3,), False),
                     float_array(quat_xyzw, 'quat_xyzw', (4,), False))


def _shared_rows(positions, quat_xyzw):
    """Return the ``(N, 7)`` float64 rows that ``positions`` and ``quat_xyzw`` are columns of."""
    base = getattr(positions, 'base', None)
    if not (isinstance(base, np.ndarray) and base is getattr(quat_xyzw, 'base', None)
            and base.flags.c_contiguous and len(positions) == len(quat_xyzw)
            and all(a.ndim == 2 and a.dtype == np.float64 and a.strides == (8 * _POSE_VALUES, 8)
                    for a in (positions, quat_xyzw))):
        return None
    start = positions.ctypes.data
    # Adjacent columns of one buffer: the rows end where the orientations do, inside it.
    if quat_xyzw.ctypes.data != start + 24:
        return None
    rows = np.ndarray((len(positions), _POSE_VALUES), np.float64, base,
                      start - base.ctypes.data, positions.strides)
    rows.flags.writeable = False
    return rows


def split_pose_rows(values: np.ndarray) -> Tuple[np.ndarray, np.ndarray]:
    """
    Split the 7 values of every pose into position and orientation; the inverse of ``pose_rows``.

    Parameters
    ----------
    values : ndarray, shape (..., 7)
        ``x, y, z, qx, qy, qz, qw`` of every pose.

    Returns
    -------
    positions : ndarray, shape (..., 3)
        View of the positions.
    quat_xyzw : ndarray, shape (..., 4)
        View of the orientations.

    """
    return values[..., :3], values[..., 3:]


def checked_path_message(
        positions: ArrayLike, quat_xyzw: ArrayLike, stamps_ns: ArrayLike,
        header: Optional[Header], frame_ids: Union[str, Sequence[str], None]
) -> Tuple[Header, np.ndarray, np.ndarray, np.ndarray, Tuple[str, ...]]:
    """
    Validate the arguments of a Path encoder or builder, applying their defaults.

    Parameters
    ----------
    positions : array_like, shape (N, 3)
        Positions (x, y, z).
    quat_xyzw : array_like, shape (N, 4)
        Orientations (x, y, z, w).
    stamps_ns : array_like of int, shape (N,)
        Stamp of every pose in nanoseconds.
    header : Header or None
        Header of the path; stamp 0 and an empty frame id if None.
    frame_ids : str or sequence of str or None
        Frame id of every pose, or one for all; the path header's frame id if None.

    Returns
    -------
    header : Header
        The path header.
    positions, quat_xyzw, stamps_ns, frame_ids
        As ``checked_path`` returns them, without copies: the callers only read them.

    Raises
    ------
    AdapterError
        As ``checked_path``, or a header that is not a Header.

    """
    header = header_or_default(header)
    return (header,) + checked_path(positions, quat_xyzw, stamps_ns,
                                    header.frame_id if frame_ids is None else frame_ids)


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

    def __post_init__(self) -> None:
        """Validate the header and copy the arrays read-only."""
        check_header(self.header)
        set_checked(self, 'position', float_array(self.position, 'position', (3,), True))
        set_checked(self, 'quat_xyzw', float_array(self.quat_xyzw, 'quat_xyzw', (4,), True))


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

    def __post_init__(self) -> None:
        """Validate the header and copy the arrays read-only."""
        check_header(self.header)
        positions, quat_xyzw = checked_poses(self.positions, self.quat_xyzw, copy=True)
        set_checked(self, 'positions', positions)
        set_checked(self, 'quat_xyzw', quat_xyzw)

    @classmethod
    def from_rows(cls, header: Header, rows: np.ndarray) -> 'PoseArrayData':
        """
        Build from the 7 values of every pose, copied once: a decoder's fast path.

        Parameters
        ----------
        header : Header
            The message header.
        rows : ndarray, shape (N, 7)
            ``x, y, z, qx, qy, qz, qw`` of every pose, any float byte order.

        Returns
        -------
        PoseArrayData
            Its arrays are column views of one read-only float64 copy of ``rows``.

        """
        check_header(header)
        if rows.ndim != 2 or rows.shape[1] != _POSE_VALUES:
            raise AdapterError(f'rows must have shape (N, {_POSE_VALUES}), got {rows.shape}')
        copied = rows.astype(np.float64)
        copied.setflags(write=False)
        # The checks of __post_init__ hold by construction: one copy, not two.
        data = object.__new__(cls)
        set_checked(data, 'header', header)
        set_checked(data, 'positions', copied[:, :3])
        set_checked(data, 'quat_xyzw', copied[:, 3:])
        return data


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
    frame_ids: Tuple[str, ...]

    def __post_init__(self) -> None:
        """Validate every field and copy the arrays read-only."""
        check_header(self.header)
        fields = checked_path(self.positions, self.quat_xyzw, self.stamps_ns, self.frame_ids,
                              copy=True)
        for name, value in zip(('positions', 'quat_xyzw', 'stamps_ns', 'frame_ids'), fields):
            set_checked(self, name, value)

    @property
    def stamps_sec_nanosec(self) -> Tuple[np.ndarray, np.ndarray]:
        """Stamps split as the messages store them: ``(sec int64 (N,), nanosec int64 (N,))``."""
        return split_stamps(self.stamps_ns)
