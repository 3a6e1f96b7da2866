# Copyright 2026 ratmotion_ros developers
#
# Licensed under the Apache License, Version 2.0 (the "License").

"""
``make venv`` installs the package into the venv, editable, with its commands on its PATH.

And package.xml declares a rosdep key for everything the package and its tests import.
"""

import ast
import importlib.metadata
import json
import os
import signal
import subprocess
import sys
import sysconfig
import xml.etree.ElementTree as ElementTree

import log_wait
import pytest
import ros_env

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
BIN = os.path.dirname(sys.executable)
COMMANDS = ('ratmotion_bag', 'ratmotion_node', 'ratmotion_report')


def _outside_env():
    """Return the test's environment without the source tree on the module search path."""
    env = dict(os.environ)
    env.pop('PYTHONPATH', None)
    return env


def _run(command, cwd):
    return subprocess.run(command, cwd=str(cwd), env=_outside_env(), stdin=subprocess.DEVNULL,
                          stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
                          timeout=600)


def test_install_is_editable_from_the_source_tree():
    # The venv's record of the install, not the egg-info that the build left in the source tree.
    (distribution,) = importlib.metadata.distributions(
        name='ratmotion_ros', path=[sysconfig.get_path('purelib')])
    direct_url = json.loads(distribution.read_text('direct_url.json'))
    assert direct_url['dir_info'] == {'editable': True}
    assert direct_url['url'] == 'file://' + ROOT
    scripts = {entry.name for entry in distribution.entry_points
               if entry.group == 'console_scripts'}
    assert scripts == set(COMMANDS)


def test_packages_import_from_the_source_tree_anywhere(tmp_path):
    completed = _run([sys.executable, '-c', 'import msg_adapters, ratmotion_ros.core; '
                      'print(msg_adapters.__file__); print(ratmotion_ros.core.__file__)'],
                     tmp_path)
    assert completed.returncode == 0, completed.stderr
    # The modules are the source files themselves: an edit is seen without reinstalling.
    assert completed.stdout.split() == [os.path.join(ROOT, 'msg_adapters', '__init__.py'),
                                        os.path.join(ROOT, 'ratmotion_ros', 'core',
                                                     '__init__.py')]


@pytest.mark.parametrize('command', [
    [os.path.join(BIN, 'ratmotion_bag'), '--help'],
    [os.path.join(BIN, 'ratmotion_report'), '--help'],
    [sys.executable, '-m', 'ratmotion_ros.bag_tool', '--help'],
])
def test_commands_run_from_any_directory(command, tmp_path):
    completed = _run(command, tmp_path)
    assert completed.returncode == 0, completed.stderr
    assert completed.stdout.startswith('usage: ratmotion_'), completed.stdout


@pytest.mark.parametrize('command', [
    [os.path.join(BIN, 'ratmotion_node')],
    [sys.executable, '-m', 'ratmotion_ros.node'],
])
def test_node_starts_from_any_directory_and_stops_on_ctrl_c(command, tmp_path):
    env = ros_env.loopback_env(_outside_env())
    env['ROS_LOG_DIR'] = str(tmp_path / 'ros_log')
    ros_env.check_loopback_env(env)
    log_path = tmp_path / 'node.log'
    with open(log_path, 'wb') as log:
        process = subprocess.Popen(command, cwd=str(tmp_path), env=env,
                                   stdin=subprocess.DEVNULL, stdout=log,
                                   stderr=subprocess.STDOUT)
        try:
            served = log_wait.wait_for_text(log_path.read_text, process, 'serving', 600.0)
        finally:
            process.send_signal(signal.SIGINT)
            code = process.wait(30)
    assert served, log_path.read_text()
    assert code == 0, log_path.read_text()


# Top-level modules that test/ and the package import, beyond the standard library and the
# project's own, and the rosdep key of each.
ROSDEP_KEYS = {
    'ament_flake8': 'ament_flake8', 'ament_index_python': 'ament_index_python',
    'ament_pep257': 'ament_pep257', 'builtin_interfaces': 'builtin_interfaces',
    'diagnostic_msgs': 'diagnostic_msgs',
    'geometry_msgs': 'geometry_msgs', 'matplotlib': 'python3-matplotlib',
    'mpl_toolkits': 'python3-matplotlib', 'nav_msgs': 'nav_msgs', 'numba': 'python3-numba',
    'numpy': 'python3-numpy', 'pytest': 'python3-pytest', 'rcl_interfaces': 'rcl_interfaces',
    'rclpy': 'rclpy', 'rosbags': 'python3-rosbags-pip', 'scipy': 'python3-scipy',
    'std_msgs': 'std_msgs', 'trajectory_msgs': 'trajectory_msgs',
}


def _imports(folder):
    """Return the top-level names of every module imported by the Python files below ``folder``."""
    own = {name.rsplit('.', 1)[0] for _, _, files in os.walk(os.path.join(ROOT, 'test'))
           for name in files}
    own |= {'ratmotion_ros', 'msg_adapters'}
    found = set()
    for base, _, files in os.walk(os.path.join(ROOT, folder)):
        for name in (f for f in files if f.endswith('.py')):
            with open(os.path.join(base, name)) as source:
                tree = ast.parse(source.read())
            for node in ast.walk(tree):
                if isinstance(node, ast.Import):
                    found |= {alias.name.split('.')[0] for alias in node.names}
                elif isinstance(node, ast.ImportFrom) and not node.level:
                    found.add(node.module.split('.')[0])
    return found - own - set(sys.stdlib_module_names)


@pytest.mark.parametrize('folders, kind', [
    (('ratmotion_ros', 'msg_adapters'), 'exec_depend'),
    (('test',), 'test_depend'),
])
def test_package_xml_declares_what_is_imported(folders, kind):
    root = ElementTree.parse(os.path.join(ROOT, 'package.xml')).getroot()
    declared = {element.text for element in root.iter(kind)}
    imported = set().union(*map(_imports, folders))
    assert imported <= set(ROSDEP_KEYS), 'no rosdep key known for %s' % (
        sorted(imported - set(ROSDEP_KEYS)),)
    missing = {name: ROSDEP_KEYS[name] for name in imported
               if ROSDEP_KEYS[name] not in declared}
    assert not missing
