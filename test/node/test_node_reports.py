# Copyright 2026 ratmotion_ros developers
#
# Licensed under the Apache License, Version 2.0 (the "License").

"""The node's helpers without a process: parameter checks, diagnostics, log throttling."""

from types import SimpleNamespace

from builtin_interfaces.msg import Time
from diagnostic_msgs.msg import DiagnosticStatus
from msg_adapters import Header
from msg_adapters import stream_encoders
import numpy as np
import pytest
from ratmotion_ros.core import ESTIMATIONS
from ratmotion_ros.core import interpolate_motion
from ratmotion_ros.core import SCHEMES
from ratmotion_ros.limits import MAX_OUTPUT_BYTES
from ratmotion_ros.node.diagnostics import diagnostic_array
from ratmotion_ros.node.diagnostics import Indices
from ratmotion_ros.node.diagnostics import InputCounters
from ratmotion_ros.node.diagnostics import InputReport
from ratmotion_ros.node.node import RatMotionNode
from ratmotion_ros.node.params import check_parameters
from ratmotion_ros.node.params import DESCRIPTORS
from ratmotion_ros.node.params import MIN_PERIOD_S
from ratmotion_ros.node.params import NodeSettings
from ratmotion_ros.node.throttle import CauseThrottle
from ratmotion_ros.node.timed import timed_parameters
from ratmotion_ros.node.timed import timed_points_bound
from rclpy.parameter import Parameter
import ros_env
from scipy.spatial.transform import Rotation


def test_every_setting_has_a_descriptor_with_a_description():
    assert set(DESCRIPTORS) == set(NodeSettings.__dataclass_fields__)
    assert all(descriptor.description for descriptor in DESCRIPTORS.values())


def test_every_core_scheme_is_accepted_and_others_are_not():
    for scheme in SCHEMES:
        assert check_parameters([Parameter('scheme', value=scheme)]).successful
    result = check_parameters([Parameter('samples_per_segment', value=3),
                               Parameter('scheme', value='G2')])
    assert not result.successful
    assert result.reason == "scheme must be one of %s, got 'G2'" % ', '.join(SCHEMES)


def test_every_core_estimation_is_accepted_and_others_are_not():
    for estimation in ESTIMATIONS:
        assert check_parameters([Parameter('estimation', value=estimation)]).successful
    result = check_parameters([Parameter('estimation', value='cubic')])
    assert not result.successful
    assert result.reason == "estimation must be one of %s, got 'cubic'" % ', '.join(ESTIMATIONS)


def test_max_output_bytes_defaults_to_the_shared_limit():
    assert NodeSettings().max_output_bytes == MAX_OUTPUT_BYTES
    (bounds,) = DESCRIPTORS['max_output_bytes'].integer_range
    assert bounds.from_value <= MAX_OUTPUT_BYTES <= bounds.to_value


def test_index_lists_show_ten_and_count_the_rest():
    assert str(Indices.of([])) == ''
    assert str(Indices.of([4, 7])) == '4, 7'
    assert str(Indices.of(np.arange(10))) == '0, 1, 2, 3, 4, 5, 6, 7, 8, 9'
    many = Indices.of(np.arange(5, 150_005))
    assert (many.count, len(many.head)) == (150_000, 10)
    assert str(many) == '5, 6, 7, 8, 9, 10, 11, 12, 13, 14 ... (150000 in all)'


def test_the_level_follows_rejection_perturbation_and_fallback():
    shape = (('shape', Indices.of([2])),)
    cases = [
        (InputReport(4, segments=3), DiagnosticStatus.OK, 'served'),
        (InputReport(4, degenerate_segments=Indices.of([0, 1, 2])), DiagnosticStatus.OK,
         'served: 3 degenerate segments'),
        (InputReport(4, pause_segments=Indices.of([1])), DiagnosticStatus.OK,
         'served: 1 pause segments'),
        (InputReport(4, perturbed_knots=Indices.of([1, 2])), DiagnosticStatus.WARN,
         'served: 2 perturbed knots [1, 2]'),
        (InputReport(4, fallback_segments=shape), DiagnosticStatus.WARN,
         'served: 1 shape fallback segments [2]'),
        (InputReport(4, perturbed_knots=Indices.of([3]), fallback_segments=shape,
                     degenerate_segments=Indices.of([0])), DiagnosticStatus.WARN,
         'served: 1 perturbed knots [3]; 1 shape fallback segments [2]; 1 degenerate segments'),
        (InputReport(1, rejection='too few'), DiagnosticStatus.ERROR, 'rejected: too few'),
    ]
    for report, level, summary in cases:
        assert (report.level, report.summary) == (level, summary)


