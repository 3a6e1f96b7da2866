"""
Shape guard of G2 segments against the C2 quintic on the same knot data (SPEC section 10).

The rotation guard (``shape_guard``) does not see the translation: a reparameterization far
from the identity enters ``w''`` and can swing the origin far off while the rotation stays near
its arc. The C2 quintic motion on the same (perturbed) knot data meets the same data with the
identity reparameterization; on consistent data a G2 segment stays close to it. Compared at the
same times (the G2 segment through its time law, the quintic in its own parameter), the origin
may stray ``TRANSLATION_BOUND`` times the segment's length ``L = max(|C1 - C0|, h |T0|, h |T1|)``
(the chord, or the tangent length where the chord is short) and the rotation
``ROTATION_BOUND`` times ``max(arc, MIN_ARC)`` (design notes: Recorded data).
"""

import numpy as np

from .bezier import bezier_on_grid, bezier_on_rows
from .time_law import time_law_values

TRANSLATION_BOUND = 0.05
ROTATION_BOUND = 0.05
# Rotation arcs (rad) below this are measured against it: keyframes a few hundredths of a
# radian apart are within the noise of recorded rotations.
MIN_ARC = 0.05
# Interior samples per segment, at the midpoints of equal parts of the knot interval.
SAMPLES = 8


def strays_from_quintic(cubic, quintic, laws, local):
    """
    Which G2 segments stray from the C2 quintic, ``(K,)`` bool.

    Parameters
    ----------
    cubic, quintic : SegmentGroup
        The G2 segments and the quintics of the same segments (same ``index``).
    laws : ndarray, shape (K, 6)
        Time law of each G2 segment (``time_law_coefficients``).
    local : LocalData
        Segment-local data of these segments.

    """
    k = len(cubic.index)
    s = (np.arange(SAMPLES) + 0.5) / SAMPLES
    t = time_law_values(laws, np.repeat(np.arange(k), SAMPLES), np.tile(s, k))[0]
    t = t.reshape(k, SAMPLES)
    q_g2, q_c2 = bezier_on_rows(cubic.q_ctrl, t), bezier_on_grid(quintic.q_ctrl, s)
    c_g2 = bezier_on_rows(cubic.w_ctrl, t) / np.einsum('kmd,kmd->km', q_g2, q_g2)[..., None]
    c_c2 = bezier_on_grid(quintic.w_ctrl, s) / np.einsum('kmd,kmd->km', q_c2, q_c2)[..., None]
    length = np.maximum(np.linalg.norm(local.c[:, 1] - local.c[:, 0], axis=-1),
                        np.linalg.norm(local.t, axis=-1).max(axis=-1))
    moved = np.linalg.norm(c_g2 - c_c2, axis=-1).max(axis=-1)
    a = q_g2 / np.linalg.norm(q_g2, axis=-1, keepdims=True)
    b = q_c2 / np.linalg.norm(q_c2, axis=-1, keepdims=True)
    turned = 4.0 * np.arctan2(np.linalg.norm(a - b, axis=-1),
                              np.linalg.norm(a + b, axis=-1)).max(axis=-1)
    arc = 4.0 * np.arctan2(np.linalg.norm(local.q1 - local.q0, axis=-1),
                           np.linalg.norm(local.q1 + local.q0, axis=-1))
    with np.errstate(invalid='ignore'):
        return ~((moved <= TRANSLATION_BOUND * length)
                 & (turned <= ROTATION_BOUND * np.maximum(arc, MIN_ARC)))
