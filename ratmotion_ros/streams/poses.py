"""
A stream topic of a bag as stamped poses: decoded in one batch, one frame pair selected.

The stream types are ``geometry_msgs/msg/PoseStamped``, ``PoseWithCovarianceStamped``,
``nav_msgs/msg/Odometry`` (its pose), ``geometry_msgs/msg/TransformStamped`` and
``tf2_msgs/msg/TFMessage``. Each row of a decoded stream has a frame pair: the header's frame
and the child frame (empty for the types without one). A stream is one pair: for TFMessage
``frames`` names it (a /tf topic carries many); for the other types it is the first row's,
unless ``frames`` names one of a TransformStamped topic. Rows of another pair in a stream of
one, and rows whose pose is not finite or whose quaternion is zero, are skipped and listed.

A TFMessage topic that holds no transform of the pair itself gives the chain of edges joining
the two frames (:mod:`.tf_tree`) through its own transforms and those of the static topic
(``/tf_static``), if the bag has one: :class:`ChainPoses`, one stream of poses per dynamic
edge of the chain.
"""

import dataclasses
from dataclasses import dataclass

from msg_adapters import stream_decoders
from msg_adapters import TransformStream
import numpy as np

from .errors import StreamInputError
from .errors import TfTreeError
from .tf_tree import find_chain
from .tf_tree import tf_edges
from ..core.validation import POSE_FAULT_REASONS
from ..core.validation import POSE_FAULTS
from ..core.validation import pose_faults

POSE_STAMPED = 'geometry_msgs/msg/PoseStamped'
POSE_WITH_COVARIANCE = 'geometry_msgs/msg/PoseWithCovarianceStamped'
ODOMETRY = 'nav_msgs/msg/Odometry'
TRANSFORM_STAMPED = 'geometry_msgs/msg/TransformStamped'
TF_MESSAGE = 'tf2_msgs/msg/TFMessage'
STREAM_TYPES = (POSE_STAMPED, POSE_WITH_COVARIANCE, ODOMETRY, TRANSFORM_STAMPED, TF_MESSAGE)
# The types whose rows name a child frame, so that --frames can select a pair of them.
FRAME_PAIR_TYPES = (TRANSFORM_STAMPED, TF_MESSAGE)
# The types that name no child frame: the output's is given (--child-frame).
CHILDLESS_TYPES = (POSE_STAMPED, POSE_WITH_COVARIANCE)
_DECODERS = {
    POSE_STAMPED: stream_decoders.pose_stamped_batch_to_numpy,
    POSE_WITH_COVARIANCE: stream_decoders.pose_with_covariance_stamped_batch_to_numpy,
    ODOMETRY: stream_decoders.odometry_batch_to_numpy,
    TRANSFORM_STAMPED: stream_decoders.transform_stamped_batch_to_numpy,
    TF_MESSAGE: stream_decoders.tf_message_batch_to_numpy,
}
STAMPS = ('header', 'receive')
# A negative stamp: a builtin_interfaces/msg/Time holds it, but it is no ROS time (rclpy's Time
# refuses it) and no bag's log time (mcap's is unsigned): such a pose is dropped, in either
# storage.
NEGATIVE_STAMP = 'its stamp is negative (before 1970): not a ROS time, nor a bag log time'
NEGATIVE_STAMP_CAUSE = 'negative stamp'
# The causes of the other rows left out: a message the decoder could not read, a row of
# another frame pair.
MALFORMED = 'malformed'
OTHER_FRAMES = 'other frames'
# The topic of the static transforms that complete a chain of a TFMessage topic.
STATIC_TOPIC = '/tf_static'


@dataclass(frozen=True)
class SkippedRow:
    """
    A message of the stream, or a transform of one, left out before the motion is built.

    Attributes
    ----------
    index : int
        Position of the message among the topic's messages, from 0.
    reason : str
        Why it was left out.
    cause : str
        The rule it broke, for counts: ``'malformed'``, ``'other frames'``, ``'negative
        stamp'`` or one of the core's ``POSE_FAULTS``.

    """

    index: int
    reason: str
    cause: str = MALFORMED


