"""
rosbags message dataclasses (typestore ``Stores.ROS2_JAZZY``) <-> numpy.

The readers are duck-typed (:mod:`msg_adapters.message_objects`); the builders return the
dataclasses of :data:`TYPESTORE`, which ``TYPESTORE.serialize_cdr`` accepts.
"""

from msg_adapters.message_objects import MessageBuilder
from msg_adapters.message_objects import MessageClasses
from msg_adapters.message_objects import msg_to_header
from msg_adapters.message_objects import path_to_numpy
from msg_adapters.message_objects import pose_array_to_numpy
from msg_adapters.message_objects import pose_stamped_to_numpy
from msg_adapters.message_objects import pose_to_numpy
from rosbags.typesys import get_typestore
from rosbags.typesys import Stores

__all__ = [
    'TYPESTORE', 'header_to_msg', 'msg_to_header', 'numpy_to_path', 'numpy_to_pose',
    'numpy_to_pose_array', 'numpy_to_pose_stamped', 'path_to_numpy', 'pose_array_to_numpy',
    'pose_stamped_to_numpy', 'pose_to_numpy',
]

TYPESTORE = get_typestore(Stores.ROS2_JAZZY)

_BUILDER = MessageBuilder(MessageClasses(*(TYPESTORE.types[name] for name in (
    'builtin_interfaces/msg/Time', 'std_msgs/msg/Header', 'geometry_msgs/msg/Point',
    'geometry_msgs/msg/Quaternion', 'geometry_msgs/msg/Pose', 'geometry_msgs/msg/PoseStamped',
    'geometry_msgs/msg/PoseArray', 'nav_msgs/msg/Path'))))

header_to_msg = _BUILDER.header_to_msg
numpy_to_pose = _BUILDER.numpy_to_pose
numpy_to_pose_stamped = _BUILDER.numpy_to_pose_stamped
numpy_to_pose_array = _BUILDER.numpy_to_pose_array
numpy_to_path = _BUILDER.numpy_to_path
