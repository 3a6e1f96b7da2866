"""
The sample bags shipped in ``bags/`` and their expected ``ratmotion_bag`` outputs.

    python -m ratmotion_ros.tools.sample_bags [DEST]    # DEST defaults to the source tree's bags/

writes whichever of these bags do not exist yet (existing ones are kept, never replaced):

- ``sample_keyframes/`` (sqlite3) and ``sample_keyframes_mcap/`` (mcap), the same messages:
  ``/keyframes`` (``geometry_msgs/msg/PoseArray``, reliable and transient-local): the paper's
  example motion (paper, Section 8) at ``h = 1/2``, a pick-and-place waypoint sequence of a
  robot arm's tool, a yaw-only turntable sweep (degenerate: fallback segments), a wrist
  reorientation with large turns, and one single-pose message that the tool must skip;
  ``/keyframes_path`` (``nav_msgs/msg/Path``): the paper's example at uneven times and the
  pick-and-place sequence with waypoint times; ``/annotations`` (``std_msgs/msg/String``), for
  ``--copy-other-topics``.
- stream bags (:data:`STREAMS`) of analytic motions, each message received ``LATENCY_NS``
  after its header stamp: ``sample_pose_stamped/`` (mcap; ``/pose``,
  ``geometry_msgs/msg/PoseStamped`` in ``map``) and ``sample_odometry/`` (mcap, zstd chunks;
  ``/odom``, ``nav_msgs/msg/Odometry`` from ``odom`` to ``base_link``, twist in
  ``base_link``): the stop-and-go circle at 20 Hz for 16 s, standing still for :data:`PAUSE`
  (identical poses, zero twist) and without messages across :data:`GAP`;
  ``sample_pose_with_covariance/`` (mcap, zstd chunks; ``/amcl_pose``,
  ``geometry_msgs/msg/PoseWithCovarianceStamped`` in ``map``): the circle at 10 Hz for 16 s;
  ``sample_transform_stamped/`` (sqlite3; ``/mocap/drone``,
  ``geometry_msgs/msg/TransformStamped`` from ``world`` to ``drone``): a constant-twist screw
  at 100 Hz for 3 s; ``sample_tf/`` (sqlite3; ``tf2_msgs/msg/TFMessage``): ``/tf`` with
  ``map -> odom`` (a slow constant-twist drift) at 10 Hz and ``odom -> base_link`` (the
  circle) at 50 Hz for 6 s, ``/tf_static`` (reliable and transient-local) with
  ``base_link -> camera``.
- ``expected/trajectory/`` and ``expected/trajectory_path/``: ``ratmotion_bag`` outputs for the
  two keyframe topics of ``sample_keyframes`` with the default settings.
"""

from dataclasses import dataclass
from pathlib import Path
import sys
from typing import Callable

from msg_adapters import cdr
from msg_adapters import Header
from msg_adapters import stream_encoders
from msg_adapters.rosbags_msgs import header_to_msg
from msg_adapters.rosbags_msgs import numpy_to_pose
from msg_adapters.rosbags_msgs import TYPESTORE
from msg_adapters.stamps import NS_PER_S
from msg_adapters.stamps import stamps_after
import numpy as np
from rosbags.interfaces import Qos
from rosbags.interfaces import QosDurability
from rosbags.interfaces import QosHistory
from rosbags.interfaces import QosLiveliness
from rosbags.interfaces import QosReliability
from rosbags.interfaces import QosTime
from rosbags.rosbag2 import CompressionFormat
from rosbags.rosbag2 import CompressionMode
from rosbags.rosbag2 import Writer

from ..bag_tool.options import BagOptions
from ..bag_tool.processing import BAG_VERSION
from ..bag_tool.processing import BagToolError
from ..bag_tool.processing import process_bag
from ..bag_tool.processing import STORAGES
from ..cli import print_report
from ..core import paper_example
from ..core.maths.quaternion import quat_product

SOURCE_BAGS = Path(__file__).resolve().parents[2] / 'bags'
INPUTS = {'sample_keyframes': 'sqlite3', 'sample_keyframes_mcap': 'mcap'}
# Expected output directory -> (input topic, output topic).
EXPECTED = {'trajectory': ('/keyframes', '/trajectory'),
            'trajectory_path': ('/keyframes_path', '/trajectory_path')}
