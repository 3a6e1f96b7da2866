"""
How the core compiles its per-segment and per-sample loops (numba, machine code from LLVM).

A G2 segment needs a few hundred flops on 4-vectors; as whole-array numpy that is hundreds
of passes over memory, each with a fixed cost per call. Compiled loops keep one segment's data
in registers (the benchmark floors: ``benchmarks/README.md``). Every kernel keeps numpy's
floating-point semantics (``error_model='numpy'``: a division by zero gives inf or NaN,
masked afterwards, instead of raising) and is compiled once per machine (``cache=True``: next
to the sources, or in the user's cache directory where those are read-only).
"""

from __future__ import annotations

import functools
from typing import Any, Callable

import numba
import numpy as np

_compile = numba.njit(cache=True, error_model='numpy', nogil=True)


class Kernel:
    """
    A loop over segments or samples, called from Python, with one memory layout.

    numba compiles one variant per array layout (C, F or strided; writable or read-only), so
    every array argument, and every array in a tuple argument, is passed C-contiguous and
    writable: arrays already so (all the outputs the callers allocate) go through as they
    are, others are copied. One variant per kernel is what ``warm_up.compile_kernels``
    compiles once per install. Tuples of arrays group a kernel's arguments by what they hold
    (a segment's local data, the guards' constants, the outputs).
    """

    def __init__(self, function: Callable[..., Any]) -> None:
        self.dispatcher = _compile(function)
        functools.update_wrapper(self, function)

    def __call__(self, *args: Any) -> Any:
        """Run the compiled loop on ``args``."""
        return self.dispatcher(*map(_one_layout, args))


def _one_layout(value: Any) -> Any:
    if isinstance(value, np.ndarray) and not value.flags.carray:
        return np.array(value, order='C')
    if isinstance(value, tuple):
        return tuple(map(_one_layout, value))
    return value


# Loops over segments or samples, called from Python.
kernel = Kernel
# Small helpers called from kernels, compiled into them.
inline = numba.njit(cache=True, error_model='numpy', inline='always')


@inline
def dot4(a: np.ndarray, b: np.ndarray) -> float:
    """Dot product of two 4-vectors (numba's ``np.dot`` calls BLAS, slow at this size)."""
    return a[0] * b[0] + a[1] * b[1] + a[2] * b[2] + a[3] * b[3]


@inline
def nan_min(a: float, b: float) -> float:
    """Smaller of two floats, NaN if either is NaN (as ``np.minimum``; Python's ``min`` is not)."""
    return a if a != a or a < b else b


@inline
def nan_max(a: float, b: float) -> float:
    """Larger of two floats, NaN if either is NaN (as ``np.maximum``)."""
    return a if a != a or a > b else b
