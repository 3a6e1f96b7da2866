"""What the node reports on ``/diagnostics``: one status per input topic, kept up to date."""

from dataclasses import dataclass

from diagnostic_msgs.msg import DiagnosticArray
from diagnostic_msgs.msg import DiagnosticStatus
from diagnostic_msgs.msg import KeyValue
import numpy as np

from ..core.constants import DEGENERATE_FALLBACK, PAUSE_FALLBACK

# Indices listed in a status (and a log line); the rest are counted, so that a status stays
# small whatever the input's length.
SHOWN_INDICES = 10


@dataclass(frozen=True)
class Indices:
    """
    A list of segment or knot indices, shortened to its first ``SHOWN_INDICES``.

    Attributes
    ----------
    count : int
        Length of the whole list.
    head : tuple of int
        Its first ``SHOWN_INDICES`` entries.

    """

    count: int = 0
    head: tuple = ()

    @classmethod
    def of(cls, indices):
        """Shorten an index array (any integer array_like)."""
        indices = np.asarray(indices, dtype=np.int64).ravel()
        return cls(len(indices), tuple(indices[:SHOWN_INDICES].tolist()))

    def __str__(self):
        text = ', '.join(map(str, self.head))
        if self.count > len(self.head):
            text += ' ... (%d in all)' % self.count
        return text


@dataclass(frozen=True)
class InputReport:
    """
    Outcome of one keyframe message.

    Attributes
    ----------
    keyframes : int
        Keyframes in the message (0 when it could not be decoded).
    segments : int
        Segments of the motion; 0 for a rejected input.
    output_poses : int
        Poses published on ``trajectory``; 0 for a rejected input.
    perturbed_knots : Indices
        Knots whose curvature data the core changed.
    degenerate_segments : Indices
        Segments that fell back on degenerate data (an expected path, level OK).
    pause_segments : Indices
        Segments at or next to a pause, C2 quintics (an expected path, level OK).
    fallback_segments : tuple of (str, Indices)
        Other fallbacks, by the core's reason (e.g. ``'shape'``).
    warnings : tuple of str
        The core's warnings, at most ``SHOWN_INDICES``.
    warning_count : int
        How many warnings the core gave.
    processing_ms : float
        Time from receiving the bytes to publishing the result, in milliseconds.
    rejection : str
        Why the input was rejected; empty when it was served.

    """

    keyframes: int = 0
    segments: int = 0
    output_poses: int = 0
    perturbed_knots: Indices = Indices()
    degenerate_segments: Indices = Indices()
    pause_segments: Indices = Indices()
    fallback_segments: tuple = ()
    warnings: tuple = ()
    warning_count: int = 0
    processing_ms: float = 0.0
    rejection: str = ''

    @classmethod
    def served(cls, keyframes, motion, output_poses, processing_ms):
        """
        Report a served input from the core's motion and its ``MotionReport``.

        :param keyframes: keyframes in the message.
        :param motion: the ``SplineMotion`` published.
        :param output_poses: poses published.
        :param processing_ms: milliseconds from receiving to publishing.
        """
        reasons = motion.segments.fallback_reason
        expected = (reasons == '') | (reasons == DEGENERATE_FALLBACK) | (reasons == PAUSE_FALLBACK)
        others = sorted(set(reasons[~expected].tolist()))
        warnings = motion.report.warnings
        return cls(keyframes, segments=len(motion.segments), output_poses=output_poses,
                   perturbed_knots=Indices.of(motion.report.perturbed_knots),
                   degenerate_segments=Indices.of(np.flatnonzero(reasons == DEGENERATE_FALLBACK)),
                   pause_segments=Indices.of(np.flatnonzero(reasons == PAUSE_FALLBACK)),
                   fallback_segments=tuple((reason, Indices.of(np.flatnonzero(reasons == reason)))
                                           for reason in others),
                   warnings=tuple(warnings[:SHOWN_INDICES]), warning_count=len(warnings),
                   processing_ms=processing_ms)

    @property
    def level(self):
        """ERROR if rejected, WARN on perturbed knots or unexpected fallbacks, else OK."""
        if self.rejection:
            return DiagnosticStatus.ERROR
        if self.perturbed_knots.count or self.fallback_segments:
            return DiagnosticStatus.WARN
        return DiagnosticStatus.OK

    def adjustments(self):
        """Return what the core changed or fell back on, one phrase each (lists shortened)."""
        parts = []
        if self.perturbed_knots.count:
            parts.append('%d perturbed knots [%s]' % (self.perturbed_knots.count,
                                                      self.perturbed_knots))
        for reason, indices in self.fallback_segments:
            parts.append('%d %s fallback segments [%s]' % (indices.count, reason, indices))
        if self.degenerate_segments.count:
            parts.append('%d degenerate segments' % self.degenerate_segments.count)
        if self.pause_segments.count:
            parts.append('%d pause segments' % self.pause_segments.count)
        return parts

    @property
    def summary(self):
        """One-line message of the diagnostic status."""
        if self.rejection:
            return 'rejected: ' + self.rejection
        parts = self.adjustments()
        return 'served' + (': ' + '; '.join(parts) if parts else '')

    def values(self):
        """Return the report's key-value pairs as ``{key: str}``."""
        warnings = ' | '.join(self.warnings)
        if self.warning_count > len(self.warnings):
            warnings += ' ... (%d in all)' % self.warning_count
        return {
            'keyframes': str(self.keyframes),
            'segments': str(self.segments),
            'output poses': str(self.output_poses),
            'perturbed knots': str(self.perturbed_knots),
            'degenerate segments': str(self.degenerate_segments),
            'pause segments': str(self.pause_segments),
            'fallback segments': '; '.join('%s: %s' % (reason, indices)
                                           for reason, indices in self.fallback_segments),
            'warnings': warnings,
            'processing time ms': '%.3f' % self.processing_ms,
            'rejection': self.rejection,
        }


