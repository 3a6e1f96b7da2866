"""
Time law of G2 segments: the monotone quintic that undoes ``phi`` to 2nd order (doc/theory.md, 9).

A G2 segment ``q(t)``, ``t in [0, 1]``, meets its knot data through a reparameterization
``phi`` (conditions (9)-(10)): near ``t = i`` it is ``lambda(t) q~(phi(t))`` with ``q~`` the
data curve. Traversed as ``q(psi(s))``, with ``s`` the segment's share of the knot interval
and ``psi`` the quintic with

    psi(0) = 0,  psi(1) = 1,  psi'(i) = 1 / phi_i',  psi''(i) = -phi_i'' / phi_i'^3,

(the derivatives of the inverse of ``phi`` at ``t = i``), every segment has at both ends the
first and second derivatives of the Hermite data in ``s``, hence in the knot parameter: the
motion is C2 in it. The geometry is unchanged where ``psi`` is monotone.

Coefficients are monomial, ``psi(s) = sum_k coeffs[:, k] s^k``: the identity
(``phi' = 1, phi'' = 0``) is then exactly ``(0, 1, 0, 0, 0, 0)`` and evaluates to ``s``
without rounding.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike

from ..segments import SegmentTable
from ...kernels import inline, kernel

# Bisections of [0, 1] before a quartic psi' that is neither certified positive by its
# Bernstein coefficients nor found non-positive at a subdivision point counts as not
# monotone: after 40 halvings the Bernstein coefficients of a piece differ from its values
# by ~1e-24 |psi'''|, far below rounding, so only a psi' whose minimum is zero to rounding
# is left undecided.
MAX_BISECTIONS = 40
# The law of a segment traversed in its own parameter, ``psi(s) = s`` without rounding.
IDENTITY = np.array([0.0, 1.0, 0.0, 0.0, 0.0, 0.0])


def segment_laws(table: SegmentTable, time_law: bool = True) -> np.ndarray:
    """
    Time law of every segment of a motion, ``(S, 6)``: G2 segments' own, the identity else.

    Parameters
    ----------
    table : SegmentTable
        The segments; ``phi`` holds ``(phi_0', phi_1', phi_0'', phi_1'')``.
    time_law : bool
        False gives every segment the identity (the raw parameterization).

    Returns
    -------
    ndarray, shape (S, 6)
        Monomial coefficients, as ``time_law_coefficients``.

    """
    laws = np.tile(IDENTITY, (len(table), 1))
    if time_law:
        g2 = np.flatnonzero(table.scheme == 'g2')
        laws[g2] = time_law_coefficients(table.phi[g2, :2], table.phi[g2, 2:])
    return laws


def time_law_coefficients(phi1: ArrayLike, phi2: ArrayLike) -> np.ndarray:
    """
    Monomial coefficients ``(K, 6)`` of every segment's ``psi``.

    Parameters
    ----------
    phi1, phi2 : ndarray, shape (K, 2)
        ``phi'`` and ``phi''`` at ``t = 0, 1`` (as ``cubic.parameters_into`` gives them);
        ``phi' > 0``.

    Returns
    -------
    ndarray, shape (K, 6)

    """
    phi1 = np.asarray(phi1, dtype=float)
    coeffs = np.empty((len(phi1), 6))
    _coefficients_kernel(phi1, np.asarray(phi2, dtype=float), coeffs)
    return coeffs


@kernel
def _coefficients_kernel(phi1, phi2, coeffs):
    """``time_law_coefficients`` into ``coeffs (K, 6)``, one segment at a time."""
    for k in range(phi1.shape[0]):
        law_into(phi1[k, 0], phi1[k, 1], phi2[k, 0], phi2[k, 1], coeffs[k])


@inline
def law_into(phi1_0: float, phi1_1: float, phi2_0: float, phi2_1: float,
             coeffs: np.ndarray) -> None:
    """One segment's ``psi`` coefficients ``(6,)`` from ``phi'`` and ``phi''`` at both ends."""
    d1_0, d1_1 = 1.0 / phi1_0, 1.0 / phi1_1
    d2_0 = -phi2_0 * (d1_0 * d1_0 * d1_0)
    d2_1 = -phi2_1 * (d1_1 * d1_1 * d1_1)
    coeffs[0] = 0.0
    coeffs[1] = d1_0
    coeffs[2] = d2_0 / 2.0
    # What the quadratic start leaves of the conditions at s = 1, for s^3, s^4, s^5 to meet.
    value = 1.0 - d1_0 - d2_0 / 2.0
    slope = d1_1 - d1_0 - d2_0
    curvature = d2_1 - d2_0
    coeffs[3] = 10.0 * value - 4.0 * slope + curvature / 2.0
    coeffs[4] = -15.0 * value + 7.0 * slope - curvature
    coeffs[5] = 6.0 * value - 3.0 * slope + curvature / 2.0


def time_law_values(coeffs: np.ndarray, segment: np.ndarray,
                    s: ArrayLike) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """
    ``psi`` and its first three derivatives for chosen segments at local parameters.

    Parameters
    ----------
    coeffs : ndarray, shape (K, 6)
        As ``time_law_coefficients`` returns them.
    segment : ndarray of int, shape (M,)
        Row of ``coeffs`` of each sample.
    s : ndarray, shape (M,)
        Local parameters in [0, 1].

    Returns
    -------
    psi, d_psi, dd_psi, ddd_psi : ndarray, shape (M,)
        ``ddd_psi`` carries a body point's third derivative (``point(order=3)``) through
        the time law.

    """
    s = np.ascontiguousarray(s, dtype=float)
    out = np.empty((4, len(s)))
    _values_kernel(np.ascontiguousarray(coeffs, dtype=float),
                   np.ascontiguousarray(segment, dtype=np.int64), s, out)
    return out[0], out[1], out[2], out[3]


@kernel
def _values_kernel(coeffs, segment, s, out):
    """``time_law_values`` into the rows of ``out (4, M)``."""
    for order in range(4):
        for m in range(s.shape[0]):
            out[order, m] = law_at(coeffs, segment[m], s[m], order)


@inline
def law_at(coeffs: np.ndarray, seg: int, s: float, order: int = 0) -> float:
    """``psi`` (or its derivative of ``order``) at ``s`` of row ``seg`` of ``coeffs (K, 6)``."""
    acc = 0.0
    for k in range(5, order - 1, -1):
        # The factor of s^(k - order) in the order-th derivative of s^k.
        factor = 1.0
        for j in range(order):
            factor *= k - j
        acc = acc * s + factor * coeffs[seg, k]
    return acc


@inline
def monotone_scratch(max_bisections: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Work arrays of ``monotone``, allocated once per kernel call."""
    return (np.empty((max_bisections + 2, 5)), np.empty(max_bisections + 2, dtype=np.int64),
            np.empty((5, 5)))


