"""
Conversions between ROS 2 pose messages and numpy arrays.

``Pose``, ``PoseStamped``, ``PoseArray`` and ``nav_msgs/Path`` in three representations, each
module offering the same function names (``pose_array_to_numpy``, ``numpy_to_pose_array``, ...):

- :mod:`msg_adapters.cdr`: serialized CDR bytes (rosbag2 storage, ``raw=True`` subscriptions);
  needs numpy only.
- :mod:`msg_adapters.rclpy_msgs`: rclpy message objects; needs the ROS message packages.
- :mod:`msg_adapters.rosbags_msgs`: rosbags dataclasses; needs rosbags.

The package itself imports neither ROS nor rosbags. Orientations are always ``quat_xyzw``.
"""

from msg_adapters.errors import AdapterError
from msg_adapters.errors import CdrError
from msg_adapters.header import Header
from msg_adapters.pose_data import PathData
from msg_adapters.pose_data import PoseArrayData
from msg_adapters.pose_data import PoseStampedData

__all__ = ['AdapterError', 'CdrError', 'Header', 'PathData', 'PoseArrayData', 'PoseStampedData']
