# Copyright 2026 ratmotion_ros developers
#
# Licensed under the Apache License, Version 2.0 (the "License").

"""Session fixtures: one colcon build of the package, and the loopback DDS environment."""

import os
import subprocess
import sys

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


@pytest.fixture(scope='session')
def node_env(colcon_install, tmp_path_factory):
    """Environment of a node process: loopback DDS and the built package's ament prefix."""
    env = ros_env.installed_env(colcon_install, base=ros_env.loopback_env())
    env['ROS_LOG_DIR'] = str(tmp_path_factory.mktemp('ros_log'))
    # The fresh install has no compiled kernels yet: compile them once, as a user's first run
    # would, so that no node start waits seconds for the compiler within a test's timeout.
    # (Run outside the source tree, so that the installed copy is the one imported.)
    subprocess.run([sys.executable, '-c', 'from ratmotion_ros.core.warm_up import '
                    'compile_kernels; compile_kernels()'], env=env, check=True, timeout=600,
                   cwd=str(tmp_path_factory.mktemp('warm_up')))
    return env


@pytest.fixture(scope='session', autouse=True)
def loopback_process_env():
    """Give the test process itself the loopback DDS environment before any rclpy.init."""
    saved = dict(os.environ)
    os.environ.clear()
    os.environ.update(ros_env.loopback_env(saved))
    yield
    os.environ.clear()
    os.environ.update(saved)
