"""The ``ratmotion`` node: answers each keyframe message with the densely sampled G2 motion."""

import functools
import re
import time

from diagnostic_msgs.msg import DiagnosticArray
from diagnostic_msgs.msg import DiagnosticStatus
from geometry_msgs.msg import PoseArray
from msg_adapters import AdapterError
from msg_adapters import cdr
from msg_adapters import cdr_streams
from msg_adapters.stamps import INT32_MAX
from msg_adapters.stamps import relative_seconds
from msg_adapters.stamps import stamps_after
from nav_msgs.msg import Path
import numpy as np
import rclpy
from rclpy.event_handler import SubscriptionEventCallbacks
from rclpy.exceptions import ParameterException
from rclpy.executors import ExternalShutdownException
from rclpy.node import Node
from rclpy.qos import DurabilityPolicy
from rclpy.qos import HistoryPolicy
from rclpy.qos import QoSProfile
from rclpy.qos import ReliabilityPolicy
from rclpy.signals import SignalHandlerOptions
from trajectory_msgs.msg import MultiDOFJointTrajectory

from .diagnostics import diagnostic_array
from .diagnostics import InputCounters
from .diagnostics import InputReport
from .params import check_parameters
from .params import declare_node_parameters
from .params import settings_of
from .signals import ExecutorWaker
from .signals import handle_stop_signals
from .throttle import CauseThrottle
from .timed import timed_points_bound
from .timed import timed_trajectory
from ..core import interpolate_motion
from ..core import MotionInputError
from ..core import sample_count
from ..core.warm_up import warm_up

# Reliable and volatile, the newest 10 kept: under a burst faster than the node serves, older
# unread messages are replaced, and counted as dropped.
INPUT_QOS = QoSProfile(history=HistoryPolicy.KEEP_LAST, depth=10,
                       reliability=ReliabilityPolicy.RELIABLE,
                       durability=DurabilityPolicy.VOLATILE)
# Input topic -> (message type, decoder, whether the poses' stamps are the knots).
INPUTS = {
    'keyframes': (PoseArray, cdr.pose_array_to_numpy, False),
    'keyframes_path': (Path, cdr.path_to_numpy, True),
}
DIAGNOSTICS_PERIOD_S = 1.0
LOG_PERIOD_S = 5.0
NUMBER = re.compile(r'[-+]?\d[\d.]*(?:e[-+]?\d+)?')


