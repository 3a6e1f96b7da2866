# Copyright 2026 ratmotion_ros developers
#
# Licensed under the Apache License, Version 2.0 (the "License").

"""
Latency of the ratmotion node: keyframes published here, trajectory received here.

The node runs in its own process and answers a 1,000-keyframe PoseArray with a ~100,000-pose
trajectory. The node (raw CDR bytes in and out, numpy codecs) is measured against a baseline
built the naive way: the same core behind message-object subscriptions and publishers. Both
receive the same pre-encoded input bytes and are timed by the same raw subscription here, from
just before ``publish`` to the trajectory callback. ``--memory`` measures instead the node's
peak memory per output pose, and ``--rate`` the input rate it sustains for 10-, 100- and
1000-keyframe messages, with its ``/diagnostics`` counters. Run by hand (DDS stays on
loopback)::

    .venv/bin/python benchmarks/bench_node.py [--runs 30] [--keyframes 1000] [--samples 100]
        [--smoke]
    .venv/bin/python benchmarks/bench_node.py --memory
    .venv/bin/python benchmarks/bench_node.py --rate
"""

import argparse
import importlib.util
import os
import subprocess
import sys
import time

from diagnostic_msgs.msg import DiagnosticArray
from geometry_msgs.msg import PoseArray
from nav_msgs.msg import Path
import numpy as np

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
SPEC = importlib.util.spec_from_file_location(
    'ros_env', os.path.join(ROOT, 'test', 'ros_env.py'))
ros_env = importlib.util.module_from_spec(SPEC)
SPEC.loader.exec_module(ros_env)

WARMUP_RUNS = 2
RUN_TIMEOUT_S = 30.0
HANDSHAKE_S = 5.0


def keyframes(count, seed=0):
    """
    Return a smooth random walk of poses: positions ``(count, 3)``, ``quat_xyzw (count, 4)``.

    :param count: number of keyframes.
    :param seed: random seed.
    """
    from scipy.spatial.transform import Rotation

    rng = np.random.default_rng(seed)
    positions = np.cumsum(rng.normal(size=(count, 3)), axis=0)
    rotations = Rotation.from_rotvec(np.cumsum(rng.normal(scale=0.2, size=(count, 3)), axis=0))
    return positions, rotations.as_quat()


def naive_node_class():
    """Return the baseline node class: the same core, message objects in and out."""
    from msg_adapters import rclpy_msgs
    from rclpy.node import Node
    from rclpy.qos import DurabilityPolicy
    from rclpy.qos import QoSProfile
    from rclpy.qos import ReliabilityPolicy
    from ratmotion_ros.core import interpolate_motion
    from ratmotion_ros.node.diagnostics import diagnostic_array
    from ratmotion_ros.node.diagnostics import InputCounters
    from ratmotion_ros.node.diagnostics import InputReport

    class NaiveRatMotionNode(Node):
        """Baseline: rclpy deserialises into objects, numpy arrays are built from them."""

        def __init__(self):
            super().__init__('ratmotion')
            self.declare_parameter('samples_per_segment', 20)
            self.declare_parameter('publish_path', True)
            qos = QoSProfile(depth=1, reliability=ReliabilityPolicy.RELIABLE,
                             durability=DurabilityPolicy.TRANSIENT_LOCAL)
            self._trajectory = self.create_publisher(PoseArray, 'trajectory', qos)
            self._path = self.create_publisher(Path, 'trajectory_path', qos)
            self._diagnostics = self.create_publisher(DiagnosticArray, '/diagnostics', 10)
            self._counters = InputCounters('keyframes')
            self.create_subscription(PoseArray, 'keyframes', self._on_keyframes, 10)

        def _on_keyframes(self, msg):
            start = time.perf_counter()
            samples = self.get_parameter('samples_per_segment').value
            data = rclpy_msgs.pose_array_to_numpy(msg)
            motion = interpolate_motion(data.positions, data.quat_xyzw)
            u, positions, quat_xyzw = motion.sample(samples)
            self._trajectory.publish(
                rclpy_msgs.numpy_to_pose_array(positions, quat_xyzw, data.header))
            if self.get_parameter('publish_path').value:
                stamps = np.full(len(u), data.header.stamp_ns, dtype=np.int64)
                self._path.publish(
                    rclpy_msgs.numpy_to_path(positions, quat_xyzw, stamps, data.header))
            self._counters.record(InputReport.served(
                len(data.positions), motion, len(u), (time.perf_counter() - start) * 1e3),
                time.monotonic())
            self._diagnostics.publish(diagnostic_array(
                [self._counters.status('ratmotion: keyframes', self.get_fully_qualified_name(),
                                       time.monotonic())],
                self.get_clock().now().to_msg()))

    return NaiveRatMotionNode


