# Copyright 2026 ratmotion_ros developers
#
# Licensed under the Apache License, Version 2.0 (the "License").

"""Start-up of the node process: namespaces and remapping, bad parameter files, Ctrl-C."""

from geometry_msgs.msg import PoseArray
from msg_adapters import rclpy_msgs
import numpy as np
import pytest
from rclpy.qos import DurabilityPolicy
from rclpy.qos import QoSProfile
from rclpy.qos import ReliabilityPolicy
import ros_env

LATCHED = QoSProfile(depth=1, reliability=ReliabilityPolicy.RELIABLE,
                     durability=DurabilityPolicy.TRANSIENT_LOCAL)


def test_namespace_and_remapping_apply_and_ctrl_c_exits_cleanly(node_env, tmp_path):
    process = ros_env.start_ratmotion_node(
        node_env, tmp_path, ['-r', '__ns:=/robot', '-r', 'keyframes:=planner/keyframes'])
    context = ros_env.init_rclpy()
    try:
        node, executor = ros_env.probe_node(context, 'startup_probe')
        received = []
        subscription = node.create_subscription(
            PoseArray, '/robot/trajectory', received.append, LATCHED)
        publisher = node.create_publisher(PoseArray, '/robot/planner/keyframes', 10)
        assert ros_env.spin_until(
            executor, lambda: publisher.get_subscription_count()
            and subscription.get_publisher_count(), 10.0, process), process.log_text()
        message = rclpy_msgs.numpy_to_pose_array(
            np.array([[0.0, 0, 0], [1, 0, 0], [1, 2, 0]]),
            np.array([[0.0, 0, 0, 1], [0, 0, 0.6, 0.8], [0.6, 0, 0, 0.8]]))
        for _ in range(10):
            publisher.publish(message)
            if ros_env.spin_until(executor, lambda: received, 1.0, process):
                break
        assert received, process.log_text()
        assert len(received[0].poses) == 2 * 20 + 1
        executor.shutdown()
        node.destroy_node()
    finally:
        context.try_shutdown()
        code = process.stop()
    assert code == 0, process.log_text()


@pytest.mark.parametrize('line, reason', [
    ('scheme: g7', "scheme 'g7' is not one of"),
    ('samples_per_segment: 0', 'samples_per_segment'),
])
def test_a_bad_parameter_file_stops_start_up_with_the_reason(node_env, tmp_path, line, reason):
    params = tmp_path / 'bad.yaml'
    params.write_text('ratmotion:\n  ros__parameters:\n    %s\n' % line)
    process = ros_env.start_ratmotion_node(node_env, tmp_path, ['--params-file', str(params)])
    try:
        code = process.process.wait(20)
    finally:
        process.stop()
    assert code != 0
    assert reason in process.log_text()
