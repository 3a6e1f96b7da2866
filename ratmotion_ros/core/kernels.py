"""
How the core compiles its per-segment and per-sample loops (numba, machine code from LLVM).

A G2 segment needs a few hundred flops on 4-vectors; as whole-array numpy that is hundreds
of passes over memory, each with a fixed cost per call. Compiled loops keep one segment's data
in registers (the benchmark floors: ``benchmarks/README.md``). Every kernel keeps numpy's
floating-point semantics (``error_model='numpy'``: a division by zero gives inf or NaN,
masked afterwards, instead of raising) and is compiled once per machine (``cache=True``: next
to the sources, or in the user's cache directory where those are read-only).
"""

import numba

# Loops over segments or samples, called from Python.
kernel = numba.njit(cache=True, error_model='numpy', nogil=True)
# Small helpers called from kernels, compiled into them.
inline = numba.njit(cache=True, error_model='numpy', inline='always')


@inline
def dot4(a, b):
    """Dot product of two 4-vectors (numba's ``np.dot`` calls BLAS, slow at this size)."""
    return a[0] * b[0] + a[1] * b[1] + a[2] * b[2] + a[3] * b[3]


@inline
def nan_min(a, b):
    """Smaller of two floats, NaN if either is NaN (as ``np.minimum``; Python's ``min`` is not)."""
    return a if a != a or a < b else b


@inline
def nan_max(a, b):
    """Larger of two floats, NaN if either is NaN (as ``np.maximum``)."""
    return a if a != a or a > b else b
