"""
numpy -> raw CDR of pose streams: timed trajectories out.

Encoders that build many messages of one type from arrays at once (``numpy_to_*_batch``, a
list of bytes: ``PoseStamped``, ``Odometry``, ``TFMessage``), and one
``trajectory_msgs/msg/MultiDOFJointTrajectory`` with many points. The decoders are in
:mod:`msg_adapters.stream_decoders`.
"""

from typing import List, Optional, Sequence

from msg_adapters.cdr_io import ENCAPSULATION_LE
from msg_adapters.cdr_io import ENCAPSULATION_SIZE
from msg_adapters.cdr_io import encoded_text
from msg_adapters.cdr_io import record_block
from msg_adapters.cdr_io import record_dtype
from msg_adapters.cdr_io import split_records
from msg_adapters.cdr_io import stamped_fields
from msg_adapters.cdr_io import Writer
from msg_adapters.errors import AdapterError
from msg_adapters.header import Header
from msg_adapters.header import header_or_default
from msg_adapters.pose_data import checked_poses
from msg_adapters.pose_data import checked_rows
from msg_adapters.pose_data import checked_stamps
from msg_adapters.pose_data import split_stamps
from msg_adapters.stream_layouts import ANGULAR
from msg_adapters.stream_layouts import LINEAR
from msg_adapters.stream_layouts import ODOMETRY
from msg_adapters.stream_layouts import POSE
from msg_adapters.stream_layouts import TWIST
import numpy as np
from numpy.typing import ArrayLike


__all__ = [
    'multi_dof_joint_trajectory_size',
    'numpy_to_multi_dof_joint_trajectory',
    'numpy_to_odometry_batch',
    'numpy_to_pose_stamped_batch',
    'numpy_to_tf_message_batch',
]


def _stamped_messages(prefix_fields, stamps_ns, texts, width, names):
    """
    Zeroed records of messages that are ``prefix_fields`` then one stamped record.

    ``texts`` are the encoded strings, the same in every message; ``names`` name the
    arguments for the error texts.
    """
    stamps = checked_stamps(stamps_ns, len(np.asarray(stamps_ns).reshape(-1)))
    encoded = [encoded_text(text, name) for text, name in zip(texts, names)]
    lengths = [len(text) + 1 for text in encoded]
    fields = [('encapsulation', 'u1', ENCAPSULATION_SIZE)] + prefix_fields + \
        stamped_fields(lengths, width)
    records = np.zeros(len(stamps), record_dtype(fields, -ENCAPSULATION_SIZE))
    records['encapsulation'] = np.frombuffer(ENCAPSULATION_LE, np.uint8)
    records['sec'], records['nanosec'] = split_stamps(stamps)
    for index, text in enumerate(encoded):
        records[f'length{index}'] = len(text) + 1
        records[f'text{index}'][:, :-1] = np.frombuffer(text, np.uint8)
    return records


def numpy_to_pose_stamped_batch(stamps_ns: ArrayLike, positions: ArrayLike, quat_xyzw: ArrayLike,
                                frame_id: str = '') -> List[bytes]:
    """
    Encode one ``geometry_msgs/msg/PoseStamped`` per row as little-endian CDR.

    Parameters
    ----------
    stamps_ns : array_like of int, shape (M,)
        Header stamps in nanoseconds.
    positions : array_like, shape (M, 3)
        Positions (x, y, z).
    quat_xyzw : array_like, shape (M, 4)
        Orientations (x, y, z, w), written as given.
    frame_id : str
        Header frame id of every message.

    Returns
    -------
    list of bytes
        M messages, each with its encapsulation header.

    Raises
    ------
    AdapterError
        Arrays of the wrong shape, length or type, stamps outside the int32 seconds range, or
        a frame id that is not a str.

    """
    records = _stamped_messages([], stamps_ns, (frame_id,), POSE, ('frame_id',))
    positions, quat_xyzw = checked_poses(positions, quat_xyzw)
    count = len(records)
    records['values'][:, :3] = checked_rows(positions, 'positions', count, 3)
    records['values'][:, 3:] = quat_xyzw
    return split_records(records)


