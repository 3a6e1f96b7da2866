"""The node's timed output: the motion sampled uniformly in time, with its derivatives."""

import math

from msg_adapters import stream_encoders
from msg_adapters.stamps import stamps_after
import numpy as np

# A grid time closer than this fraction of a period to the last keyframe's time is that time:
# without it, float rounding of k * period could add a point a rounding error before the end.
_END_TOLERANCE = 1e-9


def timed_points_bound(span, period):
    """
    Most points :func:`timed_parameters` gives for ``span`` and ``period``, without allocating.

    :param span: seconds from the first keyframe to the last, finite and >= 0.
    :param period: seconds between points, > 0.
    :return: ``floor(span / period) + 2``, an upper bound of the point count.
    """
    return math.floor(span / period) + 2


def timed_parameters(span, period):
    """
    Return the times of the timed output: multiples of ``period`` before ``span``, then it.

    :param span: seconds from the first keyframe to the last, > 0.
    :param period: seconds between points, > 0.
    :return: ndarray of float, shape (M,), ending with ``span`` exactly.
    """
    grid = np.arange(math.floor(span / period) + 1) * period
    grid = grid[grid < span - _END_TOLERANCE * period]
    return np.append(grid, span)


def timed_trajectory(motion, header, settings):
    """
    Encode ``motion`` at the times of :func:`timed_parameters` as a MultiDOFJointTrajectory.

    Poses, velocities and accelerations are the core's exact values at each time, in the
    header's frame; ``time_from_start`` counts from the first keyframe.

    :param motion: a ``SplineMotion`` whose knots are seconds.
    :param header: ``Header`` of the input message, copied to the output.
    :param settings: ``NodeSettings``: its ``sample_period`` and ``child_frame`` are used.
    :return: the CDR bytes.
    :raises AdapterError: if the message cannot be encoded.
    """
    knots = motion.knots
    u = knots[0] + timed_parameters(knots[-1] - knots[0], settings.sample_period)
    u[-1] = knots[-1]
    positions, quat_xyzw = motion.evaluate(u)
    # One evaluation of the derivatives gives both the velocities and the accelerations.
    kinematics = motion.kinematics(u)
    return stream_encoders.numpy_to_multi_dof_joint_trajectory(
        stamps_after(0, u - knots[0]), positions, quat_xyzw,
        linear_velocities=kinematics.velocity,
        angular_velocities=kinematics.angular_velocity,
        linear_accelerations=kinematics.acceleration,
        angular_accelerations=kinematics.angular_acceleration,
        joint_names=[settings.child_frame], header=header)
