# Copyright 2026 ratmotion_ros developers
#
# Licensed under the Apache License, Version 2.0 (the "License").

"""Stream bags for the bag tool's tests: analytic motions as messages, the tool run on them."""

import bag_tool_bags as bags
from message_types import ODOMETRY
from message_types import POSE_STAMPED
from message_types import POSE_WITH_COVARIANCE
from message_types import TF_MESSAGE
from message_types import TRANSFORM_STAMPED
from msg_adapters import stream_encoders
from msg_adapters.rosbags_msgs import TYPESTORE
from msg_adapters.stamps import NS_PER_S
import numpy as np
from ratmotion_ros.bag_tool import cli as bag_tool
from scipy.linalg import expm
from scipy.spatial.transform import Rotation

TYPES = TYPESTORE.types
# Epoch stamps of 2023: float64 seconds would keep only a quarter of a microsecond of them.
T0 = 1_700_000_000 * NS_PER_S + 123_456_789
STEP = 50_000_000
# A constant body twist (a screw): angular and linear velocity in the body frame.
OMEGA = np.array([0.1, 0.2, 0.5])
VELOCITY = np.array([1.0, 0.2, 0.3])
# The motions' derivatives at the ends are one-sided estimates: compare inside.
MARGIN_NS = 5 * STEP


def hat(w):
    return np.array([[0.0, -w[2], w[1]], [w[2], 0.0, -w[0]], [-w[1], w[0], 0.0]])


def screw(seconds):
    """Poses ``exp(t xi)`` of the constant body twist (OMEGA, VELOCITY)."""
    xi = np.zeros((4, 4))
    xi[:3, :3], xi[:3, 3] = hat(OMEGA), VELOCITY
    g = np.array([expm(xi * t) for t in seconds])
    return g[:, :3, 3], Rotation.from_matrix(g[:, :3, :3]).as_quat()


def circle(seconds, radius=2.0, speed=1.5):
    """Return poses and velocities of a circle at constant speed, the orientation fixed."""
    angle = speed / radius * seconds
    positions = radius * np.stack([np.cos(angle), np.sin(angle), np.zeros_like(angle)], 1)
    velocity = speed * np.stack([-np.sin(angle), np.cos(angle), np.zeros_like(angle)], 1)
    quat = np.tile(Rotation.from_euler('x', 30, degrees=True).as_quat(), (len(seconds), 1))
    return positions, quat, velocity


def seconds_of(stamps_ns):
    return (np.asarray(stamps_ns) - T0) / NS_PER_S


def stamp_grid(count, start=T0, step=STEP):
    return start + step * np.arange(count, dtype=np.int64)


def rate_grid(first_ns, last_ns, rate_hz):
    """Return the stamps of ``--rate`` within ``[first_ns, last_ns]``: multiples of the period."""
    period = round(NS_PER_S / rate_hz)
    return np.arange(-(-int(first_ns) // period), int(last_ns) // period + 1,
                     dtype=np.int64) * period


def ros_time(stamp):
    sec, nanosec = divmod(int(stamp), NS_PER_S)
    return TYPES['builtin_interfaces/msg/Time'](sec=sec, nanosec=nanosec)


def header_msg(stamp, frame_id):
    return TYPES['std_msgs/msg/Header'](stamp=ros_time(stamp), frame_id=frame_id)


def pose_msg(p, q):
    return TYPES['geometry_msgs/msg/Pose'](
        position=TYPES['geometry_msgs/msg/Point'](*map(float, p)),
        orientation=TYPES['geometry_msgs/msg/Quaternion'](*map(float, q)))


def transform_msg(stamp, frame_id, child, p, q):
    return TYPES[TRANSFORM_STAMPED](
        header=header_msg(stamp, frame_id), child_frame_id=child,
        transform=TYPES['geometry_msgs/msg/Transform'](
            translation=TYPES['geometry_msgs/msg/Vector3'](*map(float, p)),
            rotation=TYPES['geometry_msgs/msg/Quaternion'](*map(float, q))))


def serialize(message, msgtype):
    return bytes(TYPESTORE.serialize_cdr(message, msgtype))


def stream_messages(msgtype, stamps, positions, quat_xyzw, frame_id='odom', child='base'):
    """CDR of one message of ``msgtype`` per pose."""
    count = len(stamps)
    if msgtype == POSE_STAMPED:
        return stream_encoders.numpy_to_pose_stamped_batch(stamps, positions, quat_xyzw, frame_id)
    if msgtype == ODOMETRY:
        return stream_encoders.numpy_to_odometry_batch(stamps, positions, quat_xyzw,
                                                       np.zeros((count, 3)), np.zeros((count, 3)),
                                                       frame_id, child)
    if msgtype == TF_MESSAGE:
        return stream_encoders.numpy_to_tf_message_batch(stamps, positions, quat_xyzw, frame_id,
                                                         child)
    if msgtype == TRANSFORM_STAMPED:
        return [serialize(transform_msg(s, frame_id, child, p, q), TRANSFORM_STAMPED)
                for s, p, q in zip(stamps, positions, quat_xyzw)]
    with_covariance = TYPES['geometry_msgs/msg/PoseWithCovariance']
    messages = [TYPES[POSE_WITH_COVARIANCE](header=header_msg(s, frame_id),
                                            pose=with_covariance(pose=pose_msg(p, q),
                                                                 covariance=np.zeros(36)))
                for s, p, q in zip(stamps, positions, quat_xyzw)]
    return [serialize(message, POSE_WITH_COVARIANCE) for message in messages]


def stream_bag(path, msgtype, stamps, positions, quat_xyzw, topic='/stream', receive=None,
               extra=(), storage='sqlite3', **frames):
    """Write a bag of one stream topic, received at ``receive`` (default: the stamps)."""
    messages = stream_messages(msgtype, stamps, positions, quat_xyzw, **frames)
    receive = np.asarray(stamps if receive is None else receive).tolist()
    return bags.write_bag(path, [(topic, msgtype, list(zip(receive, messages)), []), *extra],
                          storage)


def run_tool(capsys, *argv):
    status = bag_tool.main([str(arg) for arg in argv])
    out, err = capsys.readouterr()
    return status, out, err


def written(path, topic='/trajectory'):
    connection, messages = bags.read_bag(path)[topic]
    return connection, [t for t, _ in messages], [data for _, data in messages]
