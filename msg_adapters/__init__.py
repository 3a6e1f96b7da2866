"""
Conversions between ROS 2 pose messages and numpy arrays.

``Pose``, ``PoseStamped``, ``PoseArray`` and ``nav_msgs/Path`` in three representations, each
module offering the same function names (``pose_array_to_numpy``, ``numpy_to_pose_array``, ...):

- :mod:`msg_adapters.cdr`: serialized CDR bytes (rosbag2 storage, ``raw=True`` subscriptions);
  needs numpy only.
- :mod:`msg_adapters.rclpy_msgs`: rclpy message objects; needs the ROS message packages.
- :mod:`msg_adapters.rosbags_msgs`: rosbags dataclasses; needs rosbags.

Pose streams and timed trajectories, in CDR (:mod:`msg_adapters.stream_decoders`,
:mod:`msg_adapters.stream_encoders`), with the value
types of :mod:`msg_adapters.stream_data`:

- single messages: ``pose_with_covariance_stamped_to_numpy``, ``odometry_to_numpy``,
  ``transform_stamped_to_numpy``, ``tf_message_to_numpy``;
- many messages of one type at once, into stacked arrays (:class:`PoseStream`,
  :class:`OdometryStream`, :class:`TransformStream`): ``pose_stamped_batch_to_numpy``,
  ``pose_with_covariance_stamped_batch_to_numpy``, ``odometry_batch_to_numpy``,
  ``transform_stamped_batch_to_numpy``, ``tf_message_batch_to_numpy``, optionally skipping
  malformed messages (listed as :class:`MalformedMessage`);
- many messages from arrays at once: ``numpy_to_pose_stamped_batch``,
  ``numpy_to_odometry_batch``, ``numpy_to_tf_message_batch``; and one
  ``trajectory_msgs/msg/MultiDOFJointTrajectory`` of many points:
  ``numpy_to_multi_dof_joint_trajectory``.

Every CDR decoder checks each declared length against the bytes that remain before it
allocates, and raises :class:`CdrError` for malformed data. The package itself imports neither
ROS nor rosbags. Orientations are always ``quat_xyzw``.
"""

from msg_adapters.errors import AdapterError
from msg_adapters.errors import CdrError
from msg_adapters.header import Header
from msg_adapters.pose_data import PathData
from msg_adapters.pose_data import PoseArrayData
from msg_adapters.pose_data import PoseStampedData
from msg_adapters.stream_data import MalformedMessage
from msg_adapters.stream_data import OdometryData
from msg_adapters.stream_data import OdometryStream
from msg_adapters.stream_data import PoseStream
from msg_adapters.stream_data import TransformStampedData
from msg_adapters.stream_data import TransformStream

__all__ = [
    'AdapterError', 'CdrError', 'Header', 'MalformedMessage', 'OdometryData', 'OdometryStream',
    'PathData', 'PoseArrayData', 'PoseStampedData', 'PoseStream', 'TransformStampedData',
    'TransformStream',
]