# Expected outputs of the stream bags (mcap, compact): directory -> (input bag, the
# ``process_bag`` arguments). Small rates keep each under 100 kB.
STREAM_EXPECTED = {
    'odometry_5hz': ('sample_odometry', {'topic': '/odom', 'output_type': 'odometry',
                                         'rate': 5.0}),
    'pose_stamped_10hz': ('sample_pose_stamped', {'topic': '/pose', 'rate': 10.0}),
    'tf_map_camera_20hz': ('sample_tf', {'topic': '/tf', 'frames': ('map', 'camera'),
                                         'rate': 20.0, 'output_type': 'tf',
                                         'output_topic': '/tf'}),
    'path_amcl_10hz': ('sample_pose_with_covariance', {'topic': '/amcl_pose',
                                                       'output_type': 'path', 'rate': 10.0}),
    'multi_dof_drone_50hz': ('sample_transform_stamped', {'topic': '/mocap/drone',
                                                          'output_type': 'multi_dof',
                                                          'rate': 50.0}),
}
# 2023-11-14T22:13:20Z: stamps of a plausible recording, with sec far from zero.
BASE_NS = 1_700_000_000 * NS_PER_S

_LATCHED = Qos(QosHistory.KEEP_LAST, 1, QosReliability.RELIABLE, QosDurability.TRANSIENT_LOCAL,
               QosTime(0, 0), QosTime(0, 0), QosLiveliness.AUTOMATIC, QosTime(0, 0), False)


def _quat(axis, degrees):
    """Return the unit quaternion (x, y, z, w) of a turn about ``axis``."""
    axis = np.asarray(axis, dtype=float) / np.linalg.norm(axis)
    half = np.radians(degrees) / 2.0
    return np.append(axis * np.sin(half), np.cos(half))


def _tool_down(yaw, tilt_axis=(1.0, 0.0, 0.0), tilt=0.0):
    """Tool pointing down (half turn about x), then a yaw about z and a tilt."""
    return quat_product(quat_product(_quat((0, 0, 1), yaw), _quat((1, 0, 0), 180.0)),
                        _quat(tilt_axis, tilt))


def pick_and_place():
    """
    Waypoints of a tool picking a part at one spot and placing it at another (metres).

    Returns
    -------
    positions : ndarray, shape (9, 3)
    quat_xyzw : ndarray, shape (9, 4)
    seconds : ndarray, shape (9,)
        Times of the waypoints: slow near the part, fast in transfer.

    """
    waypoints = [
        ((0.30, 0.00, 0.50), _tool_down(0.0)),
        ((0.45, -0.20, 0.30), _tool_down(30.0)),
        ((0.45, -0.20, 0.12), _tool_down(30.0)),
        ((0.45, -0.20, 0.30), _tool_down(30.0, (0, 1, 0), 10.0)),
        ((0.25, 0.20, 0.42), _tool_down(-30.0, (0, 1, 0), 20.0)),
        ((0.00, 0.45, 0.30), _tool_down(-90.0)),
        ((0.00, 0.45, 0.10), _tool_down(-90.0)),
        ((0.00, 0.45, 0.30), _tool_down(-90.0, (1, 0, 0), -10.0)),
        ((0.30, 0.00, 0.50), _tool_down(0.0)),
    ]
    seconds = np.array([0.0, 2.0, 3.5, 4.5, 6.0, 7.5, 9.0, 10.0, 12.0])
    return (np.array([p for p, _ in waypoints]), np.array([q for _, q in waypoints]), seconds)


def turntable():
    """Six poses of a part on a turntable: rotation about z only (a degenerate motion)."""
    angles = np.radians([0.0, 40.0, 85.0, 120.0, 170.0, 200.0])
    positions = np.stack([0.5 * np.cos(angles), 0.5 * np.sin(angles), np.full(6, 0.2)], axis=1)
    quat_xyzw = np.array([_quat((0, 0, 1), np.degrees(a)) for a in angles])
    return positions, quat_xyzw


