"""Stamps: nanoseconds as messages carry them, and the seconds the core's knots are in."""

from typing import Union

import numpy as np

NS_PER_S = 1_000_000_000
INT32_MIN = -2 ** 31
INT32_MAX = 2 ** 31 - 1
UINT32_MAX = 2 ** 32 - 1
# The span of ROS times (``builtin_interfaces/msg/Time``, seconds from 0 to the int32 maximum):
# no duration between two of them is longer, and a period or gap past it does not fit the
# nanosecond arithmetic of stamps.
MAX_DURATION_NS = (INT32_MAX + 1) * NS_PER_S


def relative_seconds(stamps_ns: np.ndarray) -> np.ndarray:
    """
    Seconds after the first stamp: the knots of timed keyframes.

    Relative, because float64 epoch seconds would lose sub-microsecond resolution.

    Parameters
    ----------
    stamps_ns : ndarray of int64, shape (N,)
        Stamps in nanoseconds, ``N >= 1``.

    Returns
    -------
    ndarray of float, shape (N,)

    """
    return seconds_after(stamps_ns[:1], stamps_ns)


def seconds_after(first_ns: Union[int, np.ndarray], stamps_ns: np.ndarray) -> np.ndarray:
    """
    Seconds from ``first_ns`` to each stamp: knots relative to a chosen stamp.

    Parameters
    ----------
    first_ns : int or ndarray of int64
        The stamp of second 0, in nanoseconds.
    stamps_ns : ndarray of int64, shape (N,)
        Stamps in nanoseconds.

    Returns
    -------
    ndarray of float, shape (N,)

    """
    return (stamps_ns - first_ns) / NS_PER_S


def stamps_after(first_ns: int, seconds: np.ndarray) -> np.ndarray:
    """
    Nanosecond stamps ``seconds`` after ``first_ns``, rounded to the nanosecond.

    The inverse of ``relative_seconds``.

    Parameters
    ----------
    first_ns : int
        Stamp of knot 0, in nanoseconds.
    seconds : ndarray of float, shape (M,)
        Knot parameters in seconds after ``first_ns``.

    Returns
    -------
    ndarray of int64, shape (M,)

    """
    return first_ns + np.rint(seconds * NS_PER_S).astype(np.int64)


def duration_ns(seconds: float) -> int:
    """
    Return a duration in seconds as integer nanoseconds, rounded.

    Parameters
    ----------
    seconds : float
        At most ``MAX_DURATION_NS`` in nanoseconds (the callers check it).

    Returns
    -------
    int

    """
    return int(round(seconds * NS_PER_S))
