"""
One keyframe message to one trajectory message, CDR bytes in and out.

A ``geometry_msgs/msg/PoseArray`` gives untimed keyframes at knots ``0, 1, ..., N`` and becomes
a PoseArray of the dense samples. A ``nav_msgs/msg/Path`` gives timed keyframes: the knots are
the pose stamps in seconds relative to the first pose's stamp (epoch seconds in float64 would
keep only about a quarter of a microsecond), and it becomes a Path whose pose stamps are the
first stamp plus each sample's knot parameter, all in the path header's frame. Either output
keeps the input's header. The rules are the node's, so the tool and the node agree.
"""

from dataclasses import dataclass

from msg_adapters import cdr
from msg_adapters import CdrError
import numpy as np

from .core import interpolate_motion
from .core import MotionInputError

POSE_ARRAY = 'geometry_msgs/msg/PoseArray'
PATH = 'nav_msgs/msg/Path'
NS_PER_S = 1_000_000_000


@dataclass(frozen=True)
class Conversion:
    """
    What became of one keyframe message.

    Attributes
    ----------
    data : bytes or None
        The serialized trajectory message, None if the input was skipped.
    skip_reason : str
        Why the input was skipped; empty if it was converted.
    output_poses : int
        Poses in the trajectory (0 if skipped).
    perturbed_knots : tuple of int
        Knots whose curvature data the core changed.
    fallback_segments : tuple of int
        Segments built by the fallback construction.
    warnings : tuple of str
        The core's notes on the input.

    """

    data: bytes = None
    skip_reason: str = ''
    output_poses: int = 0
    perturbed_knots: tuple = ()
    fallback_segments: tuple = ()
    warnings: tuple = ()


def _motion(positions, quat_xyzw, times, scheme, samples_per_segment):
    motion = interpolate_motion(positions, quat_xyzw, times=times, scheme=scheme)
    return motion.report, motion.sample(samples_per_segment)


def _converted(data, report, output_poses):
    return Conversion(data=data, output_poses=output_poses,
                      perturbed_knots=tuple(report.perturbed_knots.tolist()),
                      fallback_segments=tuple(report.fallback_segments.tolist()),
                      warnings=report.warnings)


def convert_pose_array(data, scheme, samples_per_segment):
    """
    Interpolate a serialized PoseArray of keyframes into a serialized PoseArray trajectory.

    Parameters
    ----------
    data : bytes-like
        CDR of a ``geometry_msgs/msg/PoseArray``.
    scheme : str
        Interpolation scheme, one of the core's ``SCHEMES``.
    samples_per_segment : int
        Samples per segment, at least 1.

    Returns
    -------
    Conversion
        The trajectory and the core's report, or the reason the input was skipped (not CDR of
        the type, or keyframes the core rejects: NaN, zero quaternion, fewer than two poses).

    """
    try:
        keyframes = cdr.pose_array_to_numpy(data)
        report, (u, positions, quat_xyzw) = _motion(
            keyframes.positions, keyframes.quat_xyzw, None, scheme, samples_per_segment)
    except (CdrError, MotionInputError) as error:
        return Conversion(skip_reason=str(error))
    return _converted(cdr.numpy_to_pose_array(positions, quat_xyzw, keyframes.header), report,
                      len(u))


def convert_path(data, scheme, samples_per_segment):
    """
    Interpolate a serialized Path of timed keyframes into a serialized Path trajectory.

    Parameters
    ----------
    data : bytes-like
        CDR of a ``nav_msgs/msg/Path``; its pose stamps must increase strictly.
    scheme : str
        Interpolation scheme, one of the core's ``SCHEMES``.
    samples_per_segment : int
        Samples per segment, at least 1.

    Returns
    -------
    Conversion
        The trajectory and the core's report, or the reason the input was skipped.

    """
    try:
        keyframes = cdr.path_to_numpy(data)
        stamps_ns = keyframes.stamps_ns
        report, (u, positions, quat_xyzw) = _motion(
            keyframes.positions, keyframes.quat_xyzw, (stamps_ns - stamps_ns[:1]) / NS_PER_S,
            scheme, samples_per_segment)
    except (CdrError, MotionInputError) as error:
        return Conversion(skip_reason=str(error))
    stamps = stamps_ns[0] + np.rint(u * NS_PER_S).astype(np.int64)
    return _converted(cdr.numpy_to_path(positions, quat_xyzw, stamps, keyframes.header),
                      report, len(u))


CONVERTERS = {POSE_ARRAY: convert_pose_array, PATH: convert_path}