def serve(variant, ros_args):
    """
    Run one node variant until interrupted (the child process of :func:`measure`).

    :param variant: ``'fast'`` (the ratmotion node) or ``'naive'`` (the baseline).
    :param ros_args: arguments after ``--ros-args``.
    """
    import rclpy
    from rclpy.executors import ExternalShutdownException

    ros_env.check_loopback_env(os.environ)
    rclpy.init(args=['bench_node', '--ros-args'] + ros_args)
    if variant == 'fast':
        from ratmotion_ros.node.node import RatMotionNode
        node = RatMotionNode()
    else:
        node = naive_node_class()()
    try:
        rclpy.spin(node)
    except (KeyboardInterrupt, ExternalShutdownException):
        pass
    finally:
        node.destroy_node()
        rclpy.try_shutdown()


def measure(variant, ros_args, payload, expected_poses, runs, log_dir):
    """
    Start a node variant in its own process and time ``runs`` round trips.

    :param variant: ``'fast'`` or ``'naive'``.
    :param ros_args: parameters for the node process.
    :param payload: CDR bytes of the keyframe PoseArray.
    :param expected_poses: poses every trajectory must hold.
    :param runs: timed round trips, after ``WARMUP_RUNS`` untimed ones.
    :param log_dir: directory for the node's log.
    :return: round-trip times in milliseconds, ``(runs,)``.
    """
    import rclpy
    from msg_adapters import cdr
    from rclpy.qos import QoSProfile
    from rclpy.qos import ReliabilityPolicy

    env = dict(os.environ, PYTHONPATH=ROOT)
    ros_env.check_loopback_env(env)
    log = open(os.path.join(log_dir, 'bench_node_%s.log' % variant), 'wb')
    node_process = subprocess.Popen(
        [sys.executable, os.path.abspath(__file__), '--serve', variant, '--'] + ros_args,
        env=env, stdin=subprocess.DEVNULL, stdout=log, stderr=subprocess.STDOUT)
    context = ros_env.init_rclpy()
    try:
        node, executor = ros_env.probe_node(context, 'bench_probe')
        received = []
        subscription = node.create_subscription(
            PoseArray, 'trajectory', lambda raw: received.append((time.perf_counter(), raw)),
            QoSProfile(depth=1, reliability=ReliabilityPolicy.RELIABLE), raw=True)
        publisher = node.create_publisher(PoseArray, 'keyframes', 10)
        spin_until(executor, lambda: publisher.get_subscription_count() > 0
                   and subscription.get_publisher_count() > 0, RUN_TIMEOUT_S, node_process)
        # Our side having matched does not mean the node's has: repeat the first input until
        # it is answered, after which both directions are matched.
        while not received:
            publisher.publish(payload)
            try:
                spin_until(executor, lambda: received, HANDSHAKE_S, node_process)
            except TimeoutError:
                continue
        times = []
        for run in range(WARMUP_RUNS + runs):
            received.clear()
            start = time.perf_counter()
            publisher.publish(payload)
            spin_until(executor, lambda: received, RUN_TIMEOUT_S, node_process)
            stop, raw = received[0]
            if run == 0 and len(cdr.pose_array_to_numpy(raw).positions) != expected_poses:
                raise RuntimeError('%s node answered with the wrong number of poses' % variant)
            if run >= WARMUP_RUNS:
                times.append((stop - start) * 1e3)
        executor.shutdown()
        node.destroy_node()
        return np.array(times)
    finally:
        rclpy.try_shutdown(context=context)
        node_process.send_signal(2)
        node_process.wait(10)
        log.close()