def test_a_served_report_keeps_degenerate_fallbacks_apart():
    rng = np.random.default_rng(23)
    rough = interpolate_motion(
        np.cumsum(rng.normal(size=(8, 3)), axis=0),
        Rotation.from_rotvec(np.cumsum(rng.normal(size=(8, 3)), axis=0)).as_quat(),
        estimation='quartic')
    reasons = rough.segments.fallback_reason
    assert 'shape' in reasons
    report = InputReport.served(8, rough, 71, 2.5)
    assert report.fallback_segments == (('shape', Indices.of(np.flatnonzero(reasons == 'shape'))),)
    assert report.perturbed_knots == Indices.of(rough.report.perturbed_knots)
    assert (report.segments, report.output_poses, report.level) == (7, 71, DiagnosticStatus.WARN)
    steps = np.arange(6.0)
    flat = interpolate_motion(np.c_[steps, np.sin(steps), 0 * steps],
                              Rotation.from_euler('z', steps[:, None] / 3).as_quat())
    report = InputReport.served(6, flat, 51, 1.0)
    assert report.degenerate_segments == Indices.of(np.arange(5))
    assert (report.fallback_segments, report.level) == ((), DiagnosticStatus.OK)


def test_a_robot_standing_still_is_served_at_level_ok():
    positions = np.array([[0.0, 0, 0], [1, 0, 0], [1, 0, 0], [1, 0, 0], [2, 1, 0], [3, 1, 1]])
    quat_xyzw = Rotation.from_rotvec([[0, 0, 0], [0, 0, 0.5], [0, 0, 0.5], [0, 0, 0.5],
                                      [0.2, 0, 1], [0.3, 0.1, 1.5]]).as_quat()
    motion = interpolate_motion(positions, quat_xyzw)
    reasons = motion.segments.fallback_reason
    report = InputReport.served(6, motion, 101, 1.0)
    assert report.pause_segments == Indices.of(np.flatnonzero(reasons == 'pause'))
    assert report.pause_segments.count >= 2
    assert 'pause' not in dict(report.fallback_segments)
    assert report.level == DiagnosticStatus.OK
    assert report.values()['pause segments'] == str(report.pause_segments)


def _values(status):
    return {item.key: item.value for item in status.values}


def test_a_topic_status_carries_its_counters_and_the_last_outcome():
    counters = InputCounters('keyframes_path')
    status = counters.status('ratmotion: keyframes_path', '/ratmotion', 10.0)
    assert (status.level, status.message) == (DiagnosticStatus.OK, 'waiting for input')
    assert _values(status) == {'topic': 'keyframes_path', 'last input': 'none yet',
                               'last input age s': '', 'served': '0', 'rejected': '0',
                               'lost': '0', 'dropped': '0'}
    counters.record(InputReport(5, segments=4, output_poses=81,
                                perturbed_knots=Indices.of([2]), warnings=('a', 'b'),
                                warning_count=12, processing_ms=1.25), 10.0)
    counters.record(InputReport(0, rejection='truncated'), 11.0)
    counters.record(InputReport(3, segments=2, output_poses=41), 12.0)
    status = counters.status('ratmotion: keyframes_path', '/ratmotion', 14.5)
    assert (status.level, status.name, status.hardware_id, status.message) == (
        DiagnosticStatus.OK, 'ratmotion: keyframes_path', '/ratmotion', 'served')
    values = _values(status)
    assert (values['served'], values['rejected'], values['last input age s']) == ('2', '1', '2.5')
    counters.record(InputReport(5, perturbed_knots=Indices.of([2]), warnings=('a', 'b'),
                                warning_count=12, processing_ms=1.25), 15.0)
    values = _values(counters.status('n', 'h', 15.0))
    assert values['perturbed knots'] == '2'
    assert values['warnings'] == 'a | b ... (12 in all)'
    assert values['processing time ms'] == '1.250'


def test_sequence_gaps_count_as_dropped_while_one_publisher_is_matched():
    counters = InputCounters('keyframes')
    counters.note_sequence(7, 1)
    counters.note_sequence(8, 1)
    assert counters.dropped == 0
    counters.note_sequence(20, 1)
    assert counters.dropped == 11
    # Two publishers: their numbers interleave, and no gap is counted.
    counters.note_sequence(3, 2)
    counters.note_sequence(25, 2)
    assert counters.dropped == 11
    # A number that does not increase is a new publisher: it starts over.
    counters.note_sequence(1, 1)
    counters.note_sequence(2, 1)
    counters.note_sequence(None, 1)
    counters.note_sequence(4, 1)
    assert counters.dropped == 12