def wrist_turns():
    """Seven poses with large turns about changing axes, at a slowly moving wrist centre."""
    axes = [(1, 0, 0), (0, 1, 0), (0, 0, 1), (1, 1, 0), (0, 1, 1), (1, 0, 1), (1, 1, 1)]
    quat = [_quat((0, 0, 1), 0.0)]
    for axis, degrees in zip(axes, (70.0, -80.0, 95.0, 60.0, -75.0, 85.0)):
        quat.append(quat_product(quat[-1], _quat(axis, degrees)))
    positions = np.stack([np.linspace(0.4, 0.5, 7), np.linspace(-0.1, 0.1, 7),
                          0.35 + 0.03 * np.sin(np.arange(7))], axis=1)
    return positions, np.array(quat)


def paper_keyframes(h=0.5):
    """Return unit keyframe poses of the paper's example at ``t = 0, h, ..., 8``."""
    return paper_example.pose(np.arange(0.0, paper_example.T_END + h / 2.0, h))


def _pose_array_messages():
    single = paper_keyframes()
    yield cdr.numpy_to_pose_array(*paper_keyframes(), Header(1_700_000_000, 0, 'world'))
    yield cdr.numpy_to_pose_array(*pick_and_place()[:2], Header(1_700_000_001, 0, 'base_link'))
    yield cdr.numpy_to_pose_array(*turntable(), Header(1_700_000_002, 0, 'turntable'))
    yield cdr.numpy_to_pose_array(*wrist_turns(), Header(1_700_000_003, 0, 'base_link'))
    yield cdr.numpy_to_pose_array(single[0][:1], single[1][:1],
                                  Header(1_700_000_004, 0, 'world'))


def _path_messages():
    # Uneven knots: dense at the start, where the paper's example turns fastest.
    times = paper_example.T_END * (np.arange(17) / 16.0) ** 1.5
    positions, quat_xyzw = paper_example.pose(times)
    stamps = stamps_after(BASE_NS, times)
    yield cdr.numpy_to_path(positions, quat_xyzw, stamps, Header.from_stamp_ns(BASE_NS, 'world'))
    positions, quat_xyzw, seconds = pick_and_place()
    start = BASE_NS + 20 * NS_PER_S
    stamps = stamps_after(start, seconds)
    yield cdr.numpy_to_path(positions, quat_xyzw, stamps,
                            Header.from_stamp_ns(start, 'base_link'))


def _string(text):
    return bytes(TYPESTORE.serialize_cdr(TYPESTORE.types['std_msgs/msg/String'](data=text),
                                         'std_msgs/msg/String'))


def write_input_bag(path, storage):
    """
    Write the sample keyframe bag.

    Parameters
    ----------
    path : str or os.PathLike
        Bag directory to create; it must not exist.
    storage : str
        ``'sqlite3'`` or ``'mcap'``.

    """
    writer = Writer(path, version=BAG_VERSION, storage_plugin=STORAGES[storage])
    writer.open()
    keyframes = writer.add_connection('/keyframes', 'geometry_msgs/msg/PoseArray',
                                      typestore=TYPESTORE, offered_qos_profiles=[_LATCHED])
    path_topic = writer.add_connection('/keyframes_path', 'nav_msgs/msg/Path',
                                       typestore=TYPESTORE)
    notes = writer.add_connection('/annotations', 'std_msgs/msg/String', typestore=TYPESTORE)
    for index, data in enumerate(_pose_array_messages()):
        writer.write(keyframes, BASE_NS + index * NS_PER_S + 500_000, data)
    for index, data in enumerate(_path_messages()):
        writer.write(path_topic, BASE_NS + (10 + index) * NS_PER_S, data)
    for index, text in enumerate(('paper example', 'pick and place', 'turntable', 'wrist')):
        writer.write(notes, BASE_NS + index * NS_PER_S, _string(text))
    writer.close()


# Stream bags ---------------------------------------------------------------------------------