class InputCounters:
    """
    Running state of one input topic: its last outcome and what happened to its messages.

    Attributes
    ----------
    topic : str
        Input topic.
    served, rejected : int
        Inputs answered with a trajectory, and inputs rejected.
    lost : int
        Messages the middleware reports lost (the subscription's message-lost event).
    dropped : int
        Messages a publisher sent that the node never took: gaps in the publication
        sequence numbers, counted while exactly one publisher is matched.
    last : InputReport or None
        Outcome of the last input.
    last_time : float or None
        Monotonic time (s) at which the last input was received.

    """

    def __init__(self, topic):
        self.topic = topic
        self.served = 0
        self.rejected = 0
        self.lost = 0
        self.dropped = 0
        self.last = None
        self.last_time = None
        self._sequence = None

    def note_sequence(self, sequence, publishers):
        """
        Count the messages skipped before this one.

        Sequence numbers of different publishers cannot be told apart (rclpy gives no
        publisher id), so a gap counts only while one publisher is matched; a number that
        does not increase starts over (a new publisher).

        :param sequence: publication sequence number of the message, or None if the
            middleware gives none.
        :param publishers: publishers matched with the subscription now.
        """
        if sequence is None:
            return
        if self._sequence is not None and publishers == 1 and sequence > self._sequence + 1:
            self.dropped += sequence - self._sequence - 1
        self._sequence = sequence

    def record(self, report, now):
        """
        Keep the outcome of one input.

        :param report: its :class:`InputReport`.
        :param now: monotonic time (s) at which it was received.
        """
        if report.rejection:
            self.rejected += 1
        else:
            self.served += 1
        self.last = report
        self.last_time = now

    def status(self, name, hardware_id, now):
        """
        Build this topic's ``DiagnosticStatus``.

        :param name: status name, e.g. ``'ratmotion: keyframes'``.
        :param hardware_id: fully qualified node name.
        :param now: monotonic time (s), for the age of the last input.
        :return: ``diagnostic_msgs/DiagnosticStatus``.
        """
        values = {
            'topic': self.topic,
            'last input': 'none yet',
            'last input age s': '',
            'served': str(self.served),
            'rejected': str(self.rejected),
            'lost': str(self.lost),
            'dropped': str(self.dropped),
        }
        if self.last is None:
            level, message = DiagnosticStatus.OK, 'waiting for input'
        else:
            level, message = self.last.level, self.last.summary
            values['last input'] = 'rejected' if self.last.rejection else 'served'
            values['last input age s'] = '%.1f' % (now - self.last_time)
            values.update(self.last.values())
        return DiagnosticStatus(
            level=level, name=name, message=message, hardware_id=hardware_id,
            values=[KeyValue(key=key, value=value) for key, value in values.items()])


def diagnostic_array(statuses, stamp):
    """
    Wrap statuses in a ``DiagnosticArray``.

    :param statuses: ``DiagnosticStatus`` list, one per input topic.
    :param stamp: ``builtin_interfaces/Time`` of the array header.
    :return: ``diagnostic_msgs/DiagnosticArray``.
    """
    array = DiagnosticArray(status=list(statuses))
    array.header.stamp = stamp
    return array
