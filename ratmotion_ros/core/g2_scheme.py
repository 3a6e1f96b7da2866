"""The G2 sextic scheme: perturb, solve every cubic at once, guard, fall back where needed."""

from dataclasses import replace

import numpy as np

from .c2_quintic import quintic_group, UNIT_PHI
from .g2_cubic import cramer_ratios, g2_cubic_ctrl, g2_parameters, solvable
from .perturbation import perturb_curvatures
from .segments import SegmentGroup, SegmentTable
from .shape_guard import check_shape
from .translation import hermite_weight_derivatives, translation_ctrl


def build_g2(knot_data, bridges=None):
    """
    G2 rational motion of degree 6 through all knots (Theorem 5, SPEC sections 3-5, 7).

    Parameters
    ----------
    knot_data : KnotData
        Consistent Hermite data at all knots.
    bridges : ndarray of bool, shape (N,), optional
        Segments joining independent motions stored one after the other: solved as
        degenerate, so that no condition of theirs changes the knot data.

    Returns
    -------
    groups : tuple of SegmentGroup
        Cubic segments and, where any, quintic fallback segments.
    table : SegmentTable
    knot_data : KnotData
        The data the motion interpolates, curvature quaternions perturbed.
    perturbations : Perturbations

    """
    n_seg = len(knot_data.knots) - 1
    local = knot_data.local()
    ratios = cramer_ratios(local.q0, local.q1, local.u0, local.u1, local.v0, local.v1)
    if bridges is not None:
        ratios.degenerate[bridges] = True
    v_new, perturbations = perturb_curvatures(knot_data.q, knot_data.u, knot_data.v,
                                              knot_data.h, ratios)
    if len(perturbations.knots):
        knot_data = knot_data.with_curvature(v_new)
        h2 = knot_data.h[:, None] ** 2
        local = replace(local, v0=h2 * v_new[:-1], v1=h2 * v_new[1:])
        # A knot's curvature enters only the two segments that share it.
        touched = np.unique(np.concatenate([perturbations.knots - 1, perturbations.knots]))
        touched = touched[(touched >= 0) & (touched < n_seg)]
        redo = cramer_ratios(local.q0[touched], local.q1[touched], local.u0[touched],
                             local.u1[touched], local.v0[touched], local.v1[touched])
        for field in ('d', 'degenerate', 'normal'):
            getattr(ratios, field)[touched] = getattr(redo, field)
        if bridges is not None:
            ratios.degenerate[bridges] = True
    cubic = np.flatnonzero(solvable(ratios))
    # Views rather than copies where every segment is kept (the common case).
    sel = slice(None) if len(cubic) == n_seg else cubic
    phi1, lam1, phi2, lam2 = g2_parameters(ratios.d[sel])
    q_ctrl = g2_cubic_ctrl(local.q0[sel], local.q1[sel], local.u0[sel], local.u1[sel],
                           phi1, lam1)
    shape = check_shape(q_ctrl)
    keep = shape.passed

    reason = np.where(ratios.degenerate, 'degenerate', 'unsolvable').astype('<U10')
    reason[cubic] = np.where(keep, '', 'shape')
    if not keep.all():
        cubic, q_ctrl, shape = cubic[keep], q_ctrl[keep], _take(shape, keep)
        phi1, lam1, phi2, lam2 = phi1[keep], lam1[keep], phi2[keep], lam2[keep]
        sel = cubic
    qu, uu, qv = (x[sel] for x in local.quaternion_dots())
    rd = hermite_weight_derivatives(phi1, lam1, phi2, lam2, qu, uu, qv)
    w_ctrl = translation_ctrl(rd, phi1, phi2, local.c[sel], local.t[sel], local.f[sel])
    groups = [SegmentGroup(index=cubic, q_ctrl=q_ctrl, w_ctrl=w_ctrl)]

    scheme = np.full(n_seg, 'c2_fallback', dtype='<U11')
    scheme[cubic] = 'g2'
    degree = np.full(n_seg, 10)
    degree[cubic] = 6
    phi = np.tile(UNIT_PHI, (n_seg, 1))
    phi[cubic] = np.concatenate([phi1, phi2], axis=1)
    lam = np.zeros((n_seg, 4))
    lam[cubic] = np.concatenate([lam1, lam2], axis=1)
    min_norm, max_norm = np.empty(n_seg), np.empty(n_seg)
    excursion, bound = np.empty(n_seg), np.empty(n_seg)
    min_norm[cubic], max_norm[cubic] = shape.min_norm, shape.max_norm
    excursion[cubic], bound[cubic] = shape.excursion, shape.bound

    fallback = np.flatnonzero(scheme != 'g2')
    if len(fallback):
        group, fb_shape = quintic_group(local, fallback)
        groups.append(group)
        min_norm[fallback] = fb_shape.min_norm
        max_norm[fallback] = fb_shape.max_norm
        excursion[fallback] = fb_shape.excursion
        bound[fallback] = fb_shape.bound
    table = SegmentTable(scheme=scheme, degree=degree, phi=phi, lam=lam,
                         fallback_reason=reason, min_norm=min_norm, max_norm=max_norm,
                         excursion=excursion,
                         excursion_bound=bound)
    return tuple(g for g in groups if len(g.index)), table, knot_data, perturbations


def _take(shape, mask):
    """Rows of a ShapeCheck."""
    return type(shape)(min_norm=shape.min_norm[mask], max_norm=shape.max_norm[mask],
                       excursion=shape.excursion[mask],
                       bound=shape.bound[mask])
