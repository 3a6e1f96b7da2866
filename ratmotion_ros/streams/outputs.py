"""
The output types of a resampled stream: samples in, CDR messages out, many at a time.

- ``pose_stamped``: one ``geometry_msgs/msg/PoseStamped`` per sample.
- ``odometry``: one ``nav_msgs/msg/Odometry`` per sample; its twist is the motion's exact
  velocity expressed in the child frame, as nav_msgs requires: ``v_body = R^T v`` and
  ``omega_body = R^T omega`` for the world-frame velocities ``v``, ``omega`` and the sample's
  rotation ``R``. Covariances are zero (unknown).
- ``path``: one ``nav_msgs/msg/Path`` per motion, its header stamped with the first sample.
- ``multi_dof``: one ``trajectory_msgs/msg/MultiDOFJointTrajectory`` per motion, one joint
  named after the child frame, with transforms, velocities and accelerations in the header's
  frame (as the node's ``trajectory_timed``) and ``time_from_start`` counted from the first
  sample.
- ``tf``: one ``tf2_msgs/msg/TFMessage`` per sample, the one transform of the pair.
"""

from dataclasses import dataclass
from typing import Callable

from msg_adapters import cdr
from msg_adapters import Header
from msg_adapters import stream_encoders
import numpy as np

from ..core.maths.quaternion import inverse_rotated
from ..core.motion.kinematics import Kinematics


@dataclass(frozen=True, eq=False)
class Samples:
    """
    A motion evaluated at some of its output stamps.

    Attributes
    ----------
    stamps_ns : ndarray of int64, shape (M,)
    positions : ndarray, shape (M, 3)
    quat_xyzw : ndarray, shape (M, 4)
    kinematics : Kinematics or None
        Velocities and accelerations in the world frame, when the output needs them.

    """

    stamps_ns: np.ndarray
    positions: np.ndarray
    quat_xyzw: np.ndarray
    kinematics: object = None


@dataclass(frozen=True)
class Frames:
    """
    The frames of the output: the poses' frame and the moving (child) frame.

    Attributes
    ----------
    frame_id : str
    child_frame_id : str

    """

    frame_id: str
    child_frame_id: str


@dataclass(frozen=True)
class StreamOutput:
    """
    How one output type is written.

    Attributes
    ----------
    msgtype : str
        The ROS message type.
    per_sample : bool
        One message per sample (its receive time the sample's stamp); else one per motion
        (received at its first sample's stamp).
    kinematics : bool
        Whether the messages need the velocities.
    encode : callable
        ``encode(samples, frames)``: a list of bytes (per sample) or bytes (per motion).
    size : callable or None
        ``size(count, frames)``: bytes of the message of ``count`` samples (per motion only).

    """

    msgtype: str
    per_sample: bool
    kinematics: bool
    encode: Callable
    size: Callable = None

    def message_bytes(self, count, frames):
        """
        Return the bytes of one message of ``count`` samples (per sample: of any one).

        Parameters
        ----------
        count : int
            Samples of the message, at least 1; a per-sample message holds one.
        frames : Frames
            The frames the message names.

        Returns
        -------
        int

        """
        if not self.per_sample:
            return self.size(count, frames)
        # Every message of a per-sample type has the size of this one.
        zero = np.zeros((1, 3))
        one = Samples(np.zeros(1, np.int64), zero, np.array([[0.0, 0.0, 0.0, 1.0]]),
                      Kinematics(zero, zero, zero, zero) if self.kinematics else None)
        return len(self.encode(one, frames)[0])


def _pose_stamped(samples, frames):
    return stream_encoders.numpy_to_pose_stamped_batch(samples.stamps_ns, samples.positions,
                                                       samples.quat_xyzw, frames.frame_id)


def body_twist(quat_xyzw, velocity, angular_velocity):
    """
    World-frame velocities expressed in the body (child) frame.

    Parameters
    ----------
    quat_xyzw : ndarray, shape (M, 4)
        Rotations of the body.
    velocity, angular_velocity : ndarray, shape (M, 3)
        Linear and angular velocities in the world frame.

    Returns
    -------
    linear, angular : ndarray, shape (M, 3)
        ``R^T velocity`` and ``R^T angular_velocity``.

    """
    quat_xyzw = quat_xyzw / np.linalg.norm(quat_xyzw, axis=1, keepdims=True)
    return inverse_rotated(quat_xyzw, velocity), inverse_rotated(quat_xyzw, angular_velocity)


def _odometry(samples, frames):
    k = samples.kinematics
    linear, angular = body_twist(samples.quat_xyzw, k.velocity, k.angular_velocity)
    return stream_encoders.numpy_to_odometry_batch(samples.stamps_ns, samples.positions,
                                                   samples.quat_xyzw, linear, angular,
                                                   frames.frame_id, frames.child_frame_id)


def _tf(samples, frames):
    return stream_encoders.numpy_to_tf_message_batch(samples.stamps_ns, samples.positions,
                                                     samples.quat_xyzw, frames.frame_id,
                                                     frames.child_frame_id)


def _path(samples, frames):
    header = Header.from_stamp_ns(int(samples.stamps_ns[0]), frames.frame_id)
    return cdr.numpy_to_path(samples.positions, samples.quat_xyzw, samples.stamps_ns, header)


def _path_size(count, frames):
    return cdr.path_size(count, frames.frame_id)


def _multi_dof(samples, frames):
    k = samples.kinematics
    first = int(samples.stamps_ns[0])
    return stream_encoders.numpy_to_multi_dof_joint_trajectory(
        samples.stamps_ns - first, samples.positions, samples.quat_xyzw,
        linear_velocities=k.velocity, angular_velocities=k.angular_velocity,
        linear_accelerations=k.acceleration, angular_accelerations=k.angular_acceleration,
        joint_names=[frames.child_frame_id], header=Header.from_stamp_ns(first, frames.frame_id))


def _multi_dof_size(count, frames):
    return stream_encoders.multi_dof_joint_trajectory_size(count, [frames.child_frame_id],
                                                           Header(0, 0, frames.frame_id))


OUTPUTS = {
    'pose_stamped': StreamOutput('geometry_msgs/msg/PoseStamped', True, False, _pose_stamped),
    'odometry': StreamOutput('nav_msgs/msg/Odometry', True, True, _odometry),
    'path': StreamOutput('nav_msgs/msg/Path', False, False, _path, _path_size),
    'multi_dof': StreamOutput('trajectory_msgs/msg/MultiDOFJointTrajectory', False, True,
                              _multi_dof, _multi_dof_size),
    'tf': StreamOutput('tf2_msgs/msg/TFMessage', True, False, _tf),
}