class NodeUnderLoad:
    """
    The ratmotion node in its own process, fed keyframes and watched through ``/diagnostics``.

    :param ros_args: parameters for the node process.
    :param log_dir: directory for the node's log.
    :param trajectory: also record the arrival time of every ``trajectory`` message.
    """

    def __init__(self, ros_args, log_dir, trajectory=False):
        from rclpy.qos import QoSProfile
        from rclpy.qos import ReliabilityPolicy

        env = dict(os.environ, PYTHONPATH=ROOT)
        ros_env.check_loopback_env(env)
        self._log = open(os.path.join(log_dir, 'bench_node_load.log'), 'wb')
        self.process = subprocess.Popen(
            [sys.executable, os.path.abspath(__file__), '--serve', 'fast', '--'] + ros_args,
            env=env, stdin=subprocess.DEVNULL, stdout=self._log, stderr=subprocess.STDOUT)
        self.context = ros_env.init_rclpy()
        self.node, self.executor = ros_env.probe_node(self.context, 'bench_load_probe')
        self.counters = {}
        self.arrivals = []
        self.publisher = self.node.create_publisher(PoseArray, 'keyframes', 10)
        self.node.create_subscription(DiagnosticArray, '/diagnostics', self._on_diagnostics, 10)
        if trajectory:
            self.node.create_subscription(
                PoseArray, 'trajectory', lambda raw: self.arrivals.append(time.perf_counter()),
                QoSProfile(depth=100, reliability=ReliabilityPolicy.RELIABLE), raw=True)

    def _on_diagnostics(self, array):
        for status in array.status:
            if status.name == 'ratmotion: keyframes':
                self.counters = {item.key: item.value for item in status.values}

    def count(self, key):
        """Return a counter of the ``keyframes`` status (0 before the first status)."""
        return int(self.counters.get(key, 0))

    def answered(self):
        """Return how many inputs the node served, rejected or dropped."""
        return self.count('served') + self.count('rejected') + self.count('dropped')

    def handshake(self, payload):
        """Repeat ``payload`` until the node has served one."""
        spin_until(self.executor, lambda: self.counters, RUN_TIMEOUT_S, self.process)
        while not self.count('served'):
            self.publisher.publish(payload)
            try:
                spin_until(self.executor, lambda: self.count('served'), HANDSHAKE_S,
                           self.process)
            except TimeoutError:
                continue

    def serve(self, payload):
        """Publish ``payload`` once and wait until the node has served it."""
        served = self.count('served')
        self.publisher.publish(payload)
        spin_until(self.executor, lambda: self.count('served') > served, RUN_TIMEOUT_S,
                   self.process)

    def peak_memory(self):
        """Peak resident memory of the node process so far (VmHWM), in bytes."""
        with open('/proc/%d/status' % self.process.pid) as status:
            for line in status:
                if line.startswith('VmHWM:'):
                    return int(line.split()[1]) * 1024
        raise RuntimeError('no VmHWM in /proc/%d/status' % self.process.pid)

    def close(self):
        """Stop the node and the probe."""
        import rclpy

        self.executor.shutdown()
        self.node.destroy_node()
        rclpy.try_shutdown(context=self.context)
        self.process.send_signal(2)
        self.process.wait(30)
        self._log.close()


