"""
The options of a run, grouped by what they decide, and every check of them.

:class:`BagOptions` holds a run's topics (:class:`TopicOptions`), how each motion is fitted and
how large its output may be (:class:`FitOptions`), the stream options as given
(:class:`StreamArguments`) and the output's storage. ``BagOptions.of`` takes the flat names of
``ratmotion_bag``'s options. :func:`check_options` checks what can be checked before the bag
is opened; :func:`stream_options` checks the stream options against the topic's type, and
resolves their defaults.
"""

from dataclasses import dataclass
from dataclasses import fields
import math
import re

from msg_adapters.stamps import MAX_DURATION_NS
from msg_adapters.stamps import NS_PER_S
from rosbags.rosbag2 import StoragePlugin

from .errors import BagToolError
from ..core import ESTIMATIONS
from ..core import SCHEMES
from ..keyframe_messages import KEYFRAME_TYPES
from ..keyframe_messages import PATH
from ..keyframe_messages import POSE_ARRAY
from ..keyframe_messages import smallest_trajectory_bytes
from ..limits import MAX_OUTPUT_BYTES
from ..streams.live import LOOKAHEAD_RANGE
from ..streams.outputs import Frames
from ..streams.outputs import OUTPUTS
from ..streams.poses import CHILDLESS_TYPES
from ..streams.poses import FRAME_PAIR_TYPES
from ..streams.poses import STAMPS
from ..streams.poses import STREAM_TYPES
from ..streams.poses import TF_MESSAGE
from ..streams.resample import DEFAULT_CHILD_FRAME
from ..streams.resample import DEFAULT_MAX_GAP_S
from ..streams.resample import StreamOptions

STORAGES = {'sqlite3': StoragePlugin.SQLITE3, 'mcap': StoragePlugin.MCAP}
# The output type of each keyframe type: its own, the only one it is converted to.
OWN_OUTPUT_TYPES = {POSE_ARRAY: 'pose_array', PATH: 'path'}
# Every --output-type: the keyframe types' own, then the streams'.
OUTPUT_TYPES = tuple(OWN_OUTPUT_TYPES.values()) + tuple(
    name for name in OUTPUTS if name not in OWN_OUTPUT_TYPES.values())
# A fully qualified ROS 2 topic name: '/'-separated tokens that do not start with a digit.
_TOPIC_NAME = re.compile(r'(/[A-Za-z_][A-Za-z0-9_]*)+')
# The finest --rate: one sample a nanosecond, the resolution of a stamp. The coarsest: one a
# span of ROS times, the longest period that stamps' nanosecond arithmetic holds. --max-gap
# lies in the same range of durations.
MAX_RATE_HZ = 1e9
MAX_GAP_S = MAX_DURATION_NS / NS_PER_S
MIN_RATE_HZ = 1.0 / MAX_GAP_S
MIN_GAP_S = 1.0 / NS_PER_S


@dataclass(frozen=True)
class TopicOptions:
    """
    The topics of a run.

    Attributes
    ----------
    topic : str
        Topic of keyframes (``geometry_msgs/msg/PoseArray``, ``nav_msgs/msg/Path``) or of a
        stream.
    output_topic : str
        Topic of the trajectories.
    copy_other_topics : bool
        Also copy every other topic's messages byte for byte, with their types, definitions
        and QoS profiles (the input topic itself is not copied).

    """

    topic: str = '/keyframes'
    output_topic: str = '/trajectory'
    copy_other_topics: bool = False


@dataclass(frozen=True)
class FitOptions:
    """
    How every motion of a run is fitted, and how large its output message may be.

    Attributes
    ----------
    scheme : str
        Interpolation scheme, one of the core's ``SCHEMES``.
    estimation : str
        How the core estimates the keyframes' derivatives, one of its ``ESTIMATIONS``.
    samples_per_segment : int
        Samples per segment: N + 1 keyframes give N * samples_per_segment + 1 poses (for a
        stream: of each motion, unless a rate or requested stamps are given).
    max_output_bytes : int
        Largest encoded trajectory message (a Path's repeated frame ids included); a message
        whose trajectory would be larger is skipped before it is computed.

    """

    scheme: str = 'g2'
    estimation: str = 'auto'
    samples_per_segment: int = 20
    max_output_bytes: int = MAX_OUTPUT_BYTES


@dataclass(frozen=True)
class StreamArguments:
    """
    The stream options of a run as given: None for every one left out.

    Attributes
    ----------
    output_type : str or None
    stamps : str or None
    frames : tuple of str or None
    max_gap : float or None
    rate : float or None
    at_stamps : str or None
    child_frame : str or None
    lookahead : int or None
        Fixed-lag resampling, as the node does (``streams.live``); None for the whole-motion
        fit.

    """

    output_type: str = None
    stamps: str = None
    frames: tuple = None
    max_gap: float = None
    rate: float = None
    at_stamps: str = None
    child_frame: str = None
    lookahead: int = None

    def given(self):
        """Return the names of the options given, output type aside."""
        return [name.replace('_', ' ') for name in ('stamps', 'frames', 'max_gap', 'rate',
                                                    'at_stamps', 'child_frame', 'lookahead')
                if getattr(self, name) is not None]


