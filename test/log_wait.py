# Copyright 2026 ratmotion_ros developers
#
# Licensed under the Apache License, Version 2.0 (the "License").

"""Waiting for a line in a process's log, given up as soon as the process exits."""

import time


def wait_for_text(read_log, process, text, timeout):
    """
    Poll ``read_log()`` until it holds ``text``; return whether it does.

    :param read_log: callable returning everything the process logged so far.
    :param process: its ``subprocess.Popen``; the wait ends when it exits.
    :param text: substring to look for.
    :param timeout: seconds to wait at most.
    """
    deadline = time.monotonic() + timeout
    # Polled: a log file is the only sign of a process's progress (compiling, at worst).
    while text not in read_log() and process.poll() is None and time.monotonic() < deadline:
        time.sleep(0.05)
    return text in read_log()
