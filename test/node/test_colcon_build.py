# Copyright 2026 ratmotion_ros developers
#
# Licensed under the Apache License, Version 2.0 (the "License").

"""``colcon build`` installs the package where ``ros2 run`` and ``ros2 launch`` look."""

import filecmp
import os
import subprocess
import sys

import pytest
from ratmotion_ros.core.warm_up import COMPILE_NOTICE
import ros_env

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))


def test_executables_are_where_ros2_run_looks(colcon_install):
    env = ros_env.installed_env(colcon_install)
    for executable in ('ratmotion_node', 'ratmotion_bag'):
        path = ros_env.ros2_run_path('ratmotion_ros', executable, env)
        assert path == os.path.join(colcon_install, 'ratmotion_ros', 'lib', 'ratmotion_ros',
                                    executable)
        with open(path) as script:
            # The script must run with the interpreter that has rclpy, not the system one.
            assert script.readline().strip() == '#!' + sys.executable


def test_config_is_installed(colcon_install):
    installed = os.path.join(colcon_install, 'ratmotion_ros', 'share', 'ratmotion_ros',
                             'config', 'ratmotion.yaml')
    assert filecmp.cmp(installed, os.path.join(ROOT, 'config', 'ratmotion.yaml'), shallow=False)


def test_installed_package_is_imported_from_the_install(colcon_install, tmp_path):
    env = ros_env.installed_env(colcon_install)
    completed = subprocess.run(
        [sys.executable, '-c', 'import ratmotion_ros.node.node, msg_adapters; '
         'print(ratmotion_ros.node.node.__file__); print(msg_adapters.__file__)'],
        env=env, cwd=str(tmp_path), stdout=subprocess.PIPE, stderr=subprocess.STDOUT,
        text=True, check=False)
    assert completed.returncode == 0, completed.stdout
    for line in completed.stdout.split():
        assert line.startswith(os.path.join(colcon_install, 'ratmotion_ros', 'lib')), line


def test_ros2_run_path_refuses_a_missing_executable(colcon_install):
    env = ros_env.installed_env(colcon_install)
    with pytest.raises(FileNotFoundError, match='no_such_node'):
        ros_env.ros2_run_path('ratmotion_ros', 'no_such_node', env)


def test_launch_files_are_installed(colcon_install):
    share = os.path.join(colcon_install, 'ratmotion_ros', 'share', 'ratmotion_ros', 'launch')
    for name in ('ratmotion.launch.py', 'ratmotion.launch.xml'):
        assert filecmp.cmp(os.path.join(share, name), os.path.join(ROOT, 'launch', name),
                           shallow=False)


def test_the_first_node_start_says_it_compiles_before_anything_else(first_node_start):
    lines = first_node_start.splitlines()
    assert lines[0].endswith('[ratmotion]: ' + COMPILE_NOTICE), first_node_start
    assert 'serving keyframes' in lines[1], first_node_start


def test_later_node_starts_do_not_compile(node_env, tmp_path):
    process = ros_env.start_ratmotion_node(node_env, tmp_path, [])
    try:
        served = process.wait_for_log('serving', timeout=60.0)
    finally:
        process.stop()
    assert served, process.log_text()
    assert COMPILE_NOTICE not in process.log_text()
