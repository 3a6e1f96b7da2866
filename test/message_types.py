# Copyright 2026 ratmotion_ros developers
#
# Licensed under the Apache License, Version 2.0 (the "License").

"""The ROS 2 message types the tests write and read, by their full names, in one place."""

POSE_ARRAY = 'geometry_msgs/msg/PoseArray'
PATH = 'nav_msgs/msg/Path'
POSE_STAMPED = 'geometry_msgs/msg/PoseStamped'
POSE_WITH_COVARIANCE = 'geometry_msgs/msg/PoseWithCovarianceStamped'
ODOMETRY = 'nav_msgs/msg/Odometry'
TRANSFORM_STAMPED = 'geometry_msgs/msg/TransformStamped'
TF_MESSAGE = 'tf2_msgs/msg/TFMessage'
MULTI_DOF = 'trajectory_msgs/msg/MultiDOFJointTrajectory'
POINT_STAMPED = 'geometry_msgs/msg/PointStamped'
STRING = 'std_msgs/msg/String'
# The stream types of the bag tool, in its order.
STREAM_TYPES = [POSE_STAMPED, POSE_WITH_COVARIANCE, ODOMETRY, TRANSFORM_STAMPED, TF_MESSAGE]