def test_the_diagnostic_array_carries_every_status():
    statuses = [InputCounters(topic).status('ratmotion: ' + topic, '/ratmotion', 0.0)
                for topic in ('keyframes', 'keyframes_path')]
    array = diagnostic_array(statuses, Time(sec=3, nanosec=4))
    assert (array.header.stamp.sec, array.header.stamp.nanosec) == (3, 4)
    assert [status.name for status in array.status] == ['ratmotion: keyframes',
                                                        'ratmotion: keyframes_path']


class FakeClock:
    """A settable clock for the throttle."""

    def __init__(self):
        self.now = 0.0

    def __call__(self):
        return self.now


def test_the_throttle_admits_each_cause_once_per_period_and_counts_the_rest():
    clock = FakeClock()
    throttle = CauseThrottle(5.0, clock)
    assert throttle.admit('nan') == 0
    assert throttle.admit('zero') == 0
    assert throttle.admit('nan') is None
    clock.now = 4.9
    assert throttle.admit('nan') is None
    assert throttle.admit('zero') is None
    clock.now = 5.0
    assert throttle.admit('nan') == 2
    assert throttle.admit('zero') == 1
    assert throttle.admit('nan') is None


@pytest.fixture
def node_in_process():
    """Create a RatMotionNode in the test process (never spun), on its own context."""
    context = ros_env.init_rclpy()
    node = RatMotionNode(context=context)
    yield node
    node.destroy_node()
    context.try_shutdown()


def test_messages_the_middleware_reports_lost_are_counted(node_in_process):
    # Fast DDS raises the event only for messages that never reached the subscription, which
    # a test on one machine cannot provoke: the callback is called as the executor would.
    node_in_process._on_lost('keyframes_path', SimpleNamespace(total_count=3,
                                                               total_count_change=3))
    counters = node_in_process._inputs
    assert (counters['keyframes_path'].lost, counters['keyframes'].lost) == (3, 0)
    values = _values(counters['keyframes_path'].status('n', 'h', 0.0))
    assert values['lost'] == '3'


@pytest.mark.parametrize('name', ['sample_period', 'keyframe_interval'])
def test_periods_must_be_finite_and_at_least_a_microsecond(name):
    for value in (MIN_PERIOD_S, 0.01, 1e9):
        assert check_parameters([Parameter(name, value=value)]).successful
    for value in (0.0, -1.0, MIN_PERIOD_S / 2, float('inf'), float('nan')):
        result = check_parameters([Parameter(name, value=value)])
        assert not result.successful
        assert result.reason == '%s must be a finite number of seconds >= 1e-06, got %r' % (
            name, value)


def test_child_frame_must_not_be_empty():
    assert check_parameters([Parameter('child_frame', value='tool0')]).successful
    result = check_parameters([Parameter('child_frame', value='')])
    assert not result.successful
    assert result.reason == 'child_frame must not be empty'


@pytest.mark.parametrize('span, period', [(0.3, 0.1), (1.0, 0.1), (4.0, 0.01), (3.25, 0.01),
                                          (0.005, 0.01), (2.0, 1e9), (1.0, 0.3)])
def test_timed_parameters_are_a_grid_ending_at_the_span(span, period):
    u = timed_parameters(span, period)
    assert u[0] == 0.0 and u[-1] == span
    assert len(u) <= timed_points_bound(span, period)
    np.testing.assert_allclose(u[:-1], np.arange(len(u) - 1) * period, rtol=0, atol=0)
    # The step before the end is more than a rounding error, and at most a period.
    assert 1e-9 * period < span - u[-2] <= period * (1 + 1e-12)


@pytest.mark.parametrize('count', [0, 1, 2, 7])
@pytest.mark.parametrize('frame_id', ['', 'map', 'f' * 13])
@pytest.mark.parametrize('joint_names', [['base_link'], ['a', 'bcdef'], []])
def test_the_timed_size_is_the_encoded_size(count, frame_id, joint_names):
    header = Header(1, 2, frame_id)
    zeros = np.zeros((count, len(joint_names), 3))
    data = stream_encoders.numpy_to_multi_dof_joint_trajectory(
        np.arange(count), zeros, np.zeros((count, len(joint_names), 4)),
        linear_velocities=zeros, angular_velocities=zeros, linear_accelerations=zeros,
        angular_accelerations=zeros, joint_names=joint_names, header=header)
    assert stream_encoders.multi_dof_joint_trajectory_size(count, joint_names, header) == len(data)