class RatMotionNode(Node):
    """
    Subscribe keyframes, publish the motion through them as ``trajectory`` and in time.

    :param context: rclpy context of the node; the default context if None.
    """

    def __init__(self, context=None):
        super().__init__('ratmotion', context=context)
        # Registered before declaring, so that a bad value in a parameter file fails start-up.
        self.add_on_set_parameters_callback(check_parameters)
        self._settings = declare_node_parameters(self)
        self.add_post_set_parameters_callback(self._apply_parameters)
        self._throttle = CauseThrottle(LOG_PERIOD_S)
        self._latched = (None, None, None)
        self._trajectory_pub = None
        self._path_pub = None
        self._timed_pub = None
        self._create_trajectory_publisher()
        self._create_path_publisher()
        self._create_timed_publisher()
        self._diagnostics_pub = self.create_publisher(DiagnosticArray, '/diagnostics', 10)
        self._inputs = {topic: InputCounters(topic) for topic in INPUTS}
        # Compiled (once per install, saying so) or loaded from numba's cache before the first
        # keyframe message can arrive.
        warm_up(self.get_logger().info)
        self._input_subscriptions = {
            topic: self.create_subscription(
                msg_type, topic, functools.partial(self._on_input, topic), INPUT_QOS, raw=True,
                event_callbacks=SubscriptionEventCallbacks(
                    message_lost=functools.partial(self._on_lost, topic)))
            for topic, (msg_type, _, _) in INPUTS.items()}
        self.create_timer(DIAGNOSTICS_PERIOD_S, self._publish_diagnostics)
        self._publish_diagnostics()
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

    def _create_timed_publisher(self):
        if self._timed_pub is not None:
            self.destroy_publisher(self._timed_pub)
            self._timed_pub = None
        if self._settings.publish_timed:
            self._timed_pub = self.create_publisher(
                MultiDOFJointTrajectory, 'trajectory_timed', self._output_qos())
            if self._latched[2] is not None:
                self._timed_pub.publish(self._latched[2])

    def _apply_parameters(self, parameters):
        old, self._settings = self._settings, settings_of(self)
        if old.qos_depth != self._settings.qos_depth:
            self._create_trajectory_publisher()
        if (old.qos_depth, old.publish_path) != (self._settings.qos_depth,
                                                 self._settings.publish_path):
            self._create_path_publisher()
        if (old.qos_depth, old.publish_timed) != (self._settings.qos_depth,
                                                  self._settings.publish_timed):
            self._create_timed_publisher()

    def _on_input(self, topic, raw, info):
        start = time.perf_counter()
        counters = self._inputs[topic]
        dropped = counters.dropped
        counters.note_sequence(info.get('publication_sequence_number'),
                               self._input_subscriptions[topic].get_publisher_count())
        if counters.dropped > dropped:
            text = self._throttled(
                ('dropped', topic),
                '%d messages on %s were replaced unread in the input history (depth %d): '
                'they came faster than the node serves them' % (
                    counters.dropped - dropped, topic, INPUT_QOS.depth))
            if text:
                self.get_logger().warning(text)
        counters.record(self._serve(topic, raw, start), time.monotonic())
        # The timer republishes every topic's status; an input updates its own at once.
        self._publish_diagnostics((topic,))

    def _on_lost(self, topic, status):
        self._inputs[topic].lost = status.total_count
        text = self._throttled(('lost', topic), 'the middleware lost %d messages on %s' % (
            status.total_count_change, topic))
        if text:
            self.get_logger().warning(text)

    def _serve(self, topic, raw, start):
        """Answer one input message; return its :class:`InputReport`."""
        _, decode, timed = INPUTS[topic]
        try:
            keyframes = decode(raw)
        except AdapterError as error:
            # Offsets and lengths vary within one cause; masking them keys the throttle by it.
            return self._reject(topic, 0, NUMBER.sub('#', str(error)), str(error), start)
        count = len(keyframes.positions)
        header = keyframes.header
        self.get_logger().debug('serving %d keyframes from %s' % (count, topic))
        settings = self._settings
        stamps_ns = keyframes.stamps_ns if timed else None
        times = None if stamps_ns is None else relative_seconds(stamps_ns)
        timed_pub = self._timed_pub
        if timed_pub is not None and times is None:
            # PoseArray keyframes carry no stamps: they are keyframe_interval seconds apart.
            times = np.arange(count) * settings.keyframe_interval
        # Times that do not increase are the core's to reject: they have no timed output.
        span = None if timed_pub is None or count < 2 or times[-1] <= 0 else float(times[-1])
        limit = self._output_limit(count, header, span, settings)
        if limit:
            return self._reject(topic, count, limit[0], limit[1], start)
        try:
            motion = interpolate_motion(keyframes.positions, keyframes.quat_xyzw, times=times,
                                        scheme=settings.scheme,
                                        estimation=settings.estimation)
        except MotionInputError as error:
            return self._reject(topic, count, NUMBER.sub('#', str(error)), str(error), start)
        u, samples, samples_quat = motion.sample(settings.samples_per_segment)
        # Every output is encoded before any is published: an input whose output cannot be
        # encoded publishes nothing.
        try:
            trajectory = cdr.numpy_to_pose_array(samples, samples_quat, header)
            path = None
            if self._path_pub is not None:
                if stamps_ns is None:
                    stamps = np.full(len(u), header.stamp_ns, dtype=np.int64)
                else:
                    stamps = stamps_after(stamps_ns[0], u)
                path = cdr.numpy_to_path(samples, samples_quat, stamps, header)
            timed_output = None
            if timed_pub is not None:
                timed_output = timed_trajectory(motion, header, settings)
        except AdapterError as error:
            return self._reject(topic, count, 'unencodable',
                                'the trajectory of %d poses cannot be encoded: %s'
                                % (len(u), error), start)
        self.get_logger().debug('publishing %d poses' % len(u))
        self._trajectory_pub.publish(trajectory)
        if path is not None:
            self._path_pub.publish(path)
        if timed_output is not None:
            timed_pub.publish(timed_output)
        self._latched = (trajectory, path, timed_output)
        report = InputReport.served(count, motion, len(u), (time.perf_counter() - start) * 1e3)
        if report.level == DiagnosticStatus.WARN:
            text = self._throttled('adjusted', 'served %d keyframes from %s with %s' % (
                count, topic, '; '.join(report.adjustments())))
            if text:
                self.get_logger().warning(text)
        return report

    def _output_limit(self, count, header, span, settings):
        """
        Return ``(cause, reason)`` if an output would pass a limit, else None.

        ``span`` is the seconds the timed output covers, None if it is not published.
        """
        if count < 2:
            return None
        frame_id = header.frame_id
        poses = sample_count(count, settings.samples_per_segment, settings.scheme)
        if poses > settings.max_output_poses:
            return 'too_many_poses', (
                '%d keyframes at samples_per_segment=%d give %d poses, more than '
                'max_output_poses=%d' % (count, settings.samples_per_segment, poses,
                                         settings.max_output_poses))
        sizes = {'trajectory': (poses, cdr.pose_array_size(poses, frame_id))}
        if self._path_pub is not None:
            sizes['trajectory_path'] = (poses, cdr.path_size(poses, frame_id))
        if span is not None:
            # time_from_start is a builtin_interfaces/Duration: int32 seconds.
            if not span < INT32_MAX + 1:
                return 'unencodable', (
                    'the trajectory_timed message cannot be encoded: its time_from_start would '
                    'reach %.9g s; a Duration holds less than %d s' % (span, INT32_MAX + 1))
            points = timed_points_bound(span, settings.sample_period)
            if points > settings.max_output_poses:
                return 'too_many_poses', (
                    '%.9g s at sample_period=%g give up to %d timed points, more than '
                    'max_output_poses=%d' % (span, settings.sample_period, points,
                                             settings.max_output_poses))
            sizes['trajectory_timed'] = (points, cdr_streams.multi_dof_joint_trajectory_size(
                points, [settings.child_frame], header))
        for output, (poses, size) in sizes.items():
            if size > settings.max_output_bytes:
                return 'too_many_bytes', (
                    'the %s message of %d poses (frame_id of %d bytes) would be %d bytes, more '
                    'than max_output_bytes=%d' % (output, poses, len(frame_id.encode('utf-8')),
                                                  size, settings.max_output_bytes))
        return None

    def _reject(self, topic, keyframes, cause, reason, start):
        # Keyed by topic too: two producers with the same fault are two problems to see.
        text = self._throttled((topic, cause), 'rejected input on %s: %s' % (topic, reason))
        if text:
            self.get_logger().error(text)
        return InputReport(keyframes, rejection=reason,
                           processing_ms=(time.perf_counter() - start) * 1e3)

    def _throttled(self, cause, text):
        # rclpy fixes the severity per call site, so the callers log what this returns.
        suppressed = self._throttle.admit(cause)
        if suppressed is None:
            return None
        if suppressed:
            text += ' (%d similar suppressed since the last report)' % suppressed
        return text

    def _publish_diagnostics(self, topics=tuple(INPUTS)):
        now = time.monotonic()
        statuses = [self._inputs[topic].status('%s: %s' % (self.get_name(), topic),
                                               self.get_fully_qualified_name(), now)
                    for topic in topics]
        self._diagnostics_pub.publish(diagnostic_array(statuses, self.get_clock().now().to_msg()))


def main(args=None):
    """Run the node until SIGINT, SIGTERM or an external shutdown, all of which exit 0."""
    handle_stop_signals()
    node = waker = None
    try:
        rclpy.init(args=args, signal_handler_options=SignalHandlerOptions.NO)
        node = RatMotionNode()
        waker = ExecutorWaker(node)
        rclpy.spin(node)
    except (KeyboardInterrupt, ExternalShutdownException):
        pass
    except ParameterException as error:
        rclpy.logging.get_logger('ratmotion').fatal('cannot start: %s' % error)
        return 1
    finally:
        if waker is not None:
            waker.close()
        if node is not None:
            node.destroy_node()
        rclpy.try_shutdown()
    return 0
