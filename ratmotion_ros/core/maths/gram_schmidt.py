"""
Modified Gram-Schmidt on 4-vectors, and the conditioning test of the schemes' linear systems.

Theorems 2 and 5 solve 4 x 4 systems whose columns are quaternion data; nearly dependent
columns (constant orientation, rotation about one axis) make the solution amplify rounding and
noise (doc/theory.md, section 5). Each column's part orthogonal to the columns before it,
relative to the column's length, measures this whatever the scale of the data; a system is
degenerate where the smallest such ratio is below ``DEGENERATE_RATIO``.
"""

from __future__ import annotations

import numpy as np

from ..constants import DEGENERATE_RATIO
from ..kernels import dot4, inline


@inline
def copy4(dst: np.ndarray, src: np.ndarray) -> None:
    """Copy a 4-vector (numba's slice assignment is slower at this size)."""
    for k in range(4):
        dst[k] = src[k]


@inline
def remove(x: np.ndarray, e: np.ndarray) -> float:
    """Remove from ``x`` (in place) its component along unit ``e``; return that component."""
    c = dot4(e, x)
    for k in range(4):
        x[k] -= c * e[k]
    return c


@inline
def normalise(x: np.ndarray) -> float:
    """Scale ``x`` to unit length in place; return its length."""
    length = np.sqrt(dot4(x, x))
    for k in range(4):
        x[k] /= length
    return length


@inline
def worse(worst: float, part: float, length: float) -> float:
    """Fold column ``part / length`` (0 for a zero column) into the smallest ratio so far."""
    ratio = part / length if length > 0.0 else 0.0
    # NaN (a zero column earlier) must win, as it marks the system degenerate.
    return ratio if not ratio >= worst else worst


@inline
def ill_conditioned(worst: float) -> bool:
    """Whether the smallest ratio (or NaN) marks the system as degenerate."""
    return not worst >= DEGENERATE_RATIO
