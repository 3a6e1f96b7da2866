# Copyright 2026 ratmotion_ros developers
#
# Licensed under the Apache License, Version 2.0 (the "License").

"""
DDS-on-loopback environment for every ROS process of the tests, and ``ros2 run``-style starts.

Every ROS process that a test or benchmark starts, the test process included, must carry
``ROS_AUTOMATIC_DISCOVERY_RANGE=LOCALHOST``, a ``ROS_DOMAIN_ID`` unique to the test run and
``FASTRTPS_DEFAULT_PROFILES_FILE`` pointing at ``fastdds_loopback.xml`` beside this file.
:func:`check_loopback_env` refuses any environment without them, and both the process launcher
and :func:`init_rclpy` call it before anything touches DDS.
"""

import glob
import os
import shutil
import signal
import subprocess
import sys
import time
from unittest import mock
import xml.etree.ElementTree as ElementTree

from ament_index_python.packages import get_package_prefix

HERE = os.path.dirname(os.path.abspath(__file__))
PROFILE = os.path.join(HERE, 'fastdds_loopback.xml')

# Domain ids whose RTPS ports stay below the ephemeral range on Linux (ROS 2 guidance).
ALLOWED_DOMAIN_IDS = tuple(range(0, 102)) + tuple(range(215, 233))

# Variables that would add discovery peers or servers beyond the loopback interface.
FORBIDDEN_VARS = ('ROS_LOCALHOST_ONLY', 'ROS_STATIC_PEERS', 'ROS_DISCOVERY_SERVER')

_PROFILE_NS = '{http://www.eprosima.com/XMLSchemas/fastRTPS_Profiles}'


class LoopbackEnvError(RuntimeError):
    """An environment that could let DDS traffic leave the loopback interface."""


def run_domain_id(pid=None):
    """
    Return the ROS domain id of this test run, derived from the process id.

    :param pid: process id to derive from; the current process by default.
    :return: an id from ``ALLOWED_DOMAIN_IDS``.
    """
    pid = os.getpid() if pid is None else pid
    return ALLOWED_DOMAIN_IDS[pid % len(ALLOWED_DOMAIN_IDS)]


def loopback_env(base=None, domain_id=None):
    """
    Return a copy of ``base`` (default ``os.environ``) set up for DDS on loopback only.

    :param base: environment mapping to start from.
    :param domain_id: ROS domain id; :func:`run_domain_id` by default.
    :return: a new ``dict``.
    """
    env = dict(os.environ if base is None else base)
    for name in FORBIDDEN_VARS:
        env.pop(name, None)
    env['ROS_AUTOMATIC_DISCOVERY_RANGE'] = 'LOCALHOST'
    env['ROS_DOMAIN_ID'] = str(run_domain_id() if domain_id is None else domain_id)
    env['FASTRTPS_DEFAULT_PROFILES_FILE'] = PROFILE
    env['RMW_IMPLEMENTATION'] = 'rmw_fastrtps_cpp'
    return env


def _profile_problem(path):
    """Say why the Fast DDS profile at ``path`` is not loopback-only, or return None."""
    try:
        root = ElementTree.parse(path).getroot()
    except (OSError, ElementTree.ParseError) as error:
        return 'cannot read Fast DDS profile %r: %s' % (path, error)
    descriptors = list(root.iter(_PROFILE_NS + 'transport_descriptor'))
    kinds = {d.findtext(_PROFILE_NS + 'type') for d in descriptors}
    if kinds - {'UDPv4', 'SHM'}:
        return 'Fast DDS profile %r may only use UDPv4 and SHM transports, not %s' % (
            path, ', '.join(sorted(map(str, kinds - {'UDPv4', 'SHM'}))))
    udp = [d for d in descriptors if d.findtext(_PROFILE_NS + 'type') == 'UDPv4']
    addresses = [a.text for d in udp for a in d.iter(_PROFILE_NS + 'address')]
    if not addresses or any(address != '127.0.0.1' for address in addresses):
        return 'Fast DDS profile %r must whitelist only 127.0.0.1 for UDPv4' % path
    builtin = [e.text for e in root.iter(_PROFILE_NS + 'useBuiltinTransports')]
    if builtin != ['false']:
        return 'Fast DDS profile %r must set useBuiltinTransports to false' % path
    return None


