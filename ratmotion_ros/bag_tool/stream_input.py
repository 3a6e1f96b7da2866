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

from dataclasses import dataclass

from msg_adapters import cdr_streams
from msg_adapters import TransformStream
import numpy as np

from .tf_tree import find_chain
from .tf_tree import tf_edges
from .tf_tree import TfTreeError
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
    POSE_STAMPED: cdr_streams.pose_stamped_batch_to_numpy,
    POSE_WITH_COVARIANCE: cdr_streams.pose_with_covariance_stamped_batch_to_numpy,
    ODOMETRY: cdr_streams.odometry_batch_to_numpy,
    TRANSFORM_STAMPED: cdr_streams.transform_stamped_batch_to_numpy,
    TF_MESSAGE: cdr_streams.tf_message_batch_to_numpy,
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


class StreamInputError(Exception):
    """A stream that cannot be read as asked: a frame pair missing, not named or unchained."""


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


def _pair_rows(stream, msgtype, frames):
    """
    Select the rows of the stream's frame pair; return them (a mask) and the pair.

    A direct edge: the rows whose header frame and child frame are ``frames``. A TFMessage
    topic without them is read as a chain instead (:func:`_chain_poses`).
    """
    parents = np.array(stream.frame_ids, dtype=object)
    children = np.array(getattr(stream, 'child_frame_ids', ('',) * len(parents)), dtype=object)
    if frames is None:
        if msgtype == TF_MESSAGE:
            raise StreamInputError(f'a {TF_MESSAGE} topic holds many frame pairs; name one with '
                                   '--frames PARENT CHILD (present: '
                                   f'{_present(parents, children)})')
        if not len(parents):
            return np.zeros(0, bool), ('', '')
        frames = (parents[0], children[0])
    selected = (parents == frames[0]) & (children == frames[1])
    if msgtype == TRANSFORM_STAMPED and len(parents) and not selected.any():
        raise StreamInputError(f'no transform from {frames[0]!r} to {frames[1]!r} in the topic; '
                               f'present: {_present(parents, children)}')
    return selected, tuple(frames)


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


def _chain_poses(stream, receive_ns, stamps, frames, static_messages, skipped):
    static, static_skipped = None, ()
    if static_messages is not None:
        static = cdr_streams.tf_message_batch_to_numpy(static_messages, skip_malformed=True)
        static_skipped = tuple(SkippedRow(m.index, m.reason) for m in static.skipped)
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


def stream_poses(msgtype, messages, receive_ns, stamps='header', frames=None,
                 static_messages=None):
    """
    Decode the messages of a stream topic and select its frame pair, or its TF chain.

    Parameters
    ----------
    msgtype : str
        One of ``STREAM_TYPES``.
    messages : list of bytes
        The topic's messages, in the bag's order.
    receive_ns : ndarray of int64, shape (len(messages),)
        Their receive stamps.
    stamps : str
        ``'header'`` or ``'receive'``: the stamps of the poses.
    frames : tuple of str, optional
        ``(parent, child)``: the pair of a TFMessage topic (required) or TransformStamped one.
    static_messages : list of bytes, optional
        The static topic's TFMessages, for a chain of a TFMessage topic.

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
    stream = _DECODERS[msgtype](messages, skip_malformed=True)
    skipped = [SkippedRow(m.index, m.reason) for m in stream.skipped]
    selected, (frame_id, child_frame_id) = _pair_rows(stream, msgtype, frames)
    if msgtype == TF_MESSAGE and len(selected) and not selected.any():
        return _chain_poses(stream, receive_ns, stamps, tuple(frames), static_messages,
                            skipped)
    indices = stream.message_indices
    if frames is None:
        skipped += [SkippedRow(i, f"its frames differ from the stream's {frame_id!r} -> "
                                  f'{child_frame_id!r}', OTHER_FRAMES)
                    for i in indices[~selected].tolist()]
    positions = stream.translations if isinstance(stream, TransformStream) else \
        stream.positions
    own = stream.stamps_ns if stamps == 'header' else receive_ns[indices]
    keep, bad = _valid_rows(own, positions, stream.quat_xyzw, indices, selected)
    skipped += bad
    return StreamPoses(stamps_ns=own[keep], positions=positions[keep],
                       quat_xyzw=stream.quat_xyzw[keep], message_indices=indices[keep],
                       frame_id=frame_id, child_frame_id=child_frame_id,
                       skipped=tuple(sorted(skipped, key=lambda row: row.index)))


def requested_stamps(msgtype, messages, receive_ns, stamps='header'):
    """
    Read the stamps of another topic's messages, at which a stream is resampled.

    Parameters
    ----------
    msgtype : str
        The topic's type; with header stamps, one whose first field is a header.
    messages : list of bytes
        The topic's messages.
    receive_ns : ndarray of int64, shape (len(messages),)
        Their receive stamps.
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
        found, indices, malformed = cdr_streams.header_stamps_batch_to_numpy(messages, msgtype,
                                                                             True)
        skipped = tuple(SkippedRow(m.index, m.reason) for m in malformed)
    negative = found < 0
    if negative.any():
        skipped = tuple(sorted(skipped + tuple(SkippedRow(i, NEGATIVE_STAMP,
                                                          NEGATIVE_STAMP_CAUSE)
                                               for i in indices[negative].tolist()),
                               key=lambda row: row.index))
    return np.sort(found[~negative]), skipped