# Every stream bag starts here; its receive times are the header stamps plus this latency.
STREAM_START_NS = BASE_NS
LATENCY_NS = 2_000_000
CIRCLE_RADIUS = 2.0
# rad/s: 1 m/s along the circle of radius 2 m.
CIRCLE_RATE = 0.5
# The stop of the stop-and-go streams: (start, duration) in seconds after the first stamp.
PAUSE = (5.0, 1.0)
# The recorder's dropout in the stop-and-go streams: the last stamp before it and the first
# after, seconds after the first stamp (0.8 s > the bag tool's default --max-gap of 0.5 s).
GAP = (10.0, 10.8)
# Constant body twists (linear m/s, angular rad/s) of the screw motions.
DRONE_TWIST = ((0.5, 0.0, 0.2), (0.1, 0.05, 0.8))
DRIFT_TWIST = ((0.02, -0.01, 0.0), (0.0, 0.0, 0.01))
DRONE_START = (1.0, -0.5, 1.2)
DRIFT_START = (0.5, -0.3, 0.0)
# base_link -> camera: 0.25 m ahead, 0.4 m up, looking 15 degrees down.
CAMERA_TRANSLATION = (0.25, 0.0, 0.4)
CAMERA_QUAT_XYZW = tuple(_quat((0.0, 1.0, 0.0), 15.0).tolist())
# AMCL-like pose covariance (x, y, z, roll, pitch, yaw), row-major 6x6.
_AMCL_COVARIANCE = np.zeros((6, 6))
_AMCL_COVARIANCE[:2, :2] = [[0.0025, 0.0004], [0.0004, 0.0025]]
_AMCL_COVARIANCE[5, 5] = 0.0009


@dataclass(frozen=True, eq=False)
class BodyMotion:
    """
    Poses of a body and its twist in its own frame (as ``nav_msgs/Odometry`` carries it).

    Attributes
    ----------
    positions : ndarray, shape (n, 3)
    quat_xyzw : ndarray, shape (n, 4)
    linear : ndarray, shape (n, 3)
        Velocity of the body origin, in the body frame.
    angular : ndarray, shape (n, 3)
        Angular velocity, in the body frame.

    """

    positions: np.ndarray
    quat_xyzw: np.ndarray
    linear: np.ndarray
    angular: np.ndarray


def stop_and_go(seconds, pause=PAUSE):
    """
    Return the time of a motion that stops for ``pause = (start, duration)``.

    Parameters
    ----------
    seconds : ndarray, shape (n,)
        Clock time after the first stamp.
    pause : tuple of float
        Start and duration of the stop, seconds.

    Returns
    -------
    motion_seconds : ndarray, shape (n,)
        The motion's own time: frozen during the stop (its closed interval).
    moving : ndarray of bool, shape (n,)
        False during the stop, where the twist is zero.

    """
    start, duration = pause
    moving = (seconds < start) | (seconds > start + duration)
    motion_seconds = np.where(seconds > start + duration, seconds - duration,
                              np.minimum(seconds, start))
    return motion_seconds, moving


def circle(seconds, moving=None):
    """
    Drive counter-clockwise on a circle at constant speed, heading along it.

    Parameters
    ----------
    seconds : ndarray, shape (n,)
        The motion's time (see :func:`stop_and_go`).
    moving : ndarray of bool, shape (n,), optional
        Where the robot moves; elsewhere the twist is zero. Everywhere if omitted.

    Returns
    -------
    BodyMotion
        In the plane z = 0, radius ``CIRCLE_RADIUS``, ``CIRCLE_RATE`` rad/s; the twist is
        ``(R w, 0, 0)`` and ``(0, 0, w)``.

    """
    # Equal times give bitwise equal poses: each distinct time is evaluated once.
    distinct, index = np.unique(np.asarray(seconds, dtype=float), return_inverse=True)
    angle = CIRCLE_RATE * distinct
    half_yaw = (angle + np.pi / 2.0) / 2.0
    zeros = np.zeros_like(angle)
    positions = np.stack([CIRCLE_RADIUS * np.cos(angle), CIRCLE_RADIUS * np.sin(angle), zeros],
                         axis=1)[index.reshape(-1)]
    quat_xyzw = np.stack([zeros, zeros, np.sin(half_yaw), np.cos(half_yaw)],
                         axis=1)[index.reshape(-1)]
    speed = np.ones(len(positions)) if moving is None else np.asarray(moving, dtype=float)
    linear = CIRCLE_RADIUS * CIRCLE_RATE * speed[:, None] * np.array([1.0, 0.0, 0.0])
    angular = CIRCLE_RATE * speed[:, None] * np.array([0.0, 0.0, 1.0])
    return BodyMotion(positions, quat_xyzw, linear, angular)


