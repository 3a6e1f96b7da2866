"""
The standard C2 Hermite motion of degree 10: the paper's Fig. 6 baseline (doc/theory.md, 11).

Each segment's quaternion is the quintic with ``q = Q, q' = U, q'' = V`` at both ends. With
``lambda' = lambda'' = 0, phi' = 1, phi'' = 0`` it also meets the G2 conditions (9)-(10), which
makes it the fallback of G2 segments that the cubic cannot serve (doc/theory.md, section 6).
"""

from __future__ import annotations

import numpy as np

from .build import SchemeBuild
from .g2.perturbation import Perturbations
from .segments import SegmentGroup, SegmentTable
from .shape_guard import check_shape
from .translation import numerator_planes
from ..knot_data import KnotData, LocalData
from ..maths.bezier import quintic_hermite_ctrl

UNIT_PHI = np.array([1.0, 1.0, 0.0, 0.0])
_NO_LAMBDA = np.zeros((1, 4))


def quintic_group(local: LocalData, index: np.ndarray) -> SegmentGroup:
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
    q_ctrl = quintic_hermite_ctrl(local.q0, local.q1, local.dq0, local.dq1, local.ddq0,
                                  local.ddq1, index)
    # The G2 conditions with phi' = 1, phi'' = lambda' = lambda'' = 0 (module docstring).
    w_planes = numerator_planes(index, UNIT_PHI[None], _NO_LAMBDA, local)
    return SegmentGroup(index=index, q_ctrl=q_ctrl, w_ctrl=w_planes.transpose(2, 1, 0))


def build_c2(knot_data: KnotData) -> SchemeBuild:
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
