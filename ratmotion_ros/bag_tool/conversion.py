"""
Keyframe messages to trajectory messages, CDR bytes in and out, many messages per core call.

A ``geometry_msgs/msg/PoseArray`` gives untimed keyframes at knots ``0, 1, ..., N`` and becomes
a PoseArray of the dense samples. A ``nav_msgs/msg/Path`` gives timed keyframes: the knots are
the pose stamps in seconds relative to the first pose's stamp (epoch seconds in float64 would
keep only about a quarter of a microsecond), and it becomes a Path whose pose stamps are the
first stamp plus each sample's knot parameter, all in the path header's frame. Either output
keeps the input's header. The rules are the node's, so the tool and the node agree.

The core's per-call overhead dominates for the short keyframe sequences a bag holds, so
:func:`convert_messages` decodes a batch of messages and solves and samples them together in
``sample_motions`` calls; its iterator then encodes them one at a time. The size of every
trajectory is known from the keyframe count before anything is computed, so a message whose
output would exceed the cap is skipped, and no core call samples more than the cap.
"""

from dataclasses import dataclass
from typing import Callable
from typing import NamedTuple

from msg_adapters import AdapterError
from msg_adapters import cdr
from msg_adapters.stamps import relative_seconds
from msg_adapters.stamps import stamps_after

from ..core import MotionInputError
from ..core import sample_count
from ..core import sample_motions
from ..limits import MAX_OUTPUT_BYTES