def numpy_to_odometry_batch(stamps_ns: ArrayLike, positions: ArrayLike, quat_xyzw: ArrayLike,
                            linear: ArrayLike, angular: ArrayLike, frame_id: str = '',
                            child_frame_id: str = '') -> List[bytes]:
    """
    Encode one ``nav_msgs/msg/Odometry`` per row as little-endian CDR, covariances zero.

    Parameters
    ----------
    stamps_ns : array_like of int, shape (M,)
        Header stamps in nanoseconds.
    positions : array_like, shape (M, 3)
        Positions (x, y, z) in ``frame_id``.
    quat_xyzw : array_like, shape (M, 4)
        Orientations (x, y, z, w), written as given.
    linear : array_like, shape (M, 3)
        Linear velocities in ``child_frame_id``, as nav_msgs requires.
    angular : array_like, shape (M, 3)
        Angular velocities in ``child_frame_id``.
    frame_id : str
        Header frame id of every message.
    child_frame_id : str
        Child frame id of every message.

    Returns
    -------
    list of bytes
        M messages, each with its encapsulation header.

    Raises
    ------
    AdapterError
        Arrays of the wrong shape, length or type, stamps outside the int32 seconds range, or
        frame ids that are not str.

    """
    records = _stamped_messages([], stamps_ns, (frame_id, child_frame_id), ODOMETRY.width,
                                ('frame_id', 'child_frame_id'))
    count = len(records)
    values = records['values']
    values[:, :3] = checked_rows(positions, 'positions', count, 3)
    values[:, 3:POSE] = checked_rows(quat_xyzw, 'quat_xyzw', count, 4)
    values[:, LINEAR] = checked_rows(linear, 'linear', count, 3)
    values[:, ANGULAR] = checked_rows(angular, 'angular', count, 3)
    return split_records(records)


def numpy_to_tf_message_batch(stamps_ns: ArrayLike, translations: ArrayLike,
                              quat_xyzw: ArrayLike, frame_id: str = '',
                              child_frame_id: str = '') -> List[bytes]:
    """
    Encode one ``tf2_msgs/msg/TFMessage`` with one transform per row as little-endian CDR.

    Parameters
    ----------
    stamps_ns : array_like of int, shape (M,)
        Header stamps of the transforms in nanoseconds.
    translations : array_like, shape (M, 3)
        Translations (x, y, z) of ``child_frame_id`` in ``frame_id``.
    quat_xyzw : array_like, shape (M, 4)
        Rotations (x, y, z, w), written as given.
    frame_id : str
        Parent frame of every transform.
    child_frame_id : str
        Child frame of every transform.

    Returns
    -------
    list of bytes
        M messages, each with its encapsulation header.

    Raises
    ------
    AdapterError
        Arrays of the wrong shape, length or type, stamps outside the int32 seconds range, or
        frame ids that are not str.

    """
    records = _stamped_messages([('length', 'u4', None)], stamps_ns, (frame_id, child_frame_id),
                                POSE, ('frame_id', 'child_frame_id'))
    count = len(records)
    records['length'] = 1
    records['values'][:, :3] = checked_rows(translations, 'translations', count, 3)
    records['values'][:, 3:] = checked_rows(quat_xyzw, 'quat_xyzw', count, 4)
    return split_records(records)


def _joint_rows(value, name, count, joints, width):
    """Check ``(count, joints, width)`` values; ``(count, width)`` stands for one joint."""
    try:
        array = np.asarray(value, dtype=np.float64)
    except (TypeError, ValueError) as exc:
        raise AdapterError(f'{name} must be numeric, got {exc}') from None
    if array.ndim == 2 and joints == 1:
        array = array[:, None]
    if array.shape != (count, joints, width):
        raise AdapterError(f'{name} must have shape ({count}, {joints}, {width}), or '
                           f'({count}, {width}) for one joint, got {array.shape}')
    return array


def _point_fields(joints):
    return [('transforms_length', 'u4', None), ('transforms', 'f8', POSE * joints),
            ('velocities_length', 'u4', None), ('velocities', 'f8', TWIST * joints),
            ('accelerations_length', 'u4', None), ('accelerations', 'f8', TWIST * joints),
            ('sec', 'i4', None), ('nanosec', 'u4', None)]


def _trajectory_prefix(header, joint_names, count):
    """Return the CDR up to the first point, and the number of joints."""
    header = header_or_default(header)
    if isinstance(joint_names, str):
        raise AdapterError(f'joint_names must be a sequence of str, got the str {joint_names!r}')
    try:
        names = [encoded_text(name, f'joint_names[{index}]')
                 for index, name in enumerate(joint_names)]
    except TypeError:
        raise AdapterError('joint_names must be a sequence of str, got '
                           f'{type(joint_names).__name__}') from None
    writer = Writer()
    writer.header(header)
    writer.scalar('I', len(names))
    for name in names:
        writer.string(name)
    writer.scalar('I', count)
    return writer.getvalue(), len(names)


