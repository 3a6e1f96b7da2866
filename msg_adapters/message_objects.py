"""
ROS message objects <-> numpy, for rclpy and rosbags alike.

rclpy's generated classes and rosbags' dataclasses expose the same field names and accept the
same keyword arguments, so one reader serves both and one builder serves both once it is given
the library's classes (:class:`MessageClasses`). Message objects hold one Python object per pose;
field access goes through ``operator.attrgetter`` mapped in C rather than Python loops.
"""

from operator import attrgetter
from typing import NamedTuple, Optional, Sequence, Tuple, Union

from msg_adapters.errors import AdapterError
from msg_adapters.header import check_header
from msg_adapters.header import Header
from msg_adapters.header import header_or_default
from msg_adapters.pose_data import checked_path_message
from msg_adapters.pose_data import checked_pose
from msg_adapters.pose_data import checked_poses
from msg_adapters.pose_data import joined_stamps
from msg_adapters.pose_data import PathData
from msg_adapters.pose_data import pose_rows
from msg_adapters.pose_data import PoseArrayData
from msg_adapters.pose_data import PoseStampedData
from msg_adapters.pose_data import split_pose_rows
from msg_adapters.pose_data import split_stamps
import numpy as np
from numpy.typing import ArrayLike

_POSE_FIELDS = ('position.x', 'position.y', 'position.z',
                'orientation.x', 'orientation.y', 'orientation.z', 'orientation.w')
_POSE_VALUES = attrgetter(*_POSE_FIELDS)
_STAMPED_POSE_VALUES = attrgetter(*('pose.' + field for field in _POSE_FIELDS))
_STAMPED_POSE_STAMP = attrgetter('header.stamp.sec', 'header.stamp.nanosec')
_STAMPED_POSE_FRAME = attrgetter('header.frame_id')


def _read(msg, typename, extract):
    try:
        return extract(msg)
    except AttributeError as exc:
        raise AdapterError(f'expected a {typename} message object, got '
                           f'{type(msg).__name__}: {exc}') from None


def _header(msg):
    return Header(msg.stamp.sec, msg.stamp.nanosec, msg.frame_id)


def _pose_rows(poses, getter):
    return np.array(list(map(getter, poses)), dtype=np.float64).reshape(len(poses), 7)


def msg_to_header(msg: object) -> Header:
    """
    Read a ``std_msgs/msg/Header`` message object.

    Parameters
    ----------
    msg : std_msgs.msg.Header
        rclpy or rosbags message object.

    Returns
    -------
    Header
        Stamp and frame id.

    Raises
    ------
    AdapterError
        ``msg`` lacks a header field.

    """
    return _read(msg, 'std_msgs/msg/Header', _header)


def pose_to_numpy(msg: object) -> Tuple[np.ndarray, np.ndarray]:
    """
    Read a ``geometry_msgs/msg/Pose`` message object.

    Parameters
    ----------
    msg : geometry_msgs.msg.Pose
        rclpy or rosbags message object.

    Returns
    -------
    position : ndarray, shape (3,)
        Position (x, y, z).
    quat_xyzw : ndarray, shape (4,)
        Orientation (x, y, z, w).

    Raises
    ------
    AdapterError
        ``msg`` lacks a pose field.

    """
    values = np.array(_read(msg, 'geometry_msgs/msg/Pose', _POSE_VALUES), dtype=np.float64)
    return split_pose_rows(values)


def pose_stamped_to_numpy(msg: object) -> PoseStampedData:
    """
    Read a ``geometry_msgs/msg/PoseStamped`` message object.

    Parameters
    ----------
    msg : geometry_msgs.msg.PoseStamped
        rclpy or rosbags message object.

    Returns
    -------
    PoseStampedData
        Header, position and orientation.

    Raises
    ------
    AdapterError
        ``msg`` lacks a field of the message type.

    """
    def extract(message):
        values = _STAMPED_POSE_VALUES(message)
        return PoseStampedData(_header(message.header), values[:3], values[3:])

    return _read(msg, 'geometry_msgs/msg/PoseStamped', extract)


def pose_array_to_numpy(msg: object) -> PoseArrayData:
    """
    Read a ``geometry_msgs/msg/PoseArray`` message object.

    Parameters
    ----------
    msg : geometry_msgs.msg.PoseArray
        rclpy or rosbags message object.

    Returns
    -------
    PoseArrayData
        Header, positions ``(N, 3)`` and orientations ``(N, 4)``.

    Raises
    ------
    AdapterError
        ``msg`` lacks a field of the message type.

    """
    def extract(message):
        values = _pose_rows(message.poses, _POSE_VALUES)
        return PoseArrayData.from_rows(_header(message.header), values)

    return _read(msg, 'geometry_msgs/msg/PoseArray', extract)


def path_to_numpy(msg: object) -> PathData:
    """
    Read a ``nav_msgs/msg/Path`` message object.

    Parameters
    ----------
    msg : nav_msgs.msg.Path
        rclpy or rosbags message object.

    Returns
    -------
    PathData
        Path header, positions ``(N, 3)``, orientations ``(N, 4)``, and every pose's stamp
        and frame id.

    Raises
    ------
    AdapterError
        ``msg`` lacks a field of the message type.

    """
    def extract(message):
        poses = message.poses
        values = _pose_rows(poses, _STAMPED_POSE_VALUES)
        stamps = np.array(list(map(_STAMPED_POSE_STAMP, poses)), np.int64).reshape(-1, 2)
        return PathData(_header(message.header), *split_pose_rows(values),
                        joined_stamps(stamps[:, 0], stamps[:, 1]),
                        tuple(map(_STAMPED_POSE_FRAME, poses)))

    return _read(msg, 'nav_msgs/msg/Path', extract)


