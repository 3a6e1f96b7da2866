"""
Keyframe messages in, trajectory messages out: the rules of the node and the bag tool.

A ``geometry_msgs/msg/PoseArray`` gives untimed keyframes at knots ``0, 1, ..., N`` (or
``interval`` seconds apart, where a timed output needs times). A ``nav_msgs/msg/Path`` gives
timed keyframes: the knots are the pose stamps in seconds after the first pose's (epoch
seconds in float64 would keep only about a quarter of a microsecond). A trajectory keeps the
input's header; a Path of the samples is stamped with the first pose's stamp plus each
sample's knot parameter (a PoseArray's samples with the header's stamp), all in the header's
frame. ROS-free: raw CDR through ``msg_adapters``.
"""

from dataclasses import dataclass
from typing import Optional, Union

from msg_adapters import cdr
from msg_adapters import PathData
from msg_adapters import PoseArrayData
from msg_adapters.stamps import relative_seconds
from msg_adapters.stamps import stamps_after
import numpy as np

POSE_ARRAY = 'geometry_msgs/msg/PoseArray'
PATH = 'nav_msgs/msg/Path'
KEYFRAME_TYPES = (POSE_ARRAY, PATH)
_DECODERS = {POSE_ARRAY: cdr.pose_array_to_numpy, PATH: cdr.path_to_numpy}


@dataclass(frozen=True, eq=False)
class KeyframeMessage:
    """
    One decoded keyframe message.

    Attributes
    ----------
    msgtype : str
        One of ``KEYFRAME_TYPES``.
    message : PoseArrayData or PathData
        Its header and poses (a Path's with their stamps).

    """

    msgtype: str
    message: Union[PoseArrayData, PathData]

    @property
    def positions(self) -> np.ndarray:
        """Return the keyframe positions, ``(N + 1, 3)``."""
        return self.message.positions

    @property
    def quat_xyzw(self) -> np.ndarray:
        """Return the keyframe rotations as stored, ``(N + 1, 4)``."""
        return self.message.quat_xyzw

    @property
    def count(self) -> int:
        """Return the number of keyframes."""
        return len(self.message.positions)

    @property
    def timed(self) -> bool:
        """Return whether the keyframes carry stamps (a Path)."""
        return self.msgtype == PATH

    def knots(self, interval: Optional[float] = None) -> Optional[np.ndarray]:
        """
        Return the knots of the keyframes: a Path's stamps, in seconds after its first.

        Parameters
        ----------
        interval : float, optional
            Seconds between the keyframes of a PoseArray, which carry no stamps: its knots
            are then ``i * interval``; without it, None (knots ``0 .. N``).

        Returns
        -------
        ndarray, shape (N + 1,), or None

        """
        if self.timed:
            return relative_seconds(self.message.stamps_ns)
        return None if interval is None else np.arange(self.count) * interval

    def sample_stamps(self, u: np.ndarray) -> np.ndarray:
        """
        Return the stamps of samples at knot parameters ``u``, int64 nanoseconds ``(M,)``.

        A Path's samples: its first pose's stamp plus ``u`` seconds. A PoseArray's: the
        header's stamp, for every sample.
        """
        if self.timed:
            return stamps_after(self.message.stamps_ns[0], u)
        return np.full(len(u), self.message.header.stamp_ns, dtype=np.int64)

    def trajectory(self, u: np.ndarray, positions: np.ndarray, quat_xyzw: np.ndarray) -> bytes:
        """
        Encode the samples as a trajectory message of the input's own type, its header kept.

        Raises
        ------
        AdapterError
            Samples the message type cannot hold (a Path's stamps past the int32 seconds).

        """
        if self.timed:
            return self.path(u, positions, quat_xyzw)
        return cdr.numpy_to_pose_array(positions, quat_xyzw, self.message.header)

    def path(self, u: np.ndarray, positions: np.ndarray, quat_xyzw: np.ndarray) -> bytes:
        """
        Encode the samples as a Path stamped as ``sample_stamps`` says, the header kept.

        Raises
        ------
        AdapterError
            Stamps past the int32 seconds of ``builtin_interfaces/msg/Time``.

        """
        return cdr.numpy_to_path(positions, quat_xyzw, self.sample_stamps(u),
                                 self.message.header)

    def trajectory_size(self, poses: int) -> int:
        """Return the bytes of the trajectory of ``poses`` poses, as ``trajectory`` encodes it."""
        return self.path_size(poses) if self.timed else self.pose_array_size(poses)

    def pose_array_size(self, poses: int) -> int:
        """Return the bytes of a PoseArray of ``poses`` poses with this header."""
        return cdr.pose_array_size(poses, self.message.header.frame_id)

    def path_size(self, poses: int) -> int:
        """Return the bytes of a Path of ``poses`` poses with this header (repeated per pose)."""
        return cdr.path_size(poses, self.message.header.frame_id)


def decode_keyframes(msgtype: str, data: bytes) -> KeyframeMessage:
    """
    Decode a serialized keyframe message.

    Parameters
    ----------
    msgtype : str
        One of ``KEYFRAME_TYPES``.
    data : bytes-like
        Its CDR.

    Returns
    -------
    KeyframeMessage

    Raises
    ------
    AdapterError
        Data that is not CDR of the type (``CdrError``), or values the type cannot hold.

    """
    return KeyframeMessage(msgtype, _DECODERS[msgtype](data))


def smallest_trajectory_bytes(samples_per_segment: int) -> int:
    """
    Return the bytes of the smallest trajectory: 2 keyframes, no frame id.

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
