"""
The batch tool's process-wide allocator setting: freed memory is kept for the next batch.

Every batch of ``ratmotion_bag`` allocates and frees megabytes of arrays. glibc returns free
memory at the top of its heap to the kernel as soon as more than a threshold of it is free, and
the next batch then faults every page back in, at about 2.5 us per 4 kB page on the machines
this was measured on. For the bag benchmark's 1,000 PoseArrays of 100 keyframes that was 4,600
faults per run, against 1 to 158 (usually under 10) with ``TOP_PAD_BYTES`` kept at the top
of the heap, and the best of 11 runs went from 0.23 to 0.19 s.

The setting belongs to the whole process, so only the command sets it (``bag_tool.main``),
never the library: ``process_bag`` called from another program leaves its allocator alone
(setting ``MALLOC_TOP_PAD_`` in the environment has the same effect there).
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
