"""Log throttling keyed by cause, so that one noisy cause cannot hide another."""

import time


class CauseThrottle:
    """
    Admit the first event of each cause at once and repeats at most once per period.

    rclpy's ``throttle_duration_sec`` keys on the call site, and every rejection is logged
    from one call site; this keys on the cause instead.

    :param period_s: shortest time between two admitted events of one cause, in seconds.
    :param clock: monotonic clock in seconds.
    """

    def __init__(self, period_s, clock=time.monotonic):
        self._period_s = period_s
        self._clock = clock
        self._last = {}
        self._suppressed = {}

    def admit(self, cause):
        """
        Register an event of ``cause``; return None to suppress it.

        :param cause: hashable key of the event's cause.
        :return: None if the event should not be logged, else how many events of this cause
            were suppressed since the last admitted one.
        """
        now = self._clock()
        last = self._last.get(cause)
        if last is not None and now - last < self._period_s:
            self._suppressed[cause] = self._suppressed.get(cause, 0) + 1
            return None
        self._last[cause] = now
        return self._suppressed.pop(cause, 0)