def measure_memory(output_poses, frame_id, log_dir):
    """
    Peak memory of the node serving one input of ``output_poses`` poses, trajectory_path on.

    :param output_poses: poses of the output (100 samples per segment).
    :param frame_id: frame id of the input's header, repeated in every pose of the Path.
    :param log_dir: directory for the node's log.
    :return: ``(peak before, peak after, bytes of the PoseArray, bytes of the Path)``.
    """
    from msg_adapters import cdr
    from msg_adapters import Header

    samples = 100
    count = (output_poses - 1) // samples + 1
    poses = (count - 1) * samples + 1
    load = NodeUnderLoad(['-p', 'samples_per_segment:=%d' % samples,
                          '-p', 'max_output_poses:=%d' % poses,
                          '-p', 'max_output_bytes:=%d' % 2 ** 31], log_dir)
    try:
        load.handshake(cdr.numpy_to_pose_array(*keyframes(3), Header(1, 0, frame_id)))
        before = load.peak_memory()
        load.serve(cdr.numpy_to_pose_array(*keyframes(count), Header(1, 0, frame_id)))
        return (before, load.peak_memory(), cdr.pose_array_size(poses, frame_id),
                cdr.path_size(poses, frame_id))
    finally:
        load.close()


def measure_rate(count, seconds, log_dir):
    """
    Sustained input rate of ``count``-keyframe messages (20 samples per segment).

    A flood of ``seconds`` saturates the node; its trajectories arrive at the rate it serves.
    Then a paced run at 80% of that rate must be served without a drop.

    :param count: keyframes per message.
    :param seconds: length of each run.
    :param log_dir: directory for the node's log.
    :return: ``(served per s under the flood, flood counts, paced rate, paced counts)``, the
        counts as ``(published, served, dropped, lost)``.
    """
    from msg_adapters import cdr
    from msg_adapters import Header

    payload = cdr.numpy_to_pose_array(*keyframes(count), Header(1, 0, 'map'))
    load = NodeUnderLoad(['-p', 'samples_per_segment:=20', '-p', 'publish_path:=false'],
                         log_dir, trajectory=True)
    try:
        load.handshake(payload)
        runs = []
        rate = None
        for pace in (None, 0.8):
            base = {key: load.count(key) for key in ('served', 'dropped', 'lost')}
            answered = load.answered()
            del load.arrivals[:]
            published = 0
            start = time.perf_counter()
            while time.perf_counter() - start < seconds:
                if pace is not None:
                    # A paced producer, as a planner publishing at a fixed rate.
                    wait = start + published / (pace * rate) - time.perf_counter()
                    if wait > 0:
                        time.sleep(wait)
                load.publisher.publish(payload)
                published += 1
                load.executor.spin_once(timeout_sec=0)
            spin_until(load.executor, lambda: load.answered() >= answered + published,
                       RUN_TIMEOUT_S, load.process)
            counts = (published,) + tuple(load.count(key) - base[key] for key in base)
            if pace is None:
                arrivals = np.array(load.arrivals)
                rate = (len(arrivals) - 1) / (arrivals[-1] - arrivals[0])
                runs += [rate, counts]
            else:
                runs += [pace * rate, counts]
        return tuple(runs)
    finally:
        load.close()


def spin_until(executor, condition, timeout, process):
    """
    Spin ``executor`` until ``condition()`` holds; raise if the node dies or time runs out.

    :param executor: rclpy executor of the probe node.
    :param condition: callable returning a truthy value when done.
    :param timeout: seconds.
    :param process: the node's ``Popen``.
    """
    deadline = time.monotonic() + timeout
    while not condition():
        if process.poll() is not None:
            raise RuntimeError('node process exited with %d' % process.returncode)
        if time.monotonic() > deadline:
            raise TimeoutError('no answer from the node within %.0f s' % timeout)
        executor.spin_once(timeout_sec=0.01)


def print_memory(log_dir):
    """Print the node's peak memory per output pose and per output byte."""
    print('| output poses | frame_id bytes | PoseArray MB | Path MB | peak before MB | '
          'peak after MB | peak B per pose | peak / largest message |')
    print('|---|---|---|---|---|---|---|---|')
    for poses, frame_length in ((1_000_001, 3), (3_000_001, 3), (200_001, 1000)):
        before, after, pose_array, path = measure_memory(poses, 'm' * frame_length, log_dir)
        print('| %d | %d | %.1f | %.1f | %.0f | %.0f | %.0f | %.2f |' % (
            poses, frame_length, pose_array / 1e6, path / 1e6, before / 1e6, after / 1e6,
            (after - before) / poses, (after - before) / max(pose_array, path)))


