"""
Shape guard of G2 segments against the C2 quintic on the same knot data (doc/theory.md, section 6).

The rotation guard (``shape_guard``) does not see the translation: a reparameterization far
from the identity enters ``w''`` and can swing the origin far off while the rotation stays near
its arc. The C2 quintic motion on the same (perturbed) knot data meets the same data with the
identity reparameterization; on consistent data a G2 segment stays close to it. Compared at the
same times (the G2 segment through its time law, the quintic in its own parameter), the origin
may stray ``TRANSLATION_BOUND`` times the segment's length ``L = max(|C1 - C0|, h |T0|, h |T1|)``
(the chord, or the tangent length where the chord is short) and the rotation
``ROTATION_BOUND`` times ``max(arc, MIN_ARC)`` (design notes: Recorded data in the core).
"""

from __future__ import annotations

import functools

import numpy as np

from .cubic import cubic_into
from .time_law import law_at
from ..c2_quintic import UNIT_PHI
from ..translation import numerator_into, numerator_scratch
from ...kernels import inline
from ...maths.bezier import bernstein_basis, quintic_into

TRANSLATION_BOUND = 0.05
ROTATION_BOUND = 0.05
# Rotation arcs (rad) below this are measured against it: keyframes a few hundredths of a
# radian apart are within the noise of recorded rotations.
MIN_ARC = 0.05
# Interior samples per segment, at the midpoints of equal parts of the knot interval.
SAMPLES = 4


