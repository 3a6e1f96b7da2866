"""SIGINT and SIGTERM alike: one KeyboardInterrupt in the main thread, wherever it runs."""

import os
import signal
import threading

STOP_SIGNALS = (signal.SIGINT, signal.SIGTERM)


def _stop(signum, frame):
    # Once only: a second signal must not break the clean-up that the first one started.
    for number in STOP_SIGNALS:
        signal.signal(number, signal.SIG_IGN)
    raise KeyboardInterrupt


def handle_stop_signals():
    """
    Make SIGINT and SIGTERM raise KeyboardInterrupt, once; call from the main thread.

    rclpy's own handlers must stay off (``SignalHandlerOptions.NO``): they shut the context
    down from another thread, so that an rcl call already under way (creating the node,
    publishing a large trajectory) fails with ``RCLError`` instead.
    """
    for number in STOP_SIGNALS:
        signal.signal(number, _stop)


class ExecutorWaker:
    """
    Wake the executor when a signal arrives, so that the main thread runs its handler.

    Python runs signal handlers in the main thread between bytecodes, and none while it
    waits inside rcl for work. A thread reads the byte that Python's C-level handler writes to
    the wakeup fd and triggers a guard condition of ``node``, which ends the wait.

    :param node: the rclpy node spun by the executor.
    """

    def __init__(self, node):
        self._guard = node.create_guard_condition(lambda: None)
        self._read, self._write = os.pipe()
        os.set_blocking(self._write, False)
        signal.set_wakeup_fd(self._write, warn_on_full_buffer=False)
        self._thread = threading.Thread(target=self._run, daemon=True)
        self._thread.start()

    def _run(self):
        while os.read(self._read, 64):
            self._guard.trigger()

    def close(self):
        """Stop the thread (before the node is destroyed); call from the main thread."""
        signal.set_wakeup_fd(-1)
        os.close(self._write)
        self._thread.join()
        os.close(self._read)