def print_rate(log_dir, seconds=3.0):
    """Print the sustained input rate of 10-, 100- and 1000-keyframe messages."""
    print('| keyframes | flood: served per s | published | served | dropped | lost | '
          'paced at per s | published | served | dropped | lost |')
    print('|---|---|---|---|---|---|---|---|---|---|---|')
    for count in (10, 100, 1000):
        rate, flood, paced_rate, paced = measure_rate(count, seconds, log_dir)
        print('| %d | %.0f | %s | %.0f | %s |' % (
            count, rate, ' | '.join(map(str, flood)), paced_rate, ' | '.join(map(str, paced))))


def main():
    """Measure both variants with and without trajectory_path and print a table."""
    parser = argparse.ArgumentParser(description=__doc__.split('\n\n')[0])
    parser.add_argument('--runs', type=int, default=30)
    parser.add_argument('--naive-runs', type=int, default=10)
    parser.add_argument('--keyframes', type=int, default=1000)
    parser.add_argument('--samples', type=int, default=100, help='samples per segment')
    parser.add_argument('--smoke', action='store_true',
                        help='20 keyframes, 2 runs: checks that the script runs')
    parser.add_argument('--serve', choices=('fast', 'naive'), help=argparse.SUPPRESS)
    parser.add_argument('ros_args', nargs='*', help=argparse.SUPPRESS)
    parser.add_argument('--memory', action='store_true',
                        help='peak memory per output pose instead of latency')
    parser.add_argument('--rate', action='store_true',
                        help='sustained input rate of 10-, 100- and 1000-keyframe messages')
    args = parser.parse_args()
    if args.smoke:
        args.runs, args.naive_runs, args.keyframes, args.samples = 2, 1, 20, 5
    # Run as a script from anywhere: the package is imported from this source tree.
    sys.path.insert(0, ROOT)
    if args.serve:
        serve(args.serve, args.ros_args)
        return
    if args.memory or args.rate:
        os.environ.update(ros_env.loopback_env())
        log_dir = os.path.join(ROOT, 'build', 'bench_node')
        os.makedirs(log_dir, exist_ok=True)
        if args.memory:
            print_memory(log_dir)
        if args.rate:
            print_rate(log_dir)
        return
    from msg_adapters import cdr
    from msg_adapters import Header

    os.environ.update(ros_env.loopback_env())
    positions, quat_xyzw = keyframes(args.keyframes)
    payload = cdr.numpy_to_pose_array(positions, quat_xyzw, Header(1, 0, 'map'))
    poses = (args.keyframes - 1) * args.samples + 1
    log_dir = os.path.join(ROOT, 'build', 'bench_node')
    os.makedirs(log_dir, exist_ok=True)
    print('%d keyframes -> %d poses, ROS_DOMAIN_ID=%s, medians over runs after %d warm-up'
          % (args.keyframes, poses, os.environ['ROS_DOMAIN_ID'], WARMUP_RUNS))
    print('| variant | publish_path | runs | median ms | p90 ms | min ms | naive / node |')
    print('|---|---|---|---|---|---|---|')
    for publish_path in ('false', 'true'):
        ros_args = ['-p', 'samples_per_segment:=%d' % args.samples,
                    '-p', 'publish_path:=%s' % publish_path]
        results = {}
        for variant, runs in (('fast', args.runs), ('naive', args.naive_runs)):
            results[variant] = measure(variant, ros_args, payload, poses, runs, log_dir)
        ratio = np.median(results['naive']) / np.median(results['fast'])
        for variant, label in (('fast', 'node (raw CDR + numpy)'),
                               ('naive', 'naive (message objects)')):
            times = results[variant]
            print('| %s | %s | %d | %.1f | %.1f | %.1f | %s |' % (
                label, publish_path, len(times), np.median(times),
                np.percentile(times, 90), times.min(),
                '%.1fx' % ratio if variant == 'naive' else '1.0x'))


if __name__ == '__main__':
    main()