def guard_arrays() -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Return the samples, the quintic basis at them and the bounds, for ``strays``."""
    return _guard_arrays(TRANSLATION_BOUND, ROTATION_BOUND, MIN_ARC)


@functools.lru_cache(maxsize=None)
def _guard_arrays(translation_bound: float, rotation_bound: float,
                  min_arc: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """
    ``guard_arrays`` for these bounds, built once.

    Every G2 build passes them to its kernel, which only reads them (writeable arrays, the
    one layout of ``kernels.Kernel``).
    """
    s = (np.arange(SAMPLES) + 0.5) / SAMPLES
    return s, bernstein_basis(5, s), np.array([translation_bound, rotation_bound, min_arc])


@inline
def stray_scratch() -> tuple:
    """Work arrays of ``strays``, allocated once per kernel call."""
    curves = np.empty((4, 4)), np.empty((6, 4)), np.empty((6, 3)), np.empty((6, 3))
    # The quintic's parameters: phi' = 1, lambda' = lambda'' = phi'' = 0.
    unit = UNIT_PHI, np.zeros(4)
    return curves, unit, numerator_scratch(), np.empty(4), np.empty(6)


@inline
def strays(seg: int, parameters: tuple[np.ndarray, np.ndarray], laws: np.ndarray,
           law_row: int, local: tuple, arc: float, guard: tuple[np.ndarray, ...],
           scratch: tuple) -> bool:
    """
    Whether segment ``seg``'s G2 curve strays from its quintic: both curves at the samples.

    ``parameters``: every segment's ``phi, lam (S, 4)``, ``(phi_0', phi_1', phi_0'',
    phi_1'')`` and the same of ``lambda``; ``laws[law_row]``: the segment's time law;
    ``local``: ``LocalData.stacks``; ``arc``: the rotation angle between the segment's unit
    end quaternions (``shape_guard.shape_into``); ``guard``: ``guard_arrays()``;
    ``scratch``: ``stray_scratch()``. The curves are built in the loop from the local data,
    as ``g2_cubic_ctrl``, ``numerator_planes`` and ``quintic_group`` build them.
    """
    s, basis, bounds = guard
    curves, unit, numerator, b_cubic, b_quintic = scratch
    cubic_q, quintic_q, cubic_w, quintic_w = curves
    phi, lam = parameters
    (q0, q1, dq0, dq1, ddq0, ddq1), (c, dc, ddc) = local
    cubic_into(q0[seg], q1[seg], dq0[seg], dq1[seg], phi[seg, 0], phi[seg, 1], lam[seg, 0],
               lam[seg, 1], cubic_q)
    quintic_into(q0[seg], q1[seg], dq0[seg], dq1[seg], ddq0[seg], ddq1[seg], quintic_q)
    numerator_into(seg, phi[seg], lam[seg], local, numerator, cubic_w)
    numerator_into(seg, unit[0], unit[1], local, numerator, quintic_w)
    length = 0.0
    for e in range(2):
        length = max(length, np.sqrt(dc[seg, e, 0] ** 2 + dc[seg, e, 1] ** 2
                                     + dc[seg, e, 2] ** 2))
    chord = np.sqrt((c[seg, 1, 0] - c[seg, 0, 0]) ** 2 + (c[seg, 1, 1] - c[seg, 0, 1]) ** 2
                    + (c[seg, 1, 2] - c[seg, 0, 2]) ** 2)
    length = max(length, chord)
    # The rotation bound as a bound on the chord between the unit quaternions: the angle
    # between them is 4 arcsin(chord / 2).
    turn = bounds[1] * max(arc, bounds[2])
    chord2 = (2.0 * np.sin(min(turn, 2.0 * np.pi) / 4.0)) ** 2
    bound2 = (bounds[0] * length) ** 2
    for j in range(s.shape[0]):
        at = law_at(laws, law_row, s[j])
        _cubic_basis(at, b_cubic)
        _quintic_basis(at, b_quintic)
        a0, a1, a2, a3 = _point4(cubic_q, b_cubic, 4)
        w0, w1, w2 = _point3(cubic_w, b_quintic, 6)
        b0, b1, b2, b3 = _point4(quintic_q, basis[j], 6)
        x0, x1, x2 = _point3(quintic_w, basis[j], 6)
        # Summed in the order of dot4.
        ra = a0 * a0 + a1 * a1 + a2 * a2 + a3 * a3
        rb = b0 * b0 + b1 * b1 + b2 * b2 + b3 * b3
        inv_a, inv_b = 1.0 / ra, 1.0 / rb
        moved2 = ((w0 * inv_a - x0 * inv_b) ** 2 + (w1 * inv_a - x1 * inv_b) ** 2
                  + (w2 * inv_a - x2 * inv_b) ** 2)
        # Squared chord between the unit quaternions, from their dot product.
        turned2 = 2.0 - 2.0 * (a0 * b0 + a1 * b1 + a2 * b2 + a3 * b3) / np.sqrt(ra * rb)
        # Written so that NaN (an unsolved cubic) strays.
        if not (moved2 <= bound2 and turned2 <= chord2):
            return True
    return False


@inline
def _cubic_basis(t, out):
    """Cubic Bernstein basis at ``t`` into ``out (4,)``, from the powers of ``t`` and ``1 - t``."""
    m = 1.0 - t
    t2, m2 = t * t, m * m
    out[0] = m2 * m
    out[1] = 3.0 * t * m2
    out[2] = 3.0 * t2 * m
    out[3] = t2 * t


@inline
def _quintic_basis(t, out):
    """Quintic Bernstein basis at ``t`` into ``out (6,)``, as ``_cubic_basis``."""
    m = 1.0 - t
    t2, m2 = t * t, m * m
    t3, m3 = t2 * t, m2 * m
    out[0] = m3 * m2
    out[1] = 5.0 * t * (m2 * m2)
    out[2] = 10.0 * t2 * m3
    out[3] = 10.0 * t3 * m2
    out[4] = 5.0 * (t2 * t2) * m
    out[5] = t3 * t2


@inline
def _point4(ctrl, weights, size):
    """
    Return ``sum_j weights[j] ctrl[j]`` of quaternion control points ``ctrl (size, 4)``.

    The callers pass ``size`` as a literal: the compiled loop is unrolled, the sums stay in
    registers.
    """
    a0 = a1 = a2 = a3 = 0.0
    for j in range(size):
        a0 += weights[j] * ctrl[j, 0]
        a1 += weights[j] * ctrl[j, 1]
        a2 += weights[j] * ctrl[j, 2]
        a3 += weights[j] * ctrl[j, 3]
    return a0, a1, a2, a3


@inline
def _point3(ctrl, weights, size):
    """Return ``sum_j weights[j] ctrl[j]`` of points ``ctrl (size, 3)``, as ``_point4``."""
    a0 = a1 = a2 = 0.0
    for j in range(size):
        a0 += weights[j] * ctrl[j, 0]
        a1 += weights[j] * ctrl[j, 1]
        a2 += weights[j] * ctrl[j, 2]
    return a0, a1, a2
