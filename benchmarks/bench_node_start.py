# Copyright 2026 ratmotion_ros developers
#
# Licensed under the Apache License, Version 2.0 (the "License").

"""
Cold and warm start of ``ratmotion_node`` on a fresh colcon install.

    PYTHONPATH=.:test .venv/bin/python benchmarks/bench_node_start.py [WARM_RUNS]

Builds the source tree with colcon into a temporary workspace (``test/ros_env.py``), then
starts the node as ``ros2 run`` does, DDS on loopback: once on the fresh install (no kernels
cached: it compiles them) and ``WARM_RUNS`` times more (default 3). Prints, per start, the
seconds from the process start to its first log line and to ``serving``.
"""

import os
import signal
import subprocess
import sys
import tempfile
import time

import ros_env

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))


def start_times(executable, env, cwd):
    """Start the node; return seconds to its first log line, to 'serving', and that line."""
    start = time.perf_counter()
    process = subprocess.Popen([executable], env=env, cwd=cwd, stdin=subprocess.DEVNULL,
                               stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
    first = first_line = serving = None
    for line in process.stdout:
        if first is None:
            first, first_line = time.perf_counter() - start, line.strip()
        if 'serving' in line:
            serving = time.perf_counter() - start
            break
    process.send_signal(signal.SIGINT)
    process.wait(30)
    return first, serving, first_line


def main(warm_runs=3):
    """Build, start cold once and warm ``warm_runs`` times, print the times."""
    workspace = tempfile.mkdtemp(prefix='bench_node_start_')
    completed, install = ros_env.colcon_build(ROOT, workspace)
    if completed.returncode:
        print(completed.stdout)
        return 1
    env = ros_env.installed_env(install, base=ros_env.loopback_env())
    env['ROS_LOG_DIR'] = os.path.join(workspace, 'ros_log')
    ros_env.check_loopback_env(env)
    executable = ros_env.ros2_run_path('ratmotion_ros', 'ratmotion_node', env)
    for run in ['cold'] + ['warm'] * warm_runs:
        first, serving, line = start_times(executable, env, workspace)
        print(f'{run}: first log line {first:.2f} s, serving {serving:.2f} s | {line[:100]}')
    return 0


if __name__ == '__main__':
    sys.exit(main(*map(int, sys.argv[1:])))