def multi_dof_joint_trajectory_size(count: int, joint_names: Sequence[str],
                                    header: Optional[Header] = None) -> int:
    """
    Byte size of the CDR ``numpy_to_multi_dof_joint_trajectory`` writes, without encoding.

    Parameters
    ----------
    count : int
        Number of points.
    joint_names : sequence of str
        Names of the joints.
    header : Header, optional
        Message header; only its frame id's length matters.

    Returns
    -------
    int
        Bytes, encapsulation header included.

    Raises
    ------
    AdapterError
        As ``numpy_to_multi_dof_joint_trajectory`` for the joint names and the header.

    """
    prefix, joints = _trajectory_prefix(header, joint_names, count)
    if not count:
        return len(prefix)
    # As ``record_block`` lays them out: the first point, then points of one size.
    fields = _point_fields(joints)
    first = record_dtype(fields, len(prefix) - ENCAPSULATION_SIZE).itemsize
    rest = record_dtype(fields, len(prefix) - ENCAPSULATION_SIZE + first).itemsize
    return len(prefix) + first + (count - 1) * rest


def numpy_to_multi_dof_joint_trajectory(
        times_from_start_ns: ArrayLike, translations: ArrayLike, quat_xyzw: ArrayLike, *,
        linear_velocities: ArrayLike, angular_velocities: ArrayLike,
        linear_accelerations: ArrayLike, angular_accelerations: ArrayLike,
        joint_names: Sequence[str], header: Optional[Header] = None) -> bytes:
    """
    Encode a ``trajectory_msgs/msg/MultiDOFJointTrajectory`` of N points as little-endian CDR.

    Every point holds one transform, velocity and acceleration (a ``geometry_msgs/Twist``) per
    joint. Arrays of shape ``(N, 3)`` or ``(N, 4)`` stand for a single joint.

    Parameters
    ----------
    times_from_start_ns : array_like of int, shape (N,)
        ``time_from_start`` of every point in nanoseconds.
    translations : array_like, shape (N, J, 3)
        Translations of the joints' transforms.
    quat_xyzw : array_like, shape (N, J, 4)
        Rotations (x, y, z, w), written as given.
    linear_velocities, angular_velocities : array_like, shape (N, J, 3)
        The velocities' twists.
    linear_accelerations, angular_accelerations : array_like, shape (N, J, 3)
        The accelerations' twists.
    joint_names : sequence of str, length J
        Names of the joints, e.g. ``['base_link']``.
    header : Header, optional
        Message header; stamp 0 and an empty frame id if omitted.

    Returns
    -------
    bytes
        CDR data with its encapsulation header.

    Raises
    ------
    AdapterError
        Arrays of the wrong shape, length or type, times outside the int32 seconds range,
        joint names that are not str, or a header that is not a Header.

    """
    count = len(np.asarray(times_from_start_ns).reshape(-1))
    prefix, joints = _trajectory_prefix(header, joint_names, count)
    times = checked_stamps(times_from_start_ns, count, name='times_from_start_ns')
    pairs = {
        'transforms': (('translations', translations, 3), ('quat_xyzw', quat_xyzw, 4)),
        'velocities': (('linear_velocities', linear_velocities, 3),
                       ('angular_velocities', angular_velocities, 3)),
        'accelerations': (('linear_accelerations', linear_accelerations, 3),
                          ('angular_accelerations', angular_accelerations, 3)),
    }
    # Every field of a point: per joint, (translation, rotation) or (linear, angular).
    rows = {field: np.concatenate([_joint_rows(value, name, count, joints, width)
                                   for name, value, width in pair], axis=2)
            .reshape(count, joints * sum(width for _, _, width in pair))
            for field, pair in pairs.items()}
    if not count:
        return prefix
    message, groups = record_block(prefix, count, _point_fields(joints))
    sec, nanosec = split_stamps(times)
    for records, selected in groups:
        for name, values in rows.items():
            records[name + '_length'] = joints
            records[name] = values[selected]
        records['sec'] = sec[selected]
        records['nanosec'] = nanosec[selected]
    return message.tobytes()