@dataclass(frozen=True, eq=False)
class StreamPoses:
    """
    The poses of one frame pair of a stream topic, in message order.

    Attributes
    ----------
    stamps_ns : ndarray of int64, shape (M,)
        Header stamps, or the receive stamps of the rows' messages.
    positions : ndarray, shape (M, 3)
    quat_xyzw : ndarray, shape (M, 4)
    message_indices : ndarray of int64, shape (M,)
        The message of every row, among the topic's messages.
    frame_id : str
        The header frame of every row.
    child_frame_id : str
        The child frame of every row; empty for the types without one.
    skipped : tuple of SkippedRow
        Malformed messages and rows left out, in message order.

    """

    stamps_ns: np.ndarray
    positions: np.ndarray
    quat_xyzw: np.ndarray
    message_indices: np.ndarray
    frame_id: str
    child_frame_id: str
    skipped: tuple


@dataclass(frozen=True, eq=False)
class ChainPoses:
    """
    The poses of every dynamic edge of the TF chain between two frames.

    Attributes
    ----------
    chain : TfChain
        The steps from ``frame_id`` to ``child_frame_id``.
    edges : tuple of StreamPoses
        One per ``chain.dynamic_edges``, in that order, each with its own valid rows.
    frame_id, child_frame_id : str
        The frames joined.
    skipped : tuple of SkippedRow
        Malformed messages of the topic and invalid rows of the chain's edges, in order.
    static_skipped : tuple of SkippedRow
        Malformed messages of the static topic.

    """

    chain: object
    edges: tuple
    frame_id: str
    child_frame_id: str
    skipped: tuple
    static_skipped: tuple


def pair_rows(stream, frames):
    """
    Select the rows of one frame pair of a decoded stream.

    Parameters
    ----------
    stream : PoseStream, OdometryStream or TransformStream
        Decoded rows.
    frames : tuple of str or None
        ``(parent, child)``; None for the first row's pair (``('', '')`` if there is none).

    Returns
    -------
    selected : ndarray of bool, shape (M,)
    frames : tuple of str

    """
    parents = np.array(stream.frame_ids, dtype=object)
    children = np.array(getattr(stream, 'child_frame_ids', ('',) * len(parents)), dtype=object)
    if frames is None:
        if not len(parents):
            return np.zeros(0, bool), ('', '')
        frames = (parents[0], children[0])
    return (parents == frames[0]) & (children == frames[1]), tuple(frames)


def frames_checked(msgtype, frames, present=''):
    """
    Refuse a TFMessage stream without a frame pair: it holds many.

    Parameters
    ----------
    msgtype : str
        The stream's type.
    frames : tuple of str or None
        The pair asked for.
    present : str
        The pairs of the topic, for the message, if known.

    Raises
    ------
    StreamInputError

    """
    if frames is None and msgtype == TF_MESSAGE:
        listed = f' (present: {present})' if present else ''
        raise StreamInputError(f'a {TF_MESSAGE} topic holds many frame pairs; name one with '
                               f'--frames PARENT CHILD{listed}')


def _pair_rows(stream, msgtype, frames):
    """
    Select the rows of the stream's frame pair; return them (a mask) and the pair.

    A direct edge: the rows whose header frame and child frame are ``frames``. A TFMessage
    topic without them is read as a chain instead (:func:`_chain_poses`).
    """
    if msgtype == TF_MESSAGE:
        frames_checked(msgtype, frames, _present(np.array(stream.frame_ids, dtype=object),
                                                 np.array(stream.child_frame_ids, object)))
    selected, frames = pair_rows(stream, frames)
    if msgtype == TRANSFORM_STAMPED and len(selected) and not selected.any():
        parents = np.array(stream.frame_ids, dtype=object)
        children = np.array(stream.child_frame_ids, dtype=object)
        raise StreamInputError(f'no transform from {frames[0]!r} to {frames[1]!r} in the topic; '
                               f'present: {_present(parents, children)}')
    return selected, frames


def _present(parents, children):
    pairs = sorted(set(zip(parents.tolist(), children.tolist())))
    return ', '.join(f'{parent!r} -> {child!r}' for parent, child in pairs) or 'none'


def _valid_rows(stamps_ns, positions, quat_xyzw, indices, selected):
    """
    Drop the selected rows that cannot be keyframes: ``(keep mask, their SkippedRows)``.

    The pose rules are the core's for a single pose (``validation.pose_faults``), and a stamp
    must not be negative: one bad pose costs that pose, not its motion.
    """
    reasons = POSE_FAULT_REASONS + (NEGATIVE_STAMP,)
    causes = POSE_FAULTS + (NEGATIVE_STAMP_CAUSE,)
    faults = pose_faults(positions, quat_xyzw)
    faults[(faults == 0) & (stamps_ns < 0)] = len(POSE_FAULTS)
    bad = selected & (faults != 0)
    return selected & ~bad, [SkippedRow(i, reasons[fault], causes[fault]) for i, fault in
                             zip(indices[bad].tolist(), faults[bad].tolist())]


