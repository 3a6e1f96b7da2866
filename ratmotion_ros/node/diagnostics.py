"""What the node reports on ``/diagnostics`` after each input."""

from dataclasses import dataclass

from diagnostic_msgs.msg import DiagnosticArray
from diagnostic_msgs.msg import DiagnosticStatus
from diagnostic_msgs.msg import KeyValue


@dataclass(frozen=True)
class InputReport:
    """
    Outcome of one keyframe message.

    Attributes
    ----------
    topic : str
        Input topic the message came on.
    keyframes : int
        Number of keyframes in the message (0 when it could not be decoded).
    segments : int
        Segments of the motion; 0 for a rejected input.
    output_poses : int
        Poses published on ``trajectory``; 0 for a rejected input.
    perturbed_knots, fallback_segments : tuple of int
        What the core changed to make the motion solvable.
    warnings : tuple of str
        The core's warnings.
    processing_ms : float
        Time from receiving the bytes to publishing the result, in milliseconds.
    rejection : str
        Why the input was rejected; empty when it was served.

    """

    topic: str
    keyframes: int
    segments: int = 0
    output_poses: int = 0
    perturbed_knots: tuple = ()
    fallback_segments: tuple = ()
    warnings: tuple = ()
    processing_ms: float = 0.0
    rejection: str = ''

    @property
    def level(self):
        """ERROR when rejected, WARN when the core perturbed data or fell back, else OK."""
        if self.rejection:
            return DiagnosticStatus.ERROR
        if self.perturbed_knots or self.fallback_segments:
            return DiagnosticStatus.WARN
        return DiagnosticStatus.OK

    @property
    def summary(self):
        """One-line message of the diagnostic status."""
        if self.rejection:
            return 'rejected: ' + self.rejection
        parts = []
        if self.perturbed_knots:
            parts.append('perturbed knots %s' % _joined(self.perturbed_knots))
        if self.fallback_segments:
            parts.append('fallback segments %s' % _joined(self.fallback_segments))
        return '; '.join(parts) if parts else 'ok'


def _joined(values):
    return ', '.join(str(value) for value in values)


def diagnostic_array(report, name, hardware_id, stamp):
    """
    Build the ``DiagnosticArray`` of one input.

    :param report: the :class:`InputReport`.
    :param name: status name, e.g. ``'ratmotion: keyframes'``.
    :param hardware_id: fully qualified node name.
    :param stamp: ``builtin_interfaces/Time`` of the array header.
    :return: ``diagnostic_msgs/DiagnosticArray`` with one status.
    """
    values = {
        'topic': report.topic,
        'keyframes': str(report.keyframes),
        'segments': str(report.segments),
        'output poses': str(report.output_poses),
        'perturbed knots': _joined(report.perturbed_knots),
        'fallback segments': _joined(report.fallback_segments),
        'warnings': ' | '.join(report.warnings),
        'processing time ms': '%.3f' % report.processing_ms,
    }
    status = DiagnosticStatus(
        level=report.level, name=name, message=report.summary, hardware_id=hardware_id,
        values=[KeyValue(key=key, value=value) for key, value in values.items()])
    array = DiagnosticArray(status=[status])
    array.header.stamp = stamp
    return array
