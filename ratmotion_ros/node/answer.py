"""
The node's answer to one keyframe message, ROS-free: its outputs encoded, or why there are none.

The keyframe rules are the bag tool's (:mod:`ratmotion_ros.keyframe_messages`); the node adds
its limits (``max_output_poses``, ``max_output_bytes``), counted before anything is computed,
and its outputs: the trajectory (a PoseArray of the samples), the Path of the samples for RViz
and the timed trajectory (:mod:`.timed`). Every output is encoded before any is published: an
input whose outputs cannot all be encoded gets none.
"""

from dataclasses import dataclass
import re
from typing import Callable, Optional, TYPE_CHECKING

from msg_adapters import AdapterError
from msg_adapters import cdr
from msg_adapters import stream_encoders
from msg_adapters.stamps import INT32_MAX

from .timed import timed_points_bound
from .timed import timed_trajectory
from ..core import interpolate_motion
from ..core import MotionInputError
from ..core import sample_count
from ..core import SplineMotion
from ..keyframe_messages import decode_keyframes

if TYPE_CHECKING:
    from .params import NodeSettings

# Offsets and lengths vary within one cause: masked, they key the node's throttled logs by it.
NUMBER = re.compile(r'[-+]?\d[\d.]*(?:e[-+]?\d+)?')


@dataclass(frozen=True, eq=False)
class Answer:
    """
    What one keyframe message gets.

    Attributes
    ----------
    keyframes : int
        Keyframes read (0 when the message could not be decoded).
    trajectory, path, timed : bytes or None
        The outputs asked for, encoded; None for those not asked for, and all None when
        the input is rejected.
    motion : SplineMotion or None
        The motion served.
    output_poses : int
        Poses of the trajectory.
    cause : str
        Empty when served; else the kind of rejection, for throttled logs:
        ``'too_many_poses'``, ``'too_many_bytes'``, ``'unencodable'``, or the reason with its
        numbers masked (``NUMBER``).
    reason : str
        Why the input was rejected, in full; empty when served.

    """

    keyframes: int
    trajectory: Optional[bytes] = None
    path: Optional[bytes] = None
    timed: Optional[bytes] = None
    motion: Optional[SplineMotion] = None
    output_poses: int = 0
    cause: str = ''
    reason: str = ''


def answer(msgtype: str, raw: bytes, settings: 'NodeSettings', with_path: bool,
           with_timed: bool, on_decoded: Callable[[int], None] = None) -> Answer:
    """
    Answer one keyframe message.

    Parameters
    ----------
    msgtype : str
        One of ``keyframe_messages.KEYFRAME_TYPES``.
    raw : bytes
        Its CDR.
    settings : NodeSettings
        The node's parameters.
    with_path, with_timed : bool
        Whether the Path and the timed trajectory are published.
    on_decoded : callable, optional
        Called with the number of keyframes once they are decoded.

    Returns
    -------
    Answer

    """
    try:
        keyframes = decode_keyframes(msgtype, raw)
    except AdapterError as error:
        return Answer(0, cause=NUMBER.sub('#', str(error)), reason=str(error))
    count = keyframes.count
    if on_decoded is not None:
        on_decoded(count)
    # PoseArray keyframes carry no stamps: for the timed output they are keyframe_interval
    # seconds apart.
    times = keyframes.knots(settings.keyframe_interval if with_timed else None)
    # Times that do not increase are the core's to reject: they have no timed output.
    span = None if not with_timed or count < 2 or times[-1] <= 0 else float(times[-1])
    limit = _output_limit(keyframes, span, settings, with_path)
    if limit:
        return Answer(count, cause=limit[0], reason=limit[1])
    try:
        motion = interpolate_motion(keyframes.positions, keyframes.quat_xyzw, times=times,
                                    scheme=settings.scheme, estimation=settings.estimation)
    except MotionInputError as error:
        return Answer(count, cause=NUMBER.sub('#', str(error)), reason=str(error))
    u, samples, samples_quat = motion.sample(settings.samples_per_segment)
    try:
        return Answer(
            count, trajectory=cdr.numpy_to_pose_array(samples, samples_quat,
                                                      keyframes.message.header),
            path=keyframes.path(u, samples, samples_quat) if with_path else None,
            timed=timed_trajectory(motion, keyframes.message.header, settings)
            if with_timed else None,
            motion=motion, output_poses=len(u))
    except AdapterError as error:
        return Answer(count, cause='unencodable',
                      reason=f'the trajectory of {len(u)} poses cannot be encoded: {error}')


def _output_limit(keyframes, span, settings, with_path):
    """
    Return ``(cause, reason)`` if an output would pass a limit, else None.

    ``span`` is the seconds the timed output covers, None if it is not published.
    """
    count = keyframes.count
    if count < 2:
        return None
    header = keyframes.message.header
    frame_id = header.frame_id
    poses = sample_count(count, settings.samples_per_segment, settings.scheme)
    if poses > settings.max_output_poses:
        return 'too_many_poses', (
            '%d keyframes at samples_per_segment=%d give %d poses, more than '
            'max_output_poses=%d' % (count, settings.samples_per_segment, poses,
                                     settings.max_output_poses))
    sizes = {'trajectory': (poses, keyframes.pose_array_size(poses))}
    if with_path:
        sizes['trajectory_path'] = (poses, keyframes.path_size(poses))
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
        sizes['trajectory_timed'] = (points, stream_encoders.multi_dof_joint_trajectory_size(
            points, [settings.child_frame], header))
    for output, (poses, size) in sizes.items():
        if size > settings.max_output_bytes:
            return 'too_many_bytes', (
                'the %s message of %d poses (frame_id of %d bytes) would be %d bytes, more '
                'than max_output_bytes=%d' % (output, poses, len(frame_id.encode('utf-8')),
                                              size, settings.max_output_bytes))
    return None
