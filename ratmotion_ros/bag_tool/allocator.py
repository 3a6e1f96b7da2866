"""
Opt-in allocator setting for a program that converts bag after bag: freed memory is kept.

Every batch of :func:`~ratmotion_ros.bag_tool.processing.process_bag` allocates and frees
megabytes of arrays. glibc returns free memory at the top of its heap to the kernel as soon as
more than a threshold of it is free, and the next batch then faults every page in again.
:func:`keep_freed_memory` keeps up to ``TOP_PAD_BYTES`` of it instead. It pays in a process
that runs several conversions one after the other, not in a single run, so neither
``process_bag`` nor the ``ratmotion_bag`` command makes the setting (doc/design-notes.md, Bag
tool). It belongs to the whole process: call it once, at the start of the program (setting
``MALLOC_TOP_PAD_`` in the environment has the same effect).
"""

import ctypes

# glibc's mallopt parameter number for the top pad (malloc.h).
M_TOP_PAD = -2
TOP_PAD_BYTES = 64 << 20


def keep_freed_memory(pad_bytes=TOP_PAD_BYTES):
    """
    Keep up to ``pad_bytes`` of freed memory at the top of the heap (glibc only).

    Parameters
    ----------
    pad_bytes : int
        Bytes the heap keeps from the kernel when it shrinks, and asks for beyond each need
        when it grows.

    Returns
    -------
    bool
        Whether the C library took the setting; False where it has no ``mallopt`` (macOS,
        Windows) or refused it.

    """
    try:
        mallopt = ctypes.CDLL(None).mallopt
    except (AttributeError, OSError, TypeError):
        return False
    mallopt.argtypes, mallopt.restype = (ctypes.c_int, ctypes.c_int), ctypes.c_int
    return bool(mallopt(M_TOP_PAD, pad_bytes))
