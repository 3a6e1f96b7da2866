# Copyright 2026 ratmotion_ros developers
#
# Licensed under the Apache License, Version 2.0 (the "License").

"""
Start ``ratmotion_node`` with the installed parameter file.

    ros2 launch ratmotion_ros ratmotion.launch.py [namespace:=/robot]
        [params_file:=my_params.yaml] [scheme:=g2|g1|c2]

``scheme`` overrides the parameter file's value.
"""

from launch import LaunchDescription
from launch.actions import DeclareLaunchArgument
from launch.substitutions import LaunchConfiguration
from launch.substitutions import PathJoinSubstitution
from launch_ros.actions import Node
from launch_ros.substitutions import FindPackageShare


def generate_launch_description():
    """Declare the arguments and the node."""
    return LaunchDescription([
        DeclareLaunchArgument(
            'namespace', default_value='',
            description='namespace of the node and of its relative topics'),
        DeclareLaunchArgument(
            'params_file',
            default_value=PathJoinSubstitution(
                [FindPackageShare('ratmotion_ros'), 'config', 'ratmotion.yaml']),
            description='parameter file of the node'),
        DeclareLaunchArgument(
            'scheme', default_value='g2',
            description="interpolation scheme: 'g2', 'g1' or 'c2'"),
        Node(
            package='ratmotion_ros', executable='ratmotion_node', name='ratmotion',
            namespace=LaunchConfiguration('namespace'),
            parameters=[LaunchConfiguration('params_file'),
                        {'scheme': LaunchConfiguration('scheme')}],
            output='screen'),
    ])