def _is_count(value):
    return isinstance(value, int) and not isinstance(value, bool) and value >= 1


def _is_real(value):
    return isinstance(value, (int, float)) and not isinstance(value, bool) and \
        math.isfinite(value)


def _check_stream_arguments(stream):
    """Check the stream options on their own, before the topic's type is known."""
    if stream.output_type is not None and stream.output_type not in OUTPUT_TYPES:
        raise BagToolError(f'output type {stream.output_type!r} is not one of '
                           f'{", ".join(OUTPUT_TYPES)}')
    if stream.stamps is not None and stream.stamps not in STAMPS:
        raise BagToolError(f'stamps {stream.stamps!r} is not one of {", ".join(STAMPS)}')
    frames = stream.frames
    if frames is not None and (isinstance(frames, str) or not isinstance(frames, (tuple, list))
                               or len(frames) != 2 or
                               not all(isinstance(f, str) and f for f in frames)):
        raise BagToolError(f'frames must be two non-empty frame ids (PARENT CHILD), got '
                           f'{frames!r}')
    if stream.max_gap is not None and not (_is_real(stream.max_gap) and
                                           MIN_GAP_S <= stream.max_gap <= MAX_GAP_S):
        raise BagToolError(f'max gap must be a finite number of seconds in [{MIN_GAP_S:g}, '
                           f'{MAX_GAP_S:.0f}] (1 ns to the span of ROS times), got '
                           f'{stream.max_gap!r}')
    if stream.rate is not None and not (_is_real(stream.rate) and
                                        MIN_RATE_HZ <= stream.rate <= MAX_RATE_HZ):
        raise BagToolError(f'rate must be a finite number of Hz in [{MIN_RATE_HZ:g}, '
                           f'{MAX_RATE_HZ:g}] (a period of 1 ns to {MAX_GAP_S:.0f} s, the '
                           f'span of ROS times), got {stream.rate!r}')
    if stream.at_stamps is not None and (not isinstance(stream.at_stamps, str) or
                                         not _TOPIC_NAME.fullmatch(stream.at_stamps)):
        raise BagToolError(f'at stamps topic {stream.at_stamps!r} is not a fully qualified ROS 2 '
                           'topic name (like /camera/image_raw)')
    if stream.rate is not None and stream.at_stamps is not None:
        raise BagToolError('rate and at stamps exclude each other: give one of them')
    if stream.lookahead is not None and not (_is_count(stream.lookahead) and
                                             LOOKAHEAD_RANGE[0] <= stream.lookahead <=
                                             LOOKAHEAD_RANGE[1]):
        raise BagToolError(f'lookahead must be an integer number of keyframes in '
                           f'[{LOOKAHEAD_RANGE[0]}, {LOOKAHEAD_RANGE[1]}], got '
                           f'{stream.lookahead!r}')
    if stream.child_frame is not None and (not isinstance(stream.child_frame, str) or
                                           not stream.child_frame):
        raise BagToolError(f'child frame must be a non-empty frame id, got '
                           f'{stream.child_frame!r}')


def stream_options(msgtype, topic, stream, options):
    """Check the stream options against the topic's type; the StreamOptions of a stream."""
    if msgtype in KEYFRAME_TYPES:
        own = OWN_OUTPUT_TYPES[msgtype]
        if stream.output_type not in (None, own):
            raise BagToolError(f'output type {stream.output_type} needs a stream topic; topic '
                               f'{topic} has type {msgtype}, whose output is {own}')
        if stream.given():
            raise BagToolError(f'{", ".join(stream.given())} apply to stream topics '
                               f'({", ".join(STREAM_TYPES)}); topic {topic} has type {msgtype}')
        smallest = smallest_trajectory_bytes(options.samples_per_segment)
        if smallest > options.max_output_bytes:
            raise BagToolError(
                f'samples per segment {options.samples_per_segment} is too large: a message of '
                f'just 2 keyframes would give {options.samples_per_segment + 1} poses, '
                f'{smallest} bytes, and the output cap is {options.max_output_bytes} bytes '
                '(max output bytes)')
        return None
    keyframes_only = {name: keyframe_type for keyframe_type, name in OWN_OUTPUT_TYPES.items()
                      if name not in OUTPUTS}
    if stream.output_type in keyframes_only:
        raise BagToolError(f'output type {stream.output_type} is for '
                           f'{keyframes_only[stream.output_type]} topics; topic {topic} has '
                           f'type {msgtype}')
    if stream.frames is not None and msgtype not in FRAME_PAIR_TYPES:
        raise BagToolError(f'frames select a transform of {" or ".join(FRAME_PAIR_TYPES)} '
                           f'topics; topic {topic} has type {msgtype}')
    if stream.child_frame is not None and msgtype not in CHILDLESS_TYPES:
        raise BagToolError(f'child frame names the moving frame of {" or ".join(CHILDLESS_TYPES)}'
                           f' topics; topic {topic} has type {msgtype}, which names its own')
    if (stream.lookahead is not None and msgtype == TF_MESSAGE and stream.rate is None
            and stream.at_stamps is None):
        raise BagToolError(f'lookahead on a {TF_MESSAGE} topic needs --rate or --at-stamps: '
                           'the keyframe stamps of a chain are not known as it is read')
    output_type = stream.output_type or 'pose_stamped'
    smallest = OUTPUTS[output_type].message_bytes(1, Frames('', ''))
    if smallest > options.max_output_bytes:
        raise BagToolError(f'max output bytes {options.max_output_bytes} is too small: a '
                           f'{OUTPUTS[output_type].msgtype} message of one sample takes '
                           f'{smallest} bytes or more')
    return StreamOptions(
        output_type=output_type, stamps=stream.stamps or 'header',
        frames=None if stream.frames is None else tuple(stream.frames),
        max_gap_s=DEFAULT_MAX_GAP_S if stream.max_gap is None else float(stream.max_gap),
        rate_hz=None if stream.rate is None else float(stream.rate),
        child_frame=stream.child_frame or DEFAULT_CHILD_FRAME, scheme=options.scheme,
        estimation=options.estimation, samples_per_segment=options.samples_per_segment,
        max_output_bytes=options.max_output_bytes, lookahead=stream.lookahead)


