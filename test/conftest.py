# Copyright 2026 ratmotion_ros developers
#
# Licensed under the Apache License, Version 2.0 (the "License").

"""Session fixtures: one colcon build of the package, and the loopback DDS environment."""

import os

import log_wait
import pytest
import ros_env

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))


@pytest.fixture(scope='session')
def colcon_install(tmp_path_factory):
    """Build the package once per session into a temporary workspace; return its install base."""
    workspace = tmp_path_factory.mktemp('colcon_ws')
    completed, install_base = ros_env.colcon_build(ROOT, str(workspace))
    if completed.returncode != 0:
        pytest.fail('colcon build failed (%d):\n%s' % (completed.returncode, completed.stdout))
    return install_base


def _node_env(colcon_install, tmp_path_factory):
    env = ros_env.installed_env(colcon_install, base=ros_env.loopback_env())
    env['ROS_LOG_DIR'] = str(tmp_path_factory.mktemp('ros_log'))
    return env


@pytest.fixture(scope='session')
def first_node_start(colcon_install, tmp_path_factory):
    """
    Start the node once on the fresh install, as a user's first ``ros2 run`` would; return its log.

    That start compiles the kernels (the install has none cached yet), so that no later node
    start waits for the compiler within a test's timeout.
    """
    folder = tmp_path_factory.mktemp('first_start')
    process = ros_env.start_ratmotion_node(_node_env(colcon_install, tmp_path_factory), folder,
                                           [])
    try:
        served = log_wait.wait_for_text(process.log_text, process.process, 'serving', 900.0)
    finally:
        code = process.stop()
    if not served or code != 0:
        pytest.fail('the first node start failed (%s):\n%s' % (code, process.log_text()))
    return process.log_text()


@pytest.fixture(scope='session')
def node_env(colcon_install, first_node_start, tmp_path_factory):
    """Environment of a node process: loopback DDS and the built package's ament prefix."""
    return _node_env(colcon_install, tmp_path_factory)


@pytest.fixture(scope='session', autouse=True)
def loopback_process_env():
    """Give the test process itself the loopback DDS environment before any rclpy.init."""
    saved = dict(os.environ)
    os.environ.clear()
    os.environ.update(ros_env.loopback_env(saved))
    yield
    os.environ.clear()
    os.environ.update(saved)