def _chain_poses(stream, receive_ns, stamps, frames, static, skipped):
    static_skipped = () if static is None else tuple(SkippedRow(m.index, m.reason)
                                                     for m in static.skipped)
    if static is not None and not len(static.frame_ids):
        static = None
    try:
        chain = find_chain(tf_edges(stream, static), *frames)
    except TfTreeError as error:
        raise StreamInputError(str(error)) from None
    edges = []
    for edge in chain.dynamic_edges:
        indices = edge.message_indices
        own = edge.stamps_ns if stamps == 'header' else receive_ns[indices]
        keep, bad = _valid_rows(own, edge.translations, edge.quat_xyzw, indices,
                                np.ones(len(indices), bool))
        skipped += bad
        edges.append(StreamPoses(
            stamps_ns=own[keep], positions=edge.translations[keep],
            quat_xyzw=edge.quat_xyzw[keep], message_indices=indices[keep],
            frame_id=edge.parent, child_frame_id=edge.child, skipped=()))
    return ChainPoses(chain=chain, edges=tuple(edges), frame_id=frames[0],
                      child_frame_id=frames[1],
                      skipped=tuple(sorted(skipped, key=lambda row: row.index)),
                      static_skipped=static_skipped)


def decode_stream(msgtype, messages):
    """
    Decode messages of a stream topic, malformed ones skipped.

    Parameters
    ----------
    msgtype : str
        One of ``STREAM_TYPES``.
    messages : list of bytes
        Messages of the topic, in the bag's order: all of them, or a batch (see
        ``msg_adapters.stream_data.join_streams``).

    Returns
    -------
    PoseStream, OdometryStream or TransformStream
        The rows, with the malformed messages in ``skipped``.

    """
    return _DECODERS[msgtype](messages, skip_malformed=True)


def stream_poses(msgtype, stream, receive_ns, stamps='header', frames=None, static=None):
    """
    Select the frame pair of a decoded stream topic, or its TF chain, and its valid poses.

    Parameters
    ----------
    msgtype : str
        One of ``STREAM_TYPES``.
    stream : PoseStream, OdometryStream or TransformStream
        The topic's messages, as ``decode_stream`` gives them.
    receive_ns : ndarray of int64, shape (messages,)
        The receive stamps of the topic's messages.
    stamps : str
        ``'header'`` or ``'receive'``: the stamps of the poses.
    frames : tuple of str, optional
        ``(parent, child)``: the pair of a TFMessage topic (required) or TransformStamped one.
    static : TransformStream, optional
        The static topic's transforms (``decode_stream`` of its TFMessages), for a chain of a
        TFMessage topic.

    Returns
    -------
    StreamPoses or ChainPoses
        ChainPoses for a TFMessage topic that holds transforms but none of ``frames``.

    Raises
    ------
    StreamInputError
        A TFMessage topic without ``frames``, ``frames`` that name no pair of a
        TransformStamped topic, or no chain of a TFMessage one (as ``tf_tree.find_chain``).

    """
    skipped = [SkippedRow(m.index, m.reason) for m in stream.skipped]
    selected, (frame_id, child_frame_id) = _pair_rows(stream, msgtype, frames)
    if msgtype == TF_MESSAGE and len(selected) and not selected.any():
        return _chain_poses(stream, receive_ns, stamps, tuple(frames), static, skipped)
    poses = selected_poses(stream, receive_ns, stamps, selected, (frame_id, child_frame_id),
                           frames is None)
    return dataclasses.replace(poses, skipped=tuple(sorted(skipped + list(poses.skipped),
                                                           key=lambda row: row.index)))


