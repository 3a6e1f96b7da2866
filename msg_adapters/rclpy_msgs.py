"""
rclpy message objects <-> numpy.

The readers are duck-typed (:mod:`msg_adapters.message_objects`); the builders return rclpy's
generated message classes.
"""

from builtin_interfaces.msg import Time
from geometry_msgs.msg import Point
from geometry_msgs.msg import Pose
from geometry_msgs.msg import PoseArray
from geometry_msgs.msg import PoseStamped
from geometry_msgs.msg import Quaternion
from msg_adapters.message_objects import MessageBuilder
from msg_adapters.message_objects import MessageClasses
from msg_adapters.message_objects import msg_to_header
from msg_adapters.message_objects import path_to_numpy
from msg_adapters.message_objects import pose_array_to_numpy
from msg_adapters.message_objects import pose_stamped_to_numpy
from msg_adapters.message_objects import pose_to_numpy
from nav_msgs.msg import Path
from std_msgs.msg import Header as HeaderMsg

__all__ = [
    'header_to_msg', 'msg_to_header', 'numpy_to_path', 'numpy_to_pose', 'numpy_to_pose_array',
    'numpy_to_pose_stamped', 'path_to_numpy', 'pose_array_to_numpy', 'pose_stamped_to_numpy',
    'pose_to_numpy',
]

_BUILDER = MessageBuilder(MessageClasses(
    Time, HeaderMsg, Point, Quaternion, Pose, PoseStamped, PoseArray, Path))

header_to_msg = _BUILDER.header_to_msg
numpy_to_pose = _BUILDER.numpy_to_pose
numpy_to_pose_stamped = _BUILDER.numpy_to_pose_stamped
numpy_to_pose_array = _BUILDER.numpy_to_pose_array
numpy_to_path = _BUILDER.numpy_to_path