def check_loopback_env(env):
    """
    Raise :class:`LoopbackEnvError` unless ``env`` keeps DDS on loopback.

    :param env: environment mapping a ROS process would get.
    """
    problems = []
    if env.get('ROS_AUTOMATIC_DISCOVERY_RANGE') != 'LOCALHOST':
        problems.append('ROS_AUTOMATIC_DISCOVERY_RANGE must be LOCALHOST')
    domain = env.get('ROS_DOMAIN_ID', '')
    if not domain.isdigit() or int(domain) not in ALLOWED_DOMAIN_IDS:
        problems.append('ROS_DOMAIN_ID must be one of 0..101, 215..232, got %r' % domain)
    profile = env.get('FASTRTPS_DEFAULT_PROFILES_FILE')
    if not profile:
        problems.append('FASTRTPS_DEFAULT_PROFILES_FILE must name the loopback profile')
    else:
        problem = _profile_problem(profile)
        if problem:
            problems.append(problem)
    problems += ['%s must not be set' % name for name in FORBIDDEN_VARS if name in env]
    # The profile only configures Fast DDS; another middleware would ignore it.
    if env.get('RMW_IMPLEMENTATION', 'rmw_fastrtps_cpp') != 'rmw_fastrtps_cpp':
        problems.append('RMW_IMPLEMENTATION must be rmw_fastrtps_cpp')
    if problems:
        raise LoopbackEnvError('refusing to start a ROS process: ' + '; '.join(problems))


def init_rclpy(context=None):
    """
    Check this process's environment, then initialise rclpy.

    :param context: rclpy context to initialise; the default context if None.
    :return: the initialised context.
    """
    import rclpy

    check_loopback_env(os.environ)
    context = rclpy.context.Context() if context is None else context
    rclpy.init(context=context)
    return context


def probe_node(context, name):
    """
    Create the test's or benchmark's own node, with an executor that spins it.

    :param context: initialised rclpy context (:func:`init_rclpy`).
    :param name: node name.
    :return: ``(node, executor)``, a single-threaded executor holding the node.
    """
    from rclpy.executors import SingleThreadedExecutor
    from rclpy.node import Node

    node = Node(name, context=context)
    executor = SingleThreadedExecutor(context=context)
    executor.add_node(node)
    return node, executor


def ros2_run_path(package, executable, env):
    """
    Resolve an executable the way ``ros2 run`` does, under the ament index of ``env``.

    :param package: package name in the ament index.
    :param executable: file name below ``<prefix>/lib/<package>``.
    :param env: environment whose ``AMENT_PREFIX_PATH`` is searched.
    :return: absolute path of the executable.
    """
    with mock.patch.dict(os.environ, {'AMENT_PREFIX_PATH': env.get('AMENT_PREFIX_PATH', '')}):
        prefix = get_package_prefix(package)
    path = os.path.join(prefix, 'lib', package, executable)
    if not os.access(path, os.X_OK):
        raise FileNotFoundError('no executable %r in %s' % (executable, os.path.dirname(path)))
    return path


# Top-level entries of the source tree that are no part of a package checkout.
_NOT_SOURCE = ('.git', '.venv', 'build', 'install', 'log', 'demo_output', '__pycache__')


