"""The G2 sextic scheme: perturb, solve every cubic at once, guard, fall back where needed."""

from dataclasses import replace

import numpy as np

from .c2_quintic import quintic_group, UNIT_PHI
from .chunking import by_chunks
from .g2_cubic import cramer_ratios, g2_cubic_ctrl, g2_parameters, solvable
from .perturbation import perturb_curvatures
from .segments import SegmentGroup, SegmentTable
from .shape_guard import check_shape, ShapeCheck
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
    # Every segment is solved as if solvable (the others give NaN and are masked out), in
    # one pass over blocks of segments.
    with np.errstate(invalid='ignore', divide='ignore'):
        phi, lam, q_ctrl, w_ctrl, min_norm, max_norm, excursion, bound = _solve_cubics(
            local.q0, local.q1, local.u0, local.u1, local.v0, local.v1, ratios.d, local.c,
            local.t, local.f)
    shape = ShapeCheck(min_norm=min_norm, max_norm=max_norm, excursion=excursion, bound=bound)
    ok = solvable(ratios)
    reason = np.where(ratios.degenerate, 'degenerate', 'unsolvable').astype('<U10')
    reason[ok] = np.where(shape.passed[ok], '', 'shape')
    ok &= shape.passed
    cubic = np.flatnonzero(ok)
    if len(cubic) < n_seg:
        # np.take gathers rows several times faster than fancy indexing.
        q_ctrl, w_ctrl = np.take(q_ctrl, cubic, axis=0), np.take(w_ctrl, cubic, axis=0)
        phi[~ok], lam[~ok] = UNIT_PHI, 0.0
    groups = [SegmentGroup(index=cubic, q_ctrl=q_ctrl, w_ctrl=w_ctrl)]
    scheme = np.where(ok, 'g2', 'c2_fallback')
    degree = np.where(ok, 6, 10)

    fallback = np.flatnonzero(~ok)
    if len(fallback):
        group, fb_shape = quintic_group(local, fallback)
        groups.append(group)
        min_norm[fallback] = fb_shape.min_norm
        max_norm[fallback] = fb_shape.max_norm
        excursion[fallback] = fb_shape.excursion
        bound[fallback] = fb_shape.bound
    table = SegmentTable(scheme=scheme, degree=degree, phi=phi, lam=lam,
                         fallback_reason=reason, min_norm=min_norm, max_norm=max_norm,
                         excursion=excursion, excursion_bound=bound)
    return tuple(g for g in groups if len(g.index)), table, knot_data, perturbations


@by_chunks
def _solve_cubics(q0, q1, u0, u1, v0, v1, d, c, t, f):
    """Theorem 5's cubic, its shape check and its translation for every segment of a block."""
    phi1, lam1, phi2, lam2 = g2_parameters(d)
    q_ctrl = g2_cubic_ctrl(q0, q1, u0, u1, phi1, lam1)
    shape = check_shape(q_ctrl)
    qu = np.stack([np.einsum('sd,sd->s', q0, u0), np.einsum('sd,sd->s', q1, u1)], axis=1)
    uu = np.stack([np.einsum('sd,sd->s', u0, u0), np.einsum('sd,sd->s', u1, u1)], axis=1)
    qv = np.stack([np.einsum('sd,sd->s', q0, v0), np.einsum('sd,sd->s', q1, v1)], axis=1)
    rd = hermite_weight_derivatives(phi1, lam1, phi2, lam2, qu, uu, qv)
    w_ctrl = translation_ctrl(rd, phi1, phi2, c, t, f)
    return (np.concatenate([phi1, phi2], axis=1), np.concatenate([lam1, lam2], axis=1),
            q_ctrl, w_ctrl, shape.min_norm, shape.max_norm, shape.excursion, shape.bound)