def _skew(vector):
    x, y, z = vector
    return np.array([[0.0, -z, y], [z, 0.0, -x], [-y, x, 0.0]])


def screw(seconds, twist, start):
    """
    Move with a constant twist in the body frame from ``start``, unrotated at time 0.

    The pose is ``exp(t xi)``: rotation ``exp(t [w])`` and position
    ``start + V(t) v`` with ``V(t) = t I + (1 - cos a) / |w|^2 [w] + (t |w| - sin a) / |w|^3
    [w]^2``, ``a = t |w|``.

    Parameters
    ----------
    seconds : ndarray, shape (n,)
        Time after the start.
    twist : tuple
        ``(v, w)``: linear and angular velocity in the body frame, ``w`` nonzero.
    start : tuple of float
        Position at time 0.

    Returns
    -------
    BodyMotion
        A helix about the axis of ``w``; the twist is the same at every stamp.

    """
    seconds = np.asarray(seconds, dtype=float)
    linear, angular = (np.asarray(part, dtype=float) for part in twist)
    rate = np.linalg.norm(angular)
    angle = rate * seconds
    skew = _skew(angular)
    v_matrices = (seconds[:, None, None] * np.eye(3)
                  + ((1.0 - np.cos(angle)) / rate ** 2)[:, None, None] * skew
                  + ((angle - np.sin(angle)) / rate ** 3)[:, None, None] * (skew @ skew))
    positions = np.asarray(start, dtype=float) + v_matrices @ linear
    quat_xyzw = np.concatenate([np.sin(angle / 2.0)[:, None] * angular / rate,
                                np.cos(angle / 2.0)[:, None]], axis=1)
    count = len(seconds)
    return BodyMotion(positions, quat_xyzw, np.tile(linear, (count, 1)),
                      np.tile(angular, (count, 1)))


def stream_offsets_ns(rate_hz, duration, gap=None):
    """
    Return the stamps at ``rate_hz`` for ``duration`` seconds, without those inside ``gap``.

    Returns
    -------
    ndarray of int64, shape (n,)
        Nanoseconds after ``STREAM_START_NS``.

    """
    period = NS_PER_S // rate_hz
    offsets = np.arange(0, round(duration * NS_PER_S) + 1, period, dtype=np.int64)
    if gap is not None:
        first, last = (round(value * NS_PER_S) for value in gap)
        offsets = offsets[(offsets <= first) | (offsets >= last)]
    return offsets


def stop_and_go_circle(offsets_ns):
    """Return the circle of the stop-and-go streams at ``offsets_ns`` after the first stamp."""
    return circle(*stop_and_go(offsets_ns / NS_PER_S))


@dataclass(frozen=True, eq=False)
class StreamTopic:
    """
    One topic of a stream bag.

    Attributes
    ----------
    topic : str
    msgtype : str
    qos : tuple of rosbags.interfaces.Qos
        Offered QoS profiles; none for the recorder's defaults.
    stamps_ns : ndarray of int64, shape (M,)
        Header stamps of the messages.
    messages : list of bytes
        M serialized messages.

    """

    topic: str
    msgtype: str
    qos: tuple
    stamps_ns: np.ndarray
    messages: list


def _serialize(typename, **fields):
    return bytes(TYPESTORE.serialize_cdr(TYPESTORE.types[typename](**fields), typename))


def _pose_with_covariance_messages(stamps_ns, motion, frame_id):
    typename = 'geometry_msgs/msg/PoseWithCovarianceStamped'
    covariance_type = TYPESTORE.types['geometry_msgs/msg/PoseWithCovariance']
    covariance = _AMCL_COVARIANCE.ravel()
    return [_serialize(typename, header=header_to_msg(Header.from_stamp_ns(int(stamp), frame_id)),
                       pose=covariance_type(pose=numpy_to_pose(position, quat),
                                            covariance=covariance))
            for stamp, position, quat in zip(stamps_ns, motion.positions, motion.quat_xyzw)]


