"""
The standard C2 Hermite motion of degree 10 (SPEC section 9; the paper's Fig. 6 baseline).

Each segment's quaternion is the quintic with ``q = Q, q' = U, q'' = V`` at both ends. With
``lambda' = lambda'' = 0, phi' = 1, phi'' = 0`` it also meets the G2 conditions (9)-(10), which
makes it the fallback of G2 segments that the cubic cannot serve (SPEC section 5).
"""

import numpy as np

from .bezier import quintic_hermite_ctrl
from .perturbation import Perturbations
from .scheme_build import SchemeBuild
from .segments import SegmentGroup, SegmentTable
from .shape_guard import check_shape
from .translation import hermite_weight_derivatives, translation_ctrl

UNIT_PHI = np.array([1.0, 1.0, 0.0, 0.0])


def quintic_group(local, index):
    """
    Quintic segments for the selected ``index`` of the local data.

    Parameters
    ----------
    local : LocalData
        Segment-local Hermite data of all segments.
    index : ndarray of int, shape (K,)
        Which segments to build.

    Returns
    -------
    SegmentGroup

    """
    q_ctrl = quintic_hermite_ctrl(local.q0, local.q1, local.u0, local.u1, local.v0, local.v1,
                                  index)
    ones, zeros = np.ones((len(index), 2)), np.zeros((len(index), 2))
    # Every segment (a C2 build, or the reference of the G2 guard) needs no copy.
    part = local if len(index) == len(local.q0) else local.take(index)
    rd = hermite_weight_derivatives(ones, zeros, zeros, zeros, part.q0, part.q1, part.u0,
                                    part.u1, part.v0, part.v1)
    # Relative to the segment's first keyframe: translation-equivariant (SPEC 10).
    w_ctrl = translation_ctrl(rd, ones, zeros, part.c - part.c[:, :1], part.t, part.f)
    return SegmentGroup(index=index, q_ctrl=q_ctrl, w_ctrl=w_ctrl)


def build_c2(knot_data):
    """
    C2 quintic quaternion segments through all knots, inactive ones included.

    Returns
    -------
    SchemeBuild

    """
    n_seg = len(knot_data.knots) - 1
    group = quintic_group(knot_data.local(), np.arange(n_seg))
    shape = check_shape(group.q_ctrl)
    table = SegmentTable(scheme=np.full(n_seg, 'c2'), degree=np.full(n_seg, 10),
                         phi=np.tile(UNIT_PHI, (n_seg, 1)), lam=np.zeros((n_seg, 4)),
                         fallback_reason=np.full(n_seg, ''), min_norm=shape.min_norm,
                         max_norm=shape.max_norm, excursion=shape.excursion,
                         excursion_bound=shape.bound)
    return SchemeBuild(knot_data=knot_data, groups=(group,), table=table,
                       perturbations=Perturbations.none(), warnings=(), pieces=1)
