"""
The standard C2 Hermite motion of degree 10 (SPEC section 9; the paper's Fig. 6 baseline).

Each segment's quaternion is the quintic with ``q = Q, q' = U, q'' = V`` at both ends. With
``lambda' = lambda'' = 0, phi' = 1, phi'' = 0`` it also meets the G2 conditions (9)-(10), which
makes it the fallback of G2 segments that the cubic cannot serve (SPEC section 5).
"""

import numpy as np

from .bezier import quintic_hermite_ctrl
from .segments import SegmentGroup, SegmentTable
from .shape_guard import check_shape
from .translation import hermite_weight_derivatives, translation_ctrl

UNIT_PHI = np.array([1.0, 1.0, 0.0, 0.0])


def quintic_group(local, index):
    """
    Quintic segments for the selected ``index`` of the local data, and their shape check.

    Parameters
    ----------
    local : LocalData
        Segment-local Hermite data of all segments.
    index : ndarray of int, shape (K,)
        Which segments to build.

    Returns
    -------
    SegmentGroup
    ShapeCheck

    """
    q_ctrl = quintic_hermite_ctrl(*local.quaternion_ends(index))
    ones, zeros = np.ones((len(index), 2)), np.zeros((len(index), 2))
    quaternions = (x[index] for x in (local.q0, local.q1, local.u0, local.u1, local.v0,
                                      local.v1))
    rd = hermite_weight_derivatives(ones, zeros, zeros, zeros, *quaternions)
    w_ctrl = translation_ctrl(rd, ones, zeros, local.c[index], local.t[index], local.f[index])
    return SegmentGroup(index=index, q_ctrl=q_ctrl, w_ctrl=w_ctrl), check_shape(q_ctrl)


def build_c2(knot_data):
    """
    C2 quintic quaternion segments through all knots.

    Returns
    -------
    groups : tuple of SegmentGroup
    table : SegmentTable

    """
    n_seg = len(knot_data.knots) - 1
    group, shape = quintic_group(knot_data.local(), np.arange(n_seg))
    table = SegmentTable(scheme=np.full(n_seg, 'c2'), degree=np.full(n_seg, 10),
                         phi=np.tile(UNIT_PHI, (n_seg, 1)), lam=np.zeros((n_seg, 4)),
                         fallback_reason=np.full(n_seg, ''), min_norm=shape.min_norm,
                         max_norm=shape.max_norm, excursion=shape.excursion,
                         excursion_bound=shape.bound)
    return (group,), table