POSE_ARRAY = 'geometry_msgs/msg/PoseArray'
PATH = 'nav_msgs/msg/Path'
# The output type of each keyframe type: its own, the only one it is converted to.
OWN_OUTPUT_TYPES = {POSE_ARRAY: 'pose_array', PATH: 'path'}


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
    fallback_reasons : tuple of str
        The core's reason for each of ``fallback_segments``.
    warnings : tuple of str
        The core's notes on the input.

    """

    data: bytes = None
    skip_reason: str = ''
    output_poses: int = 0
    perturbed_knots: tuple = ()
    fallback_segments: tuple = ()
    fallback_reasons: tuple = ()
    warnings: tuple = ()


class Codec(NamedTuple):
    """
    How one message type is read into keyframes and written from samples.

    Attributes
    ----------
    decode : callable
        ``decode(data) -> (message, times)``: the decoded message (``PoseArrayData`` or
        ``PathData``) and its knot times (None for knots ``0..N``); raises ``AdapterError``
        (``CdrError`` for malformed data).
    encode : callable
        ``encode(message, u, positions, quat_xyzw) -> bytes``: the trajectory message of the
        samples at knot parameters ``u``, keeping the input message's header; raises
        ``AdapterError`` for samples the message type cannot hold.
    size : callable
        ``size(message, poses) -> int``: bytes of the trajectory message of ``poses`` poses
        that ``encode`` writes for ``message``, computed without encoding.

    """

    decode: Callable
    encode: Callable
    size: Callable


def _decode_pose_array(data):
    return cdr.pose_array_to_numpy(data), None


def _encode_pose_array(keyframes, u, positions, quat_xyzw):
    return cdr.numpy_to_pose_array(positions, quat_xyzw, keyframes.header)


def _pose_array_size(keyframes, poses):
    return cdr.pose_array_size(poses, keyframes.header.frame_id)


def _decode_path(data):
    keyframes = cdr.path_to_numpy(data)
    return keyframes, relative_seconds(keyframes.stamps_ns)


def _encode_path(keyframes, u, positions, quat_xyzw):
    stamps = stamps_after(keyframes.stamps_ns[0], u)
    return cdr.numpy_to_path(positions, quat_xyzw, stamps, keyframes.header)


def _path_size(keyframes, poses):
    return cdr.path_size(poses, keyframes.header.frame_id)


CODECS = {POSE_ARRAY: Codec(_decode_pose_array, _encode_pose_array, _pose_array_size),
          PATH: Codec(_decode_path, _encode_path, _path_size)}


def smallest_output_bytes(samples_per_segment):
    """
    Bytes of the smallest trajectory ``samples_per_segment`` can give: 2 keyframes, no frame id.

    Parameters
    ----------
    samples_per_segment : int
        Samples per segment, at least 1.

    Returns
    -------
    int
        The encoded size of a PoseArray of ``samples_per_segment + 1`` poses (a Path of as
        many poses is larger; the G1 scheme gives more).

    """
    return cdr.pose_array_size(samples_per_segment + 1, '')


@dataclass(frozen=True)
class _Decoded:
    """A keyframe message ready for the core, and the size its trajectory will have."""

    keyframes: object
    times: object
    output_bytes: int


def _decoded(codec, data, samples_per_segment, scheme, max_output_bytes):
    """Return the message as ``_Decoded``, or the reason (str) to skip it without computing."""
    try:
        keyframes, times = codec.decode(data)
    except AdapterError as error:
        return str(error)
    # Fewer than 2 keyframes give no trajectory; the core says why.
    poses = sample_count(max(len(keyframes.positions), 1), samples_per_segment, scheme)
    output_bytes = codec.size(keyframes, poses)
    if output_bytes > max_output_bytes:
        return (f'its trajectory of {poses} poses would take {output_bytes} bytes; the output '
                f'cap is {max_output_bytes} bytes (max output bytes)')
    return _Decoded(keyframes, times, output_bytes)


def convert_messages(msgtype, messages, scheme, samples_per_segment,
                     max_output_bytes=MAX_OUTPUT_BYTES, *, estimation='auto'):
    """
    Interpolate serialized keyframe messages of one type into serialized trajectories.

    The messages are decoded by this call. The iterator it returns solves and samples them in
    runs whose trajectories add up to at most ``max_output_bytes`` (one ``sample_motions``
    call per run) and encodes one trajectory per step, so a caller that writes each one out
    before the next holds at most one run's samples and one encoded message at a time.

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
    max_output_bytes : int
        Largest encoded trajectory message; a message whose trajectory would be larger is
        skipped before it is computed.
    estimation : str
        How the core estimates the keyframes' derivatives, one of its ``ESTIMATIONS``.

    Returns
    -------
    iterator of Conversion
        Per message, in order: the trajectory and the core's report, or the reason the message
        was skipped (not CDR of the type; a trajectory over ``max_output_bytes``; keyframes
        the core rejects: NaN, zero quaternion, fewer than two poses, times not increasing; or
        a trajectory its message type cannot hold, such as stamps past the int32 seconds).

    """
    codec = CODECS[msgtype]
    decoded = [_decoded(codec, data, samples_per_segment, scheme, max_output_bytes)
               for data in messages]
    return _converted(codec, decoded, scheme, samples_per_segment, max_output_bytes,
                      estimation)


def _runs(decoded, max_output_bytes):
    """Split ``decoded`` into consecutive runs whose trajectories fit ``max_output_bytes``."""
    run, run_bytes = [], 0
    for item in decoded:
        size = item.output_bytes if isinstance(item, _Decoded) else 0
        if run and run_bytes + size > max_output_bytes:
            yield run
            run, run_bytes = [], 0
        run.append(item)
        run_bytes += size
    if run:
        yield run


def _converted(codec, decoded, scheme, samples_per_segment, max_output_bytes, estimation):
    """Yield the Conversion of every decoded message or skip reason, in order."""
    for run in _runs(decoded, max_output_bytes):
        valid = [item for item in run if isinstance(item, _Decoded)]
        motions = iter(sample_motions(
            [(item.keyframes.positions, item.keyframes.quat_xyzw, item.times) for item in valid],
            samples_per_segment, scheme=scheme, estimation=estimation))
        for item in run:
            if not isinstance(item, _Decoded):
                yield Conversion(skip_reason=item)
                continue
            yield _encoded(codec, item.keyframes, next(motions))


def _encoded(codec, keyframes, motion):
    if isinstance(motion, MotionInputError):
        return Conversion(skip_reason=str(motion))
    try:
        data = codec.encode(keyframes, motion.u, motion.positions, motion.quat_xyzw)
    except AdapterError as error:
        return Conversion(skip_reason=f'its trajectory cannot be encoded: {error}')
    report = motion.report
    return Conversion(data=data, output_poses=len(motion.u),
                      perturbed_knots=tuple(report.perturbed_knots.tolist()),
                      fallback_segments=tuple(report.fallback_segments.tolist()),
                      fallback_reasons=tuple(report.fallback_reasons.tolist()),
                      warnings=report.warnings)