def selected_poses(stream, receive_ns, stamps, selected, frames, other_frames):
    """
    Return the valid poses of the selected rows of a decoded stream.

    Parameters
    ----------
    stream : PoseStream, OdometryStream or TransformStream
        Decoded rows.
    receive_ns : ndarray of int64, shape (messages,)
        The receive stamps of the stream's messages.
    stamps : str
        ``'header'`` or ``'receive'``.
    selected : ndarray of bool, shape (M,)
        The rows of the pair (``pair_rows``).
    frames : tuple of str
        The pair.
    other_frames : bool
        Whether the rows of other pairs are listed as skipped (a stream of one pair by type)
        or silently left (a topic of many pairs).

    Returns
    -------
    StreamPoses
        Its ``skipped`` are the rows left out, in message order (not the malformed
        messages).

    """
    indices = stream.message_indices
    skipped = []
    if other_frames:
        skipped += [SkippedRow(i, f"its frames differ from the stream's {frames[0]!r} -> "
                                  f'{frames[1]!r}', OTHER_FRAMES)
                    for i in indices[~selected].tolist()]
    positions = stream.translations if isinstance(stream, TransformStream) else \
        stream.positions
    own = stream.stamps_ns if stamps == 'header' else receive_ns[indices]
    keep, bad = _valid_rows(own, positions, stream.quat_xyzw, indices, selected)
    skipped += bad
    return StreamPoses(stamps_ns=own[keep], positions=positions[keep],
                       quat_xyzw=stream.quat_xyzw[keep], message_indices=indices[keep],
                       frame_id=frames[0], child_frame_id=frames[1],
                       skipped=tuple(sorted(skipped, key=lambda row: row.index)))


@dataclass(frozen=True, eq=False)
class HeaderStamps:
    """
    The header stamps of a topic's messages, read without decoding the rest.

    Attributes
    ----------
    stamps_ns : ndarray of int64, shape (M,)
        The stamp of every message read, in message order.
    message_indices : ndarray of int64, shape (M,)
        Their messages, among the topic's.
    skipped : tuple of SkippedRow
        Messages whose header could not be read.

    """

    stamps_ns: np.ndarray
    message_indices: np.ndarray
    skipped: tuple


def header_stamps(msgtype, messages):
    """
    Read the header stamps of messages of a type whose first field is a header.

    Parameters
    ----------
    msgtype : str
        Their type.
    messages : list of bytes
        The topic's messages, or a batch of them (``join_header_stamps``).

    Returns
    -------
    HeaderStamps

    """
    found, indices, malformed = stream_decoders.header_stamps_batch_to_numpy(messages, msgtype,
                                                                             True)
    return HeaderStamps(found, indices, tuple(SkippedRow(m.index, m.reason) for m in malformed))


def join_header_stamps(parts, message_counts):
    """
    Join the header stamps of consecutive batches of one topic's messages.

    Parameters
    ----------
    parts : sequence of HeaderStamps
        One per batch, at least one.
    message_counts : sequence of int
        The messages of each batch.

    Returns
    -------
    HeaderStamps

    """
    offsets = np.concatenate([[0], np.cumsum(message_counts)[:-1]]).astype(np.int64)
    return HeaderStamps(
        np.concatenate([part.stamps_ns for part in parts]),
        np.concatenate([part.message_indices + offset for part, offset in zip(parts, offsets)]),
        tuple(SkippedRow(row.index + int(offset), row.reason, row.cause)
              for part, offset in zip(parts, offsets) for row in part.skipped))


def requested_stamps(header, receive_ns, stamps='header'):
    """
    Choose the stamps of another topic's messages, at which a stream is resampled.

    Parameters
    ----------
    header : HeaderStamps or None
        The topic's header stamps; None with receive stamps.
    receive_ns : ndarray of int64, shape (messages,)
        The receive stamps of the topic's messages.
    stamps : str
        ``'header'`` or ``'receive'``.

    Returns
    -------
    stamps_ns : ndarray of int64, shape (R,)
        One stamp per message read, sorted.
    skipped : tuple of SkippedRow
        Messages whose header could not be read, or whose stamp is negative.

    """
    if stamps == 'receive':
        found, indices, skipped = receive_ns, np.arange(len(receive_ns)), ()
    else:
        found, indices, skipped = header.stamps_ns, header.message_indices, header.skipped
    negative = found < 0
    if negative.any():
        skipped = tuple(sorted(skipped + tuple(SkippedRow(i, NEGATIVE_STAMP,
                                                          NEGATIVE_STAMP_CAUSE)
                                               for i in indices[negative].tolist()),
                               key=lambda row: row.index))
    return np.sort(found[~negative]), skipped
