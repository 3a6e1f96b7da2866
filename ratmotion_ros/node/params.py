"""Parameters of the ratmotion node: descriptors, declaration and validation."""

from dataclasses import dataclass
import math

from rcl_interfaces.msg import IntegerRange
from rcl_interfaces.msg import ParameterDescriptor
from rcl_interfaces.msg import ParameterType
from rcl_interfaces.msg import SetParametersResult

from ..core import ESTIMATIONS
from ..core import SCHEMES
from ..limits import MAX_OUTPUT_BYTES

# Upper ends of the ranges: what one parameter change can make the node allocate, set from
# the measured peak memory per output pose and per output byte (doc/design-notes.md, Node).
MAX_OUTPUT_POSES_LIMIT = 20_000_000
MAX_OUTPUT_BYTES_LIMIT = 2 ** 30
# Shortest sample_period and keyframe_interval: output times are whole nanoseconds.
MIN_PERIOD_S = 1e-6


@dataclass(frozen=True)
class NodeSettings:
    """
    Values of the node's parameters that one input is served with.

    Attributes
    ----------
    scheme : str
        Interpolation scheme passed to the core, one of ``SCHEMES``.
    estimation : str
        How the core estimates the keyframes' derivatives, one of ``ESTIMATIONS``.
    samples_per_segment : int
        Samples per segment of the output trajectory.
    publish_path : bool
        Whether ``trajectory_path`` is published as well.
    qos_depth : int
        History depth of the reliable, transient-local output topics.
    max_output_poses : int
        Largest trajectory the node builds; larger inputs are rejected before computing.
    max_output_bytes : int
        Largest encoded output message (a Path repeats the frame id in every pose); larger
        outputs are rejected before computing.
    publish_timed : bool
        Whether ``trajectory_timed`` is published as well.
    sample_period : float
        Seconds between the points of ``trajectory_timed``.
    keyframe_interval : float
        Seconds between consecutive PoseArray keyframes, which carry no stamps.
    child_frame : str
        The joint name of ``trajectory_timed``: the frame that moves.

    """

    scheme: str = 'g2'
    estimation: str = 'auto'
    samples_per_segment: int = 20
    publish_path: bool = True
    qos_depth: int = 1
    max_output_poses: int = 3_000_000
    max_output_bytes: int = MAX_OUTPUT_BYTES
    publish_timed: bool = True
    sample_period: float = 0.01
    keyframe_interval: float = 1.0
    child_frame: str = 'base_link'


def _integer(description, low, high):
    return ParameterDescriptor(
        type=ParameterType.PARAMETER_INTEGER, description=description,
        integer_range=[IntegerRange(from_value=low, to_value=high, step=1)])


DESCRIPTORS = {
    'scheme': ParameterDescriptor(
        type=ParameterType.PARAMETER_STRING,
        description='Interpolation scheme of the output motion.',
        additional_constraints='One of: ' + ', '.join(SCHEMES) + '.'),
    'estimation': ParameterDescriptor(
        type=ParameterType.PARAMETER_STRING,
        description='Derivatives of the keyframes: local quartic fits (exact, smooth keyframes),'
                    ' C2 splines (recorded, noisy keyframes), or auto (chosen per input).',
        additional_constraints='One of: ' + ', '.join(ESTIMATIONS) + '.'),
    'samples_per_segment': _integer(
        'Samples per segment; the trajectory has N * S + 1 poses (g1: 2N * S + 1) for N + 1 '
        'keyframes and passes through every keyframe.', 1, 1_000_000),
    'publish_path': ParameterDescriptor(
        type=ParameterType.PARAMETER_BOOL,
        description='Also publish trajectory_path (nav_msgs/Path) for RViz.'),
    'qos_depth': _integer(
        'History depth of the reliable, transient-local output topics; a change recreates the '
        'publishers and republishes the last trajectory.', 1, 1000),
    'max_output_poses': _integer(
        'Inputs whose trajectory, or trajectory_timed, would have more poses are rejected '
        'before computing (protects memory).', 2, MAX_OUTPUT_POSES_LIMIT),
    'max_output_bytes': _integer(
        'Inputs whose trajectory, trajectory_path or trajectory_timed message would be larger, '
        'in encoded bytes (a Path repeats the frame_id in every pose), are rejected before '
        'computing.',
        1024, MAX_OUTPUT_BYTES_LIMIT),
    'publish_timed': ParameterDescriptor(
        type=ParameterType.PARAMETER_BOOL,
        description='Also publish trajectory_timed (trajectory_msgs/MultiDOFJointTrajectory): '
                    'poses, velocities and accelerations uniform in time.'),
    'sample_period': ParameterDescriptor(
        type=ParameterType.PARAMETER_DOUBLE,
        description="Seconds between the points of trajectory_timed; the last keyframe's time "
                    'is always a point.',
        additional_constraints='Finite, at least %g.' % MIN_PERIOD_S),
    'keyframe_interval': ParameterDescriptor(
        type=ParameterType.PARAMETER_DOUBLE,
        description='Seconds between consecutive keyframes of a PoseArray (a Path has stamps).',
        additional_constraints='Finite, at least %g.' % MIN_PERIOD_S),
    'child_frame': ParameterDescriptor(
        type=ParameterType.PARAMETER_STRING,
        description='Joint name of trajectory_timed: the frame moving in the header frame.',
        additional_constraints='Not empty.'),
}


def declare_node_parameters(node):
    """
    Declare every parameter of ``NodeSettings`` on ``node`` with its descriptor.

    :param node: the rclpy node.
    :return: the :class:`NodeSettings` from the declared values (overrides applied).
    """
    defaults = NodeSettings()
    for name, descriptor in DESCRIPTORS.items():
        node.declare_parameter(name, getattr(defaults, name), descriptor)
    return settings_of(node)


def settings_of(node):
    """
    Return the node's current parameter values as :class:`NodeSettings`.

    :param node: the rclpy node the parameters are declared on.
    """
    return NodeSettings(**{name: node.get_parameter(name).value for name in DESCRIPTORS})


def check_parameters(parameters):
    """
    Validate what the descriptors cannot express; a rejection keeps the old values.

    Types and integer ranges are enforced by rclpy from ``DESCRIPTORS`` before this runs.

    :param parameters: list of ``rclpy.parameter.Parameter`` about to be set.
    :return: ``SetParametersResult`` with the reason of a rejection.
    """
    for parameter in parameters:
        for name, allowed in (('scheme', SCHEMES), ('estimation', ESTIMATIONS)):
            if parameter.name == name and parameter.value not in allowed:
                return SetParametersResult(
                    successful=False,
                    reason='%s must be one of %s, got %r' % (name, ', '.join(allowed),
                                                             parameter.value))
        if (parameter.name in ('sample_period', 'keyframe_interval')
                and not (math.isfinite(parameter.value) and parameter.value >= MIN_PERIOD_S)):
            return SetParametersResult(
                successful=False,
                reason='%s must be a finite number of seconds >= %g, got %r'
                       % (parameter.name, MIN_PERIOD_S, parameter.value))
        if parameter.name == 'child_frame' and not parameter.value:
            return SetParametersResult(successful=False, reason='child_frame must not be empty')
    return SetParametersResult(successful=True)