def _check_arguments(topic, output_topic, options, storage):
    """Check the options every run has."""
    for name, value in (('topic', topic), ('output topic', output_topic)):
        if not isinstance(value, str) or not _TOPIC_NAME.fullmatch(value):
            raise BagToolError(f'{name} {value!r} is not a fully qualified ROS 2 topic name '
                               '(like /keyframes)')
    if options.scheme not in SCHEMES:
        raise BagToolError(f'scheme {options.scheme!r} is not one of {", ".join(SCHEMES)}')
    if options.estimation not in ESTIMATIONS:
        raise BagToolError(f'estimation {options.estimation!r} is not one of '
                           f'{", ".join(ESTIMATIONS)}')
    if not _is_count(options.samples_per_segment):
        raise BagToolError('samples per segment must be an integer >= 1, got '
                           f'{options.samples_per_segment!r}')
    if not _is_count(options.max_output_bytes):
        raise BagToolError('max output bytes must be an integer >= 1, got '
                           f'{options.max_output_bytes!r}')
    if storage not in STORAGES:
        raise BagToolError(f'storage {storage!r} is not one of {", ".join(STORAGES)}')


@dataclass(frozen=True)
class BagOptions:
    """
    Every option of a run.

    Attributes
    ----------
    topics : TopicOptions
    fit : FitOptions
    stream : StreamArguments
        The stream options (for stream topics only; ``output_type`` for any).
    storage : str
        Storage of the output bag, ``'sqlite3'`` or ``'mcap'``.

    """

    topics: TopicOptions = TopicOptions()
    fit: FitOptions = FitOptions()
    stream: StreamArguments = StreamArguments()
    storage: str = 'sqlite3'

    @classmethod
    def of(cls, **options):
        """
        Return the options of ``ratmotion_bag``'s flat names, as keywords.

        Parameters
        ----------
        **options
            Any of ``topic``, ``output_topic``, ``copy_other_topics`` (TopicOptions),
            ``scheme``, ``estimation``, ``samples_per_segment``, ``max_output_bytes``
            (FitOptions), ``output_type``, ``stamps``, ``frames``, ``max_gap``, ``rate``,
            ``at_stamps``, ``child_frame``, ``lookahead`` (StreamArguments) and ``storage``;
            the others
            keep their defaults.

        Returns
        -------
        BagOptions

        Raises
        ------
        BagToolError
            A name that is none of these.

        """
        groups = {'topics': TopicOptions, 'fit': FitOptions, 'stream': StreamArguments}
        values = {group: {} for group in groups}
        for name, value in options.items():
            group = next((g for g, kind in groups.items()
                          if name in {f.name for f in fields(kind)}), None)
            if group is not None:
                values[group][name] = value
            elif name != 'storage':
                raise BagToolError(f'{name!r} is not an option of ratmotion_bag')
        return cls(storage=options.get('storage', 'sqlite3'),
                   **{group: kind(**values[group]) for group, kind in groups.items()})


def check_options(options):
    """
    Check the options of a run as far as they can be checked without the input bag.

    Parameters
    ----------
    options : BagOptions
        The run's options.

    Raises
    ------
    BagToolError
        The first option that is wrong, by name.

    """
    _check_arguments(options.topics.topic, options.topics.output_topic, options.fit,
                     options.storage)
    _check_stream_arguments(options.stream)
