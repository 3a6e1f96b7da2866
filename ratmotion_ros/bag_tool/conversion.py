"""
Keyframe messages to trajectory messages, CDR bytes in and out, many messages per core call.

A ``geometry_msgs/msg/PoseArray`` gives untimed keyframes at knots ``0, 1, ..., N`` and becomes
a PoseArray of the dense samples. A ``nav_msgs/msg/Path`` gives timed keyframes: the knots are
the pose stamps in seconds relative to the first pose's stamp (epoch seconds in float64 would
keep only about a quarter of a microsecond), and it becomes a Path whose pose stamps are the
first stamp plus each sample's knot parameter, all in the path header's frame. Either output
keeps the input's header. The rules are the node's, so the tool and the node agree.

The core's per-call overhead dominates for the short keyframe sequences a bag holds, so
:func:`convert_messages` decodes a batch of messages and solves and samples all of them in one
``sample_motions`` call; its iterator then encodes them one at a time.
"""

from dataclasses import dataclass
from typing import Callable
from typing import NamedTuple

from msg_adapters import cdr
from msg_adapters import CdrError
from msg_adapters.stamps import relative_seconds
from msg_adapters.stamps import stamps_after

from ..core import MotionInputError
from ..core import sample_motions

POSE_ARRAY = 'geometry_msgs/msg/PoseArray'
PATH = 'nav_msgs/msg/Path'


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


class Codec(NamedTuple):
    """
    How one message type is read into keyframes and written from samples.

    Attributes
    ----------
    decode : callable
        ``decode(data) -> (message, times)``: the decoded message (``PoseArrayData`` or
        ``PathData``) and its knot times (None for knots ``0..N``); raises ``CdrError``.
    encode : callable
        ``encode(message, u, positions, quat_xyzw) -> bytes``: the trajectory message of the
        samples at knot parameters ``u``, keeping the input message's header.

    """

    decode: Callable
    encode: Callable


def _decode_pose_array(data):
    return cdr.pose_array_to_numpy(data), None


def _encode_pose_array(keyframes, u, positions, quat_xyzw):
    return cdr.numpy_to_pose_array(positions, quat_xyzw, keyframes.header)


def _decode_path(data):
    keyframes = cdr.path_to_numpy(data)
    return keyframes, relative_seconds(keyframes.stamps_ns)


def _encode_path(keyframes, u, positions, quat_xyzw):
    stamps = stamps_after(keyframes.stamps_ns[0], u)
    return cdr.numpy_to_path(positions, quat_xyzw, stamps, keyframes.header)


CODECS = {POSE_ARRAY: Codec(_decode_pose_array, _encode_pose_array),
          PATH: Codec(_decode_path, _encode_path)}


def _decoded(codec, data):
    try:
        return codec.decode(data)
    except CdrError as error:
        return error


def convert_messages(msgtype, messages, scheme, samples_per_segment):
    """
    Interpolate serialized keyframe messages of one type into serialized trajectories.

    All messages are decoded, solved and sampled together by this call; the iterator it
    returns encodes one trajectory per step, so a caller that writes each one out before the
    next holds only one encoded message at a time.

    Parameters
    ----------
    msgtype : str
        One of ``CODECS``: ``geometry_msgs/msg/PoseArray`` or ``nav_msgs/msg/Path`` (whose
        pose stamps must increase strictly).
    messages : sequence of bytes-like
        CDR of the messages.
    scheme : str
        Interpolation scheme, one of the core's ``SCHEMES``.
    samples_per_segment : int
        Samples per segment, at least 1.

    Returns
    -------
    iterator of Conversion
        Per message, in order: the trajectory and the core's report, or the reason the message
        was skipped (not CDR of the type, or keyframes the core rejects: NaN, zero quaternion,
        fewer than two poses, times not increasing).

    """
    codec = CODECS[msgtype]
    decoded = [_decoded(codec, data) for data in messages]
    valid = [item for item in decoded if not isinstance(item, CdrError)]
    motions = iter(sample_motions(
        [(keyframes.positions, keyframes.quat_xyzw, times) for keyframes, times in valid],
        samples_per_segment, scheme=scheme))
    return _encoded(codec, [item if isinstance(item, CdrError) else (item[0], next(motions))
                            for item in decoded])


def _encoded(codec, solved):
    """Yield the Conversion of every ``(keyframes, motion or error)`` or decoding error."""
    for item in solved:
        keyframes, motion = (None, item) if isinstance(item, CdrError) else item
        if isinstance(motion, (CdrError, MotionInputError)):
            yield Conversion(skip_reason=str(motion))
            continue
        report = motion.report
        yield Conversion(data=codec.encode(keyframes, motion.u, motion.positions,
                                           motion.quat_xyzw),
                         output_poses=len(motion.u),
                         perturbed_knots=tuple(report.perturbed_knots.tolist()),
                         fallback_segments=tuple(report.fallback_segments.tolist()),
                         warnings=report.warnings)