def _transform_stamped_messages(stamps_ns, motion, frame_id, child_frame_id):
    types = TYPESTORE.types
    messages = []
    for stamp, position, quat in zip(stamps_ns, motion.positions, motion.quat_xyzw):
        transform = types['geometry_msgs/msg/Transform'](
            translation=types['geometry_msgs/msg/Vector3'](*map(float, position)),
            rotation=types['geometry_msgs/msg/Quaternion'](*map(float, quat)))
        messages.append(_serialize(
            'geometry_msgs/msg/TransformStamped',
            header=header_to_msg(Header.from_stamp_ns(int(stamp), frame_id)),
            child_frame_id=child_frame_id, transform=transform))
    return messages


def _pose_stamped_topics():
    offsets = stream_offsets_ns(20, 16.0, GAP)
    motion = stop_and_go_circle(offsets)
    stamps = STREAM_START_NS + offsets
    return [StreamTopic('/pose', 'geometry_msgs/msg/PoseStamped', (), stamps,
                        stream_encoders.numpy_to_pose_stamped_batch(stamps, motion.positions,
                                                                    motion.quat_xyzw, 'map'))]


def _pose_with_covariance_topics():
    offsets = stream_offsets_ns(10, 16.0)
    stamps = STREAM_START_NS + offsets
    return [StreamTopic('/amcl_pose', 'geometry_msgs/msg/PoseWithCovarianceStamped', (), stamps,
                        _pose_with_covariance_messages(stamps, circle(offsets / NS_PER_S),
                                                       'map'))]


def _odometry_topics():
    offsets = stream_offsets_ns(20, 16.0, GAP)
    motion = stop_and_go_circle(offsets)
    stamps = STREAM_START_NS + offsets
    return [StreamTopic('/odom', 'nav_msgs/msg/Odometry', (), stamps,
                        stream_encoders.numpy_to_odometry_batch(
                            stamps, motion.positions, motion.quat_xyzw, motion.linear,
                            motion.angular, 'odom', 'base_link'))]


def _transform_stamped_topics():
    offsets = stream_offsets_ns(100, 3.0)
    stamps = STREAM_START_NS + offsets
    motion = screw(offsets / NS_PER_S, DRONE_TWIST, DRONE_START)
    return [StreamTopic('/mocap/drone', 'geometry_msgs/msg/TransformStamped', (), stamps,
                        _transform_stamped_messages(stamps, motion, 'world', 'drone'))]


def _tf_topics():
    map_offsets, odom_offsets = stream_offsets_ns(10, 6.0), stream_offsets_ns(50, 6.0)
    drift = screw(map_offsets / NS_PER_S, DRIFT_TWIST, DRIFT_START)
    driving = circle(odom_offsets / NS_PER_S)
    map_stamps, odom_stamps = STREAM_START_NS + map_offsets, STREAM_START_NS + odom_offsets
    tf_messages = (stream_encoders.numpy_to_tf_message_batch(map_stamps, drift.positions,
                                                             drift.quat_xyzw, 'map', 'odom')
                   + stream_encoders.numpy_to_tf_message_batch(odom_stamps, driving.positions,
                                                               driving.quat_xyzw, 'odom',
                                                               'base_link'))
    static = stream_encoders.numpy_to_tf_message_batch([STREAM_START_NS], [CAMERA_TRANSLATION],
                                                       [CAMERA_QUAT_XYZW], 'base_link', 'camera')
    return [StreamTopic('/tf', 'tf2_msgs/msg/TFMessage', (),
                        np.concatenate([map_stamps, odom_stamps]), tf_messages),
            StreamTopic('/tf_static', 'tf2_msgs/msg/TFMessage', (_LATCHED,),
                        np.array([STREAM_START_NS]), static)]


@dataclass(frozen=True)
class StreamBag:
    """
    How a stream bag is written.

    Attributes
    ----------
    storage : str
        ``'sqlite3'`` or ``'mcap'``.
    zstd : bool
        mcap chunks compressed with zstd: Odometry and PoseWithCovarianceStamped carry
        36-value covariances, and their bags stay small so.
    topics : callable
        Returns the bag's list of StreamTopic.

    """

    storage: str
    zstd: bool
    topics: Callable


