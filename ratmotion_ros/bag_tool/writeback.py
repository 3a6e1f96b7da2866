"""
Early writeback of a bag being written: the disk works while the next batch is computed.

rosbags writes a whole sqlite3 bag in one transaction, and its commit at close waits for every
page to reach the disk: 50 to 80 ms for a 55 MB bag here, the largest single cost of the IO
baseline, during which nothing else runs. Asking the kernel to start writing the pages out after
each batch (Linux ``sync_file_range`` with ``SYNC_FILE_RANGE_WRITE``: start, do not wait) moves
that work under the computation of the batches that follow, and the commit then waits for the
last batch only (10 ms). Durability is unchanged: the commit still syncs everything. Where the
call does not exist (other systems), nothing is done.
"""

import ctypes
import os

# linux/fs.h: start writeback of the dirty pages of the range, without waiting for it.
SYNC_FILE_RANGE_WRITE = 2
_SUFFIXES = ('.db3', '.mcap')


def _sync_file_range():
    try:
        function = ctypes.CDLL(None, use_errno=True).sync_file_range
    except (AttributeError, OSError, TypeError):
        return None
    function.argtypes = (ctypes.c_int, ctypes.c_int64, ctypes.c_int64, ctypes.c_uint)
    function.restype = ctypes.c_int
    return function


_SYNC_FILE_RANGE = _sync_file_range()


def start_writeback(bag_dir):
    """
    Start writing the storage files of ``bag_dir`` to disk, without waiting for it.

    Parameters
    ----------
    bag_dir : pathlib.Path
        Directory of a bag being written.

    Returns
    -------
    int
        Files whose writeback was started (0 where the system has no ``sync_file_range``).

    """
    if _SYNC_FILE_RANGE is None:
        return 0
    started = 0
    for path in bag_dir.iterdir():
        if path.suffix not in _SUFFIXES:
            continue
        fd = os.open(path, os.O_RDONLY)
        try:
            # Offset 0 and length 0: the whole file, however far it has grown.
            started += _SYNC_FILE_RANGE(fd, 0, 0, SYNC_FILE_RANGE_WRITE) == 0
        finally:
            os.close(fd)
    return started