@inline
def monotone(coeffs: np.ndarray, max_bisections: int, scratch: tuple[np.ndarray, ...]) -> bool:
    """
    Whether ``psi' > 0`` on all of [0, 1] for one segment's law ``coeffs (6,)``.

    Decided on the Bernstein form of the quartic ``psi'`` by depth-first bisection: a piece
    whose Bernstein coefficients are all positive is positive (convex hull); a non-positive
    value at an end of a piece proves the contrary. Never sampled only: True is a proof. NaN
    gives False. ``scratch``: ``monotone_scratch(max_bisections)``.
    """
    stack, depth, tri = scratch
    # Bernstein coefficients of the quartic psi' on [0, 1]:
    # b_j = sum_i C(j, i) / C(4, i) a_i for psi' = sum_i a_i s^i, a_i = (i + 1) c_{i+1}.
    for j in range(5):
        acc = 0.0
        for i in range(j + 1):
            acc += _binomial(j, i) / _binomial(4, i) * ((i + 1) * coeffs[i + 1])
        stack[0, j] = acc
    depth[0] = 0
    top = 1
    positive = True
    while top > 0 and positive:
        top -= 1
        b = stack[top]
        level = depth[top]
        if not (b[0] > 0.0 and b[4] > 0.0):
            positive = False
        elif b[1] > 0.0 and b[2] > 0.0 and b[3] > 0.0:
            continue
        elif level == max_bisections:
            positive = False
        else:
            # de Casteljau at 1/2: the left piece is tri[:, 0], the right tri[4 - j, j].
            for j in range(5):
                tri[0, j] = b[j]
            for r in range(1, 5):
                for j in range(5 - r):
                    tri[r, j] = 0.5 * (tri[r - 1, j] + tri[r - 1, j + 1])
            for j in range(5):
                stack[top, j] = tri[4 - j, j]
                stack[top + 1, j] = tri[j, 0]
            depth[top] = depth[top + 1] = level + 1
            top += 2
    return positive


@inline
def _binomial(n: int, k: int) -> float:
    """``C(n, k)`` as a float, for the small sizes of a quartic."""
    value = 1.0
    for j in range(k):
        value = value * (n - j) / (j + 1)
    return value
