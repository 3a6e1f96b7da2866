# Copyright 2026 ratmotion_ros developers
#
# Licensed under the Apache License, Version 2.0 (the "License").

"""The node's helpers without a process: parameter checks, diagnostics, log throttling."""

from builtin_interfaces.msg import Time
from diagnostic_msgs.msg import DiagnosticStatus
from ratmotion_ros.core import SCHEMES
from ratmotion_ros.node.diagnostics import diagnostic_array
from ratmotion_ros.node.diagnostics import InputReport
from ratmotion_ros.node.params import check_parameters
from ratmotion_ros.node.params import DESCRIPTORS
from ratmotion_ros.node.params import NodeSettings
from ratmotion_ros.node.throttle import CauseThrottle
from rclpy.parameter import Parameter


def test_every_setting_has_a_descriptor_with_a_description():
    assert set(DESCRIPTORS) == set(NodeSettings.__dataclass_fields__)
    assert all(descriptor.description for descriptor in DESCRIPTORS.values())


def test_every_core_scheme_is_accepted_and_others_are_not():
    for scheme in SCHEMES:
        assert check_parameters([Parameter('scheme', value=scheme)]).successful
    result = check_parameters([Parameter('samples_per_segment', value=3),
                               Parameter('scheme', value='G2')])
    assert not result.successful
    assert "scheme 'G2'" in result.reason


def test_the_level_follows_rejection_perturbation_and_fallback():
    cases = [
        (InputReport('keyframes', 4, segments=3), DiagnosticStatus.OK, 'ok'),
        (InputReport('keyframes', 4, perturbed_knots=(1, 2)), DiagnosticStatus.WARN,
         'perturbed knots 1, 2'),
        (InputReport('keyframes', 4, fallback_segments=(0,)), DiagnosticStatus.WARN,
         'fallback segments 0'),
        (InputReport('keyframes', 4, perturbed_knots=(3,), fallback_segments=(2,)),
         DiagnosticStatus.WARN, 'perturbed knots 3; fallback segments 2'),
        (InputReport('keyframes', 1, rejection='too few'), DiagnosticStatus.ERROR,
         'rejected: too few'),
    ]
    for report, level, summary in cases:
        assert (report.level, report.summary) == (level, summary)


def test_the_diagnostic_array_carries_every_value():
    report = InputReport('keyframes_path', 5, segments=4, output_poses=81,
                         perturbed_knots=(2,), warnings=('a', 'b'), processing_ms=1.25)
    array = diagnostic_array(report, 'ratmotion: keyframes', '/ratmotion', Time(sec=3, nanosec=4))
    assert (array.header.stamp.sec, array.header.stamp.nanosec) == (3, 4)
    (status,) = array.status
    values = {item.key: item.value for item in status.values}
    assert (status.level, status.name, status.hardware_id) == (
        DiagnosticStatus.WARN, 'ratmotion: keyframes', '/ratmotion')
    assert values == {'topic': 'keyframes_path', 'keyframes': '5', 'segments': '4',
                      'output poses': '81', 'perturbed knots': '2', 'fallback segments': '',
                      'warnings': 'a | b', 'processing time ms': '1.250'}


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
