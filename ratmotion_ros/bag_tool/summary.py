"""What a run of the bag tool did: its counts as it goes (``Tally``), then its ``BagSummary``."""

from dataclasses import dataclass
import time

import numpy as np

from ..core.constants import DEGENERATE_FALLBACK, FALLBACK_REASONS, PAUSE_FALLBACK


@dataclass(frozen=True)
class SkippedMessage:
    """
    A keyframe message that produced no trajectory.

    Attributes
    ----------
    index : int
        Position of the message among the topic's messages, from 0.
    timestamp_ns : int
        Its receive timestamp in the bag.
    reason : str
        Why it was skipped.

    """

    index: int
    timestamp_ns: int
    reason: str


@dataclass(frozen=True)
class BagSummary:
    """
    Outcome of :func:`process_bag`.

    Attributes
    ----------
    output_bag : str
        The bag written.
    topic, msgtype, output_topic : str
        Input topic, its message type (also the output's) and the output topic.
    processed : int
        Keyframe messages read.
    written : int
        Trajectory messages written.
    skipped : tuple of SkippedMessage
        Messages that gave no trajectory, with their reasons.
    output_poses : int
        Poses in all trajectories together.
    perturbed_knots : int
        Knots whose curvature data the core changed, over all messages.
    fallback_segments : int
        Segments built by the fallback construction for a reason other than degenerate data
        or a pause (expected paths, counted apart), over all messages.
    adjusted_messages : int
        Messages (motions, for a stream topic) with at least one perturbed knot or one of the
        ``fallback_segments``.
    warnings : tuple of str
        The core's notes, each prefixed with the message index.
    copied : int
        Messages of other topics copied byte for byte.
    elapsed_s : float
        Wall time of the run.
    output_msgtype : str
        The output's message type (the input's for PoseArray and Path).
    stream : StreamReport or None
        For a stream topic: its keyframes, motions, gaps, duplicates, conflicts, requested
        stamps and skipped motions.
    fallback_reasons : tuple of (str, int)
        The ``fallback_segments`` by the core's reason (e.g. ``('shape', 1)``), sorted by
        reason.
    degenerate_segments, pause_segments : int
        The segments that fell back on degenerate data (a rotation about one fixed axis, as
        every planar motion has) or at a pause.

    """

    output_bag: str
    topic: str
    msgtype: str
    output_topic: str
    processed: int
    written: int
    skipped: tuple
    output_poses: int
    perturbed_knots: int
    fallback_segments: int
    adjusted_messages: int
    warnings: tuple
    copied: int
    elapsed_s: float
    output_msgtype: str = ''
    stream: object = None
    fallback_reasons: tuple = ()
    degenerate_segments: int = 0
    pause_segments: int = 0


class Tally:
    """Counts of a run, turned into a BagSummary at the end."""

    def __init__(self):
        self.processed = self.written = self.copied = self.output_poses = 0
        self.perturbed_knots = self.fallback_segments = self.adjusted_messages = 0
        self.skipped = []
        self.warnings = []
        self.output_msgtype = ''
        self.stream = None
        self.fallback_reasons = {}
        self.degenerate_segments = self.pause_segments = 0
        # Messages of other topics not copied: their receive times are negative.
        self.uncopied = 0

    def add(self, conversion, timestamp):
        """Count one keyframe message: its trajectory, or why it was skipped."""
        index = self.processed
        self.processed += 1
        if conversion.data is None:
            self.skipped.append(SkippedMessage(index, timestamp, conversion.skip_reason))
            return
        self.written += 1
        self.output_poses += conversion.output_poses
        self.add_report(f'message {index}', conversion.perturbed_knots,
                        conversion.fallback_reasons, conversion.warnings)

    def add_report(self, label, perturbed_knots, fallback_reasons, warnings):
        """Count what the core changed in one motion; degenerate and pause segments apart."""
        # One comparison per reason, not a sort: a motion of a million segments may fall back
        # on every one (a planar robot's are all degenerate).
        fallback_reasons = np.asarray(fallback_reasons)
        unexpected = 0
        for reason in FALLBACK_REASONS:
            count = int(np.count_nonzero(fallback_reasons == reason))
            if not count:
                continue
            if reason == DEGENERATE_FALLBACK:
                self.degenerate_segments += count
            elif reason == PAUSE_FALLBACK:
                self.pause_segments += count
            else:
                self.fallback_reasons[reason] = self.fallback_reasons.get(reason, 0) + count
                unexpected += count
        self.perturbed_knots += len(perturbed_knots)
        self.fallback_segments += unexpected
        self.adjusted_messages += bool(len(perturbed_knots) or unexpected)
        self.warnings.extend(f'{label}: {text}' for text in warnings)


def bag_summary(tally, output_bag, topic, msgtype, output_topic, start):
    """Return the ``BagSummary`` of a run's ``Tally``; ``start`` its ``perf_counter``."""
    uncopied = (f'{tally.uncopied} messages of other topics were not copied: their receive '
                'times are negative, which no bag log time can hold',) if tally.uncopied else ()
    return BagSummary(
        output_bag=str(output_bag), topic=topic, msgtype=msgtype,
        output_topic=output_topic, processed=tally.processed, written=tally.written,
        skipped=tuple(tally.skipped), output_poses=tally.output_poses,
        perturbed_knots=tally.perturbed_knots, fallback_segments=tally.fallback_segments,
        adjusted_messages=tally.adjusted_messages, warnings=tuple(tally.warnings) + uncopied,
        copied=tally.copied, elapsed_s=time.perf_counter() - start,
        output_msgtype=tally.output_msgtype, stream=tally.stream,
        fallback_reasons=tuple(sorted(tally.fallback_reasons.items())),
        degenerate_segments=tally.degenerate_segments, pause_segments=tally.pause_segments)