def colcon_build(source_root, workspace, package='ratmotion_ros'):
    """
    Copy ``source_root`` into ``workspace/src`` and build it with the venv's colcon.

    The copy keeps the build from writing into the source tree, which others edit meanwhile.

    :param source_root: directory holding the package's ``package.xml``.
    :param workspace: empty directory for ``src``, ``build``, ``install`` and ``log``.
    :param package: package name, also the name of the copy below ``src``.
    :return: ``(completed_process, install_base)``.
    """
    source = os.path.join(workspace, 'src', package)
    shutil.copytree(source_root, source, symlinks=True,
                    ignore=shutil.ignore_patterns(*_NOT_SOURCE, '*.pyc'))
    install_base = os.path.join(workspace, 'install')
    env = dict(os.environ, AMENT_PREFIX_PATH=sys.prefix,
               COLCON_HOME=os.path.join(workspace, 'colcon_home'))
    command = [os.path.join(os.path.dirname(sys.executable), 'colcon'),
               '--log-base', os.path.join(workspace, 'log'), 'build',
               '--base-paths', os.path.join(workspace, 'src'),
               '--build-base', os.path.join(workspace, 'build'),
               '--install-base', install_base,
               '--event-handlers', 'console_direct+']
    completed = subprocess.run(command, cwd=workspace, env=env, stdin=subprocess.DEVNULL,
                               stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
    return completed, install_base


def installed_env(install_base, package='ratmotion_ros', base=None):
    """
    Return ``base`` extended as sourcing ``install_base/setup.bash`` would for ``package``.

    :param install_base: colcon install base (isolated layout).
    :param package: package installed there.
    :param base: environment to extend; ``os.environ`` by default.
    :return: a new ``dict`` with ``AMENT_PREFIX_PATH`` and ``PYTHONPATH`` prepended.
    """
    env = dict(os.environ if base is None else base)
    prefix = os.path.join(install_base, package)
    site = glob.glob(os.path.join(prefix, 'lib', 'python*', 'site-packages'))
    for name, paths in (('AMENT_PREFIX_PATH', [prefix, sys.prefix]), ('PYTHONPATH', site)):
        env[name] = os.pathsep.join(paths + [p for p in env.get(name, '').split(os.pathsep)
                                             if p and p not in paths])
    return env


class RosProcess:
    """
    A ROS executable in its own process, started as ``ros2 run`` starts it.

    :param package: package name in the ament index.
    :param executable: executable name below ``lib/<package>``.
    :param env: full environment of the process; checked by :func:`check_loopback_env`.
    :param ros_args: arguments after ``--ros-args`` (remappings, ``-p``, ``--params-file``).
    :param log_path: file that receives the process's stdout and stderr.
    :param cwd: working directory; a directory that shadows no package should be used.
    """

    def __init__(self, package, executable, env, ros_args=(), log_path=None, cwd=None):
        check_loopback_env(env)
        command = [ros2_run_path(package, executable, env)]
        if ros_args:
            command += ['--ros-args'] + list(ros_args)
        self.log_path = log_path or os.devnull
        self._log = open(self.log_path, 'wb')
        self.process = subprocess.Popen(
            command, env=env, cwd=cwd, stdin=subprocess.DEVNULL,
            stdout=self._log, stderr=subprocess.STDOUT)

    def log_text(self):
        """Return everything the process wrote so far."""
        with open(self.log_path, 'r', errors='replace') as log:
            return log.read()

    def wait_for_log(self, text, timeout=10.0):
        """
        Wait until ``text`` appears in the log; return whether it did.

        :param text: substring to look for.
        :param timeout: seconds to wait.
        """
        deadline = time.monotonic() + timeout
        while time.monotonic() < deadline:
            if text in self.log_text():
                return True
            time.sleep(0.01)
        return text in self.log_text()

    def stop(self, timeout=10.0):
        """
        Interrupt the process like Ctrl-C, kill it if it hangs, and return its exit code.

        :param timeout: seconds to wait after SIGINT before SIGKILL.
        """
        if self.process.poll() is None:
            self.process.send_signal(signal.SIGINT)
            try:
                self.process.wait(timeout)
            except subprocess.TimeoutExpired:
                self.process.kill()
                self.process.wait()
        self._log.close()
        return self.process.returncode


def installed_params_file(install_base):
    """
    Return the parameter file that the colcon install of ratmotion_ros ships.

    :param install_base: colcon install base (isolated layout).
    """
    return os.path.join(install_base, 'ratmotion_ros', 'share', 'ratmotion_ros', 'config',
                        'ratmotion.yaml')


def start_ratmotion_node(env, folder, ros_args):
    """
    Start ``ratmotion_node`` as ``ros2 run ratmotion_ros ratmotion_node`` does, inside ``folder``.

    :param env: full environment of the process (:func:`installed_env`).
    :param folder: ``pathlib.Path`` of the working directory, which also receives ``node.log``.
    :param ros_args: arguments after ``--ros-args``.
    :return: the :class:`RosProcess`.
    """
    return RosProcess('ratmotion_ros', 'ratmotion_node', env, ros_args=ros_args,
                      log_path=str(folder / 'node.log'), cwd=str(folder))


def spin_until(executor, condition, timeout, process=None):
    """
    Spin ``executor`` until ``condition()`` is truthy; return whether it became so in time.

    :param executor: rclpy executor of the test's own node.
    :param condition: callable checked between callbacks.
    :param timeout: seconds.
    :param process: a :class:`RosProcess` whose death ends the wait early.
    """
    deadline = time.monotonic() + timeout
    while not condition():
        if time.monotonic() > deadline:
            return False
        if process is not None and process.process.poll() is not None:
            return bool(condition())
        executor.spin_once(timeout_sec=0.01)
    return True
