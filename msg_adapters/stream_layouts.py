"""
Byte layouts of the stamped stream types, shared by their decoders and encoders.

A flat type is a header, more strings and a block of float64: ``PoseStamped``,
``PoseWithCovarianceStamped``, ``Odometry`` (pose, pose covariance, twist, twist covariance)
and ``TransformStamped``; a ``TFMessage`` is a sequence of ``TransformStamped`` records.
"""

from dataclasses import dataclass
from typing import Tuple

from msg_adapters.cdr_io import StampedItem


@dataclass(frozen=True)
class FlatLayout:
    """A message type that is a header, more strings and a block of float64."""

    typename: str
    strings: Tuple[str, ...]
    width: int
    values: str
    # Indices of the float64 values kept, e.g. not the covariances.
    kept: Tuple[int, ...]


POSE = 7
TWIST = 6
COVARIANCE = 36
POSE_STAMPED = FlatLayout('geometry_msgs/msg/PoseStamped', ('header.frame_id',), POSE, 'pose',
                          tuple(range(POSE)))
POSE_WITH_COVARIANCE = FlatLayout('geometry_msgs/msg/PoseWithCovarianceStamped',
                                  ('header.frame_id',), POSE + COVARIANCE, 'pose',
                                  tuple(range(POSE)))
# Pose, pose covariance, twist (linear, angular), twist covariance; pose and twist are kept.
TWIST_START = POSE + COVARIANCE
ODOMETRY = FlatLayout('nav_msgs/msg/Odometry', ('header.frame_id', 'child_frame_id'),
                      2 * COVARIANCE + POSE + TWIST, 'pose and twist',
                      tuple(range(POSE)) + tuple(range(TWIST_START, TWIST_START + TWIST)))
# The twist in the Odometry message and in its kept values.
LINEAR = slice(TWIST_START, TWIST_START + 3)
ANGULAR = slice(TWIST_START + 3, TWIST_START + TWIST)
KEPT_LINEAR = slice(POSE, POSE + 3)
KEPT_ANGULAR = slice(POSE + 3, POSE + TWIST)
TRANSFORM_STAMPED = FlatLayout('geometry_msgs/msg/TransformStamped',
                               ('header.frame_id', 'child_frame_id'), POSE, 'transform',
                               tuple(range(POSE)))
TF_MESSAGE = 'tf2_msgs/msg/TFMessage'
TF_ITEM = StampedItem('transforms', ('header.frame_id', 'child_frame_id'), 'transform')
