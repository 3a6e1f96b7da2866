"""The ``ratmotion`` node: answers each keyframe message with the densely sampled G2 motion."""

import re
import time

from diagnostic_msgs.msg import DiagnosticArray
from geometry_msgs.msg import PoseArray
from msg_adapters import AdapterError
from msg_adapters import cdr
from msg_adapters.stamps import relative_seconds
from msg_adapters.stamps import stamps_after
from nav_msgs.msg import Path
import numpy as np
import rclpy
from rclpy.executors import ExternalShutdownException
from rclpy.node import Node
from rclpy.qos import DurabilityPolicy
from rclpy.qos import QoSProfile
from rclpy.qos import ReliabilityPolicy

from .diagnostics import diagnostic_array
from .diagnostics import InputReport
from .params import check_parameters
from .params import declare_node_parameters
from .params import settings_of
from .throttle import CauseThrottle
from ..core import interpolate_motion
from ..core import MotionInputError
from ..core import sample_count
from ..core.warm_up import warm_up

INPUT_DEPTH = 10
LOG_PERIOD_S = 5.0
NUMBER = re.compile(r'[-+]?\d[\d.]*(?:e[-+]?\d+)?')


class RatMotionNode(Node):
    """Subscribe keyframes, publish the motion through them as ``trajectory``."""

    def __init__(self):
        super().__init__('ratmotion')
        # Registered before declaring, so that a bad value in a parameter file fails start-up.
        self.add_on_set_parameters_callback(check_parameters)
        self._settings = declare_node_parameters(self)
        self.add_post_set_parameters_callback(self._apply_parameters)
        self._throttle = CauseThrottle(LOG_PERIOD_S)
        self._latched = (None, None)
        self._trajectory_pub = None
        self._path_pub = None
        self._create_trajectory_publisher()
        self._create_path_publisher()
        self._diagnostics_pub = self.create_publisher(DiagnosticArray, '/diagnostics', 10)
        # Compiled (once per install, saying so) or loaded from numba's cache before the first
        # keyframe message can arrive.
        warm_up(self.get_logger().info)
        self.create_subscription(
            PoseArray, 'keyframes', self._on_keyframes, INPUT_DEPTH, raw=True)
        self.create_subscription(
            Path, 'keyframes_path', self._on_keyframes_path, INPUT_DEPTH, raw=True)
        self.get_logger().info('serving keyframes: %s' % (self._settings,))

    def _output_qos(self):
        return QoSProfile(depth=self._settings.qos_depth,
                          reliability=ReliabilityPolicy.RELIABLE,
                          durability=DurabilityPolicy.TRANSIENT_LOCAL)

    # A new publisher starts with an empty history: the last output is republished on it so
    # that late subscribers still get it.

    def _create_trajectory_publisher(self):
        if self._trajectory_pub is not None:
            self.destroy_publisher(self._trajectory_pub)
        self._trajectory_pub = self.create_publisher(PoseArray, 'trajectory', self._output_qos())
        if self._latched[0] is not None:
            self._trajectory_pub.publish(self._latched[0])

    def _create_path_publisher(self):
        if self._path_pub is not None:
            self.destroy_publisher(self._path_pub)
            self._path_pub = None
        if self._settings.publish_path:
            self._path_pub = self.create_publisher(Path, 'trajectory_path', self._output_qos())
            if self._latched[1] is not None:
                self._path_pub.publish(self._latched[1])

    def _apply_parameters(self, parameters):
        old, self._settings = self._settings, settings_of(self)
        if old.qos_depth != self._settings.qos_depth:
            self._create_trajectory_publisher()
        if (old.qos_depth, old.publish_path) != (self._settings.qos_depth,
                                                 self._settings.publish_path):
            self._create_path_publisher()

    def _on_keyframes(self, raw):
        start = time.perf_counter()
        try:
            keyframes = cdr.pose_array_to_numpy(raw)
        except AdapterError as error:
            self._reject(InputReport('keyframes', 0), 'undecodable', str(error), start)
            return
        self._serve('keyframes', keyframes.header, keyframes.positions, keyframes.quat_xyzw,
                    None, start)

    def _on_keyframes_path(self, raw):
        start = time.perf_counter()
        try:
            keyframes = cdr.path_to_numpy(raw)
        except AdapterError as error:
            self._reject(InputReport('keyframes_path', 0), 'undecodable', str(error), start)
            return
        self._serve('keyframes_path', keyframes.header, keyframes.positions,
                    keyframes.quat_xyzw, keyframes.stamps_ns, start)

    def _serve(self, topic, header, positions, quat_xyzw, stamps_ns, start):
        settings = self._settings
        count = len(positions)
        report = InputReport(topic, count)
        poses = sample_count(count, settings.samples_per_segment, settings.scheme)
        if poses > settings.max_output_poses:
            self._reject(report, 'too_many_poses',
                         '%d keyframes at samples_per_segment=%d give %d poses, more than '
                         'max_output_poses=%d' % (count, settings.samples_per_segment, poses,
                                                  settings.max_output_poses), start)
            return
        times = None if stamps_ns is None else relative_seconds(stamps_ns)
        try:
            motion = interpolate_motion(positions, quat_xyzw, times=times,
                                        scheme=settings.scheme)
        except MotionInputError as error:
            # Indices and values vary within one cause; masking them keys the throttle by cause.
            self._reject(report, NUMBER.sub('#', str(error)), str(error), start)
            return
        u, samples, samples_quat = motion.sample(settings.samples_per_segment)
        trajectory = cdr.numpy_to_pose_array(samples, samples_quat, header)
        self._trajectory_pub.publish(trajectory)
        path = None
        if self._path_pub is not None:
            if stamps_ns is None:
                stamps = np.full(len(u), header.stamp_ns, dtype=np.int64)
            else:
                stamps = stamps_after(stamps_ns[0], u)
            path = cdr.numpy_to_path(samples, samples_quat, stamps, header)
            self._path_pub.publish(path)
        self._latched = (trajectory, path)
        perturbed = tuple(motion.report.perturbed_knots.tolist())
        fallback = tuple(motion.report.fallback_segments.tolist())
        self._publish_diagnostics(InputReport(
            topic, count, segments=len(motion.segments), output_poses=len(u),
            perturbed_knots=perturbed, fallback_segments=fallback,
            warnings=motion.report.warnings,
            processing_ms=(time.perf_counter() - start) * 1e3))
        if perturbed or fallback:
            text = self._throttled(
                'adjusted', 'served %d keyframes from %s with %d perturbed knots %s and %d '
                'fallback segments %s' % (count, topic, len(perturbed), _head(perturbed),
                                          len(fallback), _head(fallback)))
            if text:
                self.get_logger().warning(text)

    def _reject(self, report, cause, reason, start):
        # Keyed by topic too: two producers with the same fault are two problems to see.
        text = self._throttled((report.topic, cause),
                               'rejected input on %s: %s' % (report.topic, reason))
        if text:
            self.get_logger().error(text)
        self._publish_diagnostics(InputReport(
            report.topic, report.keyframes, rejection=reason,
            processing_ms=(time.perf_counter() - start) * 1e3))

    def _throttled(self, cause, text):
        # rclpy fixes the severity per call site, so the callers log what this returns.
        suppressed = self._throttle.admit(cause)
        if suppressed is None:
            return None
        if suppressed:
            text += ' (%d similar suppressed since the last report)' % suppressed
        return text

    def _publish_diagnostics(self, report):
        self._diagnostics_pub.publish(diagnostic_array(
            report, '%s: keyframes' % self.get_name(), self.get_fully_qualified_name(),
            self.get_clock().now().to_msg()))


def _head(values, shown=10):
    """Format the first ``shown`` values of a tuple, so that log lines stay short."""
    return '[%s%s]' % (', '.join(map(str, values[:shown])), ', ...' if len(values) > shown else '')


def main(args=None):
    """Run the node until Ctrl-C or an external shutdown."""
    rclpy.init(args=args)
    node = RatMotionNode()
    try:
        rclpy.spin(node)
    except (KeyboardInterrupt, ExternalShutdownException):
        pass
    finally:
        node.destroy_node()
        rclpy.try_shutdown()
