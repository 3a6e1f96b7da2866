"""The ``ratmotion`` node: answers each keyframe message with the densely sampled G2 motion."""

import functools
import time

from diagnostic_msgs.msg import DiagnosticArray
from diagnostic_msgs.msg import DiagnosticStatus
from geometry_msgs.msg import PoseArray
from nav_msgs.msg import Path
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

from .answer import answer
from .diagnostics import diagnostic_array
from .diagnostics import InputCounters
from .diagnostics import InputReport
from .params import check_parameters
from .params import declare_node_parameters
from .params import settings_of
from .signals import ExecutorWaker
from .signals import handle_stop_signals
from .throttle import CauseThrottle
from ..core.warm_up import warm_up
from ..keyframe_messages import PATH
from ..keyframe_messages import POSE_ARRAY

# Reliable and volatile, the newest 10 kept: under a burst faster than the node serves, older
# unread messages are replaced, and counted as dropped.
INPUT_QOS = QoSProfile(history=HistoryPolicy.KEEP_LAST, depth=10,
                       reliability=ReliabilityPolicy.RELIABLE,
                       durability=DurabilityPolicy.VOLATILE)
# Input topic -> (message class, its type name for the keyframe rules).
INPUTS = {
    'keyframes': (PoseArray, POSE_ARRAY),
    'keyframes_path': (Path, PATH),
}
DIAGNOSTICS_PERIOD_S = 1.0
LOG_PERIOD_S = 5.0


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
            for topic, (msg_type, _) in INPUTS.items()}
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
        out = answer(INPUTS[topic][1], raw, self._settings, self._path_pub is not None,
                     self._timed_pub is not None, functools.partial(self._serving, topic))
        if out.cause:
            return self._reject(topic, out.keyframes, out.cause, out.reason, start)
        self.get_logger().debug('publishing %d poses' % out.output_poses)
        self._trajectory_pub.publish(out.trajectory)
        for publisher, data in ((self._path_pub, out.path), (self._timed_pub, out.timed)):
            if data is not None:
                publisher.publish(data)
        self._latched = (out.trajectory, out.path, out.timed)
        report = InputReport.served(out.keyframes, out.motion, out.output_poses,
                                    (time.perf_counter() - start) * 1e3)
        if report.level == DiagnosticStatus.WARN:
            text = self._throttled('adjusted', 'served %d keyframes from %s with %s' % (
                out.keyframes, topic, '; '.join(report.adjustments())))
            if text:
                self.get_logger().warning(text)
        return report

    def _serving(self, topic, keyframes):
        self.get_logger().debug('serving %d keyframes from %s' % (keyframes, topic))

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