STREAMS = {
    'sample_pose_stamped': StreamBag('mcap', False, _pose_stamped_topics),
    'sample_pose_with_covariance': StreamBag('mcap', True, _pose_with_covariance_topics),
    'sample_odometry': StreamBag('mcap', True, _odometry_topics),
    'sample_transform_stamped': StreamBag('sqlite3', False, _transform_stamped_topics),
    'sample_tf': StreamBag('sqlite3', False, _tf_topics),
}


def write_stream_bag(path, name):
    """
    Write the stream bag ``name`` of :data:`STREAMS`.

    Every message is received ``LATENCY_NS`` after its header stamp; the messages of all
    topics are written in receive order.

    Parameters
    ----------
    path : str or os.PathLike
        Bag directory to create; it must not exist.
    name : str
        A key of :data:`STREAMS`.

    """
    bag = STREAMS[name]
    writer = Writer(path, version=BAG_VERSION, storage_plugin=STORAGES[bag.storage])
    if bag.zstd:
        writer.set_compression(CompressionMode.STORAGE, CompressionFormat.ZSTD)
    writer.open()
    rows = []
    for index, topic in enumerate(bag.topics()):
        connection = writer.add_connection(topic.topic, topic.msgtype, typestore=TYPESTORE,
                                           offered_qos_profiles=topic.qos)
        rows += [(int(stamp) + LATENCY_NS, index, order, connection, data)
                 for order, (stamp, data) in enumerate(zip(topic.stamps_ns, topic.messages))]
    for timestamp, _, _, connection, data in sorted(rows, key=lambda row: row[:3]):
        writer.write(connection, timestamp, data)
    writer.close()


def write_sample_bags(dest):
    """
    Write whichever of the input bags and expected outputs under ``dest`` do not exist yet.

    Existing bags are kept, never replaced: after a change to the core, delete
    ``expected/`` and run again to regenerate only the expected outputs.

    Parameters
    ----------
    dest : str or os.PathLike
        Directory to write into; it is created if missing.

    Returns
    -------
    written, kept : list of pathlib.Path
        The bags written and the existing ones left alone.

    """
    dest = Path(dest)
    (dest / 'expected').mkdir(parents=True, exist_ok=True)
    written, kept = [], []
    for name, storage in INPUTS.items():
        if (dest / name).exists():
            kept.append(dest / name)
        else:
            write_input_bag(dest / name, storage)
            written.append(dest / name)
    for name in STREAMS:
        if (dest / name).exists():
            kept.append(dest / name)
        else:
            write_stream_bag(dest / name, name)
            written.append(dest / name)
    for name, (topic, output_topic) in EXPECTED.items():
        target = dest / 'expected' / name
        if target.exists():
            kept.append(target)
        else:
            process_bag(dest / 'sample_keyframes', target,
                        BagOptions.of(topic=topic, output_topic=output_topic))
            written.append(target)
    for name, (source, arguments) in STREAM_EXPECTED.items():
        target = dest / 'expected' / name
        if target.exists():
            kept.append(target)
        else:
            process_bag(dest / source, target, BagOptions.of(storage='mcap', **arguments))
            written.append(target)
    return written, kept


def main(argv=None):
    """
    Write the sample bags into ``argv[0]`` or the source tree's ``bags/``.

    Parameters
    ----------
    argv : list of str, optional
        At most one argument, the destination; ``sys.argv[1:]`` if omitted.

    Returns
    -------
    int
        0 on success, 1 with ``ERROR: ...`` on stderr otherwise.

    """
    argv = sys.argv[1:] if argv is None else argv
    if len(argv) > 1:
        print('ERROR: usage: python -m ratmotion_ros.tools.sample_bags [DEST]', file=sys.stderr)
        return 1
    try:
        written, kept = write_sample_bags(Path(argv[0]) if argv else SOURCE_BAGS)
    except (BagToolError, OSError) as error:
        print(f'ERROR: {error}', file=sys.stderr)
        return 1
    lines = [f'wrote {path}' for path in written] + [f'kept existing {path}' for path in kept]
    print_report('\n'.join(lines))
    return 0


if __name__ == '__main__':
    sys.exit(main())
