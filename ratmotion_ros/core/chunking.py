"""
Running per-segment kernels over blocks of segments.

Whole-array numpy on 1e5 segments streams every temporary through main memory; blocks of a
few thousand segments keep them in cache, which measured 3x faster for the G2 solve.
"""

from dataclasses import fields, is_dataclass
import functools

import numpy as np

CHUNK = 4096


def by_chunks(func):
    """
    Apply ``func`` to blocks of its array arguments and join the results along axis 0.

    ``func`` must treat the rows of its arguments (all of the same length) independently
    and return an array, a tuple of arrays or a dataclass of arrays, each with one row per
    input row.
    """
    @functools.wraps(func)
    def wrapper(*arrays):
        n = len(arrays[0])
        if n <= CHUNK:
            return func(*arrays)
        return _join([func(*(a[i:i + CHUNK] for a in arrays)) for i in range(0, n, CHUNK)])
    return wrapper


def _join(parts):
    first = parts[0]
    if isinstance(first, tuple):
        return tuple(_join(list(p)) for p in zip(*parts))
    if is_dataclass(first):
        return type(first)(**{f.name: _join([getattr(p, f.name) for p in parts])
                              for f in fields(first)})
    return np.concatenate(parts)