class MessageClasses(NamedTuple):
    """The message classes of one library (rclpy or rosbags) that the builder needs."""

    time: type
    header: type
    point: type
    quaternion: type
    pose: type
    pose_stamped: type
    pose_array: type
    path: type


class MessageBuilder:
    """
    Builds message objects of one library from numpy arrays.

    Parameters
    ----------
    classes : MessageClasses
        The library's message classes.

    """

    def __init__(self, classes: MessageClasses) -> None:
        self._classes = classes

    def header_to_msg(self, header: Header) -> object:
        """
        Build a ``std_msgs/msg/Header`` message object.

        Parameters
        ----------
        header : Header
            Stamp and frame id.

        Returns
        -------
        std_msgs.msg.Header
            The message object.

        Raises
        ------
        AdapterError
            ``header`` is not a Header.

        """
        check_header(header)
        return self._header(header.sec, header.nanosec, header.frame_id)

    def _header(self, sec, nanosec, frame_id):
        classes = self._classes
        return classes.header(stamp=classes.time(sec=sec, nanosec=nanosec), frame_id=frame_id)

    def _pose(self, values):
        classes = self._classes
        return classes.pose(
            position=classes.point(x=values[0], y=values[1], z=values[2]),
            orientation=classes.quaternion(x=values[3], y=values[4], z=values[5], w=values[6]))

    def _pose_list(self, positions, quat_xyzw):
        # tolist() hands the constructors Python floats, which rclpy's setters require.
        return [self._pose(row) for row in pose_rows(positions, quat_xyzw).tolist()]

    def numpy_to_pose(self, position: ArrayLike, quat_xyzw: ArrayLike) -> object:
        """
        Build a ``geometry_msgs/msg/Pose`` message object.

        Parameters
        ----------
        position : array_like, shape (3,)
            Position (x, y, z).
        quat_xyzw : array_like, shape (4,)
            Orientation (x, y, z, w), stored as given.

        Returns
        -------
        geometry_msgs.msg.Pose
            The message object.

        Raises
        ------
        AdapterError
            Arrays of the wrong shape or not numeric.

        """
        return self._pose(checked_pose(position, quat_xyzw).tolist())

    def numpy_to_pose_stamped(self, position: ArrayLike, quat_xyzw: ArrayLike,
                              header: Optional[Header] = None) -> object:
        """
        Build a ``geometry_msgs/msg/PoseStamped`` message object.

        Parameters
        ----------
        position : array_like, shape (3,)
            Position (x, y, z).
        quat_xyzw : array_like, shape (4,)
            Orientation (x, y, z, w), stored as given.
        header : Header, optional
            Message header; stamp 0 and an empty frame id if omitted.

        Returns
        -------
        geometry_msgs.msg.PoseStamped
            The message object.

        Raises
        ------
        AdapterError
            Arrays of the wrong shape or not numeric, or a header that is not a Header.

        """
        header = header_or_default(header)
        return self._classes.pose_stamped(
            header=self.header_to_msg(header),
            pose=self._pose(checked_pose(position, quat_xyzw).tolist()))

    def numpy_to_pose_array(self, positions: ArrayLike, quat_xyzw: ArrayLike,
                            header: Optional[Header] = None) -> object:
        """
        Build a ``geometry_msgs/msg/PoseArray`` message object.

        Parameters
        ----------
        positions : array_like, shape (N, 3)
            Positions (x, y, z).
        quat_xyzw : array_like, shape (N, 4)
            Orientations (x, y, z, w), stored as given.
        header : Header, optional
            Message header; stamp 0 and an empty frame id if omitted.

        Returns
        -------
        geometry_msgs.msg.PoseArray
            The message object.

        Raises
        ------
        AdapterError
            Arrays of the wrong shape or length or not numeric, or a header that is not a
            Header.

        """
        header = header_or_default(header)
        # The builder only reads the arrays: they are checked without copies.
        positions, quat_xyzw = checked_poses(positions, quat_xyzw)
        return self._classes.pose_array(header=self.header_to_msg(header),
                                        poses=self._pose_list(positions, quat_xyzw))

    def numpy_to_path(self, positions: ArrayLike, quat_xyzw: ArrayLike, stamps_ns: ArrayLike,
                      header: Optional[Header] = None,
                      frame_ids: Union[str, Sequence[str], None] = None) -> object:
        """
        Build a ``nav_msgs/msg/Path`` message object.

        Parameters
        ----------
        positions : array_like, shape (N, 3)
            Positions (x, y, z).
        quat_xyzw : array_like, shape (N, 4)
            Orientations (x, y, z, w), stored as given.
        stamps_ns : array_like of int, shape (N,)
            Stamp of every pose in nanoseconds.
        header : Header, optional
            Header of the path; stamp 0 and an empty frame id if omitted.
        frame_ids : str or sequence of str, optional
            Frame id of every pose, or one for all; the path header's frame id if omitted.

        Returns
        -------
        nav_msgs.msg.Path
            The message object.

        Raises
        ------
        AdapterError
            Arrays of the wrong shape or length or type, or a header that is not a Header.

        """
        header, positions, quat_xyzw, stamps_ns, frame_ids = checked_path_message(
            positions, quat_xyzw, stamps_ns, header, frame_ids)
        sec, nanosec = split_stamps(stamps_ns)
        poses = [
            self._classes.pose_stamped(header=self._header(*stamp), pose=pose)
            for stamp, pose in zip(zip(sec.tolist(), nanosec.tolist(), frame_ids),
                                   self._pose_list(positions, quat_xyzw))]
        return self._classes.path(header=self.header_to_msg(header), poses=poses)
