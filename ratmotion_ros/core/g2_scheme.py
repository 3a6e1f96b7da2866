"""The G2 sextic scheme: perturb, solve every cubic at once, guard, fall back where needed."""

import numpy as np

from .bezier import take_segments
from .c2_quintic import quintic_group, UNIT_PHI
from .g2_cubic import c1_curvatures, cramer_ratios, g2_cubic_ctrl
from .g2_cubic import g2_parameters, solvable
from .perturbation import perturb_curvatures, Perturbations
from .segments import SegmentGroup, SegmentTable
from .shape_guard import check_shape, ShapeCheck
from .translation import hermite_weight_derivatives, translation_ctrl

# Segment table columns, indexed by code.
_REASONS = np.array(['', 'degenerate', 'unsolvable', 'shape'])
_SCHEMES = np.array(['c2_fallback', 'g2'])


def build_g2(knot_data, bridges=None):
    """
    G2 rational motion of degree 6 through all knots (Theorem 5, SPEC sections 3-5, 7).

    Parameters
    ----------
    knot_data : KnotData
        Consistent Hermite data at all knots.
    bridges : ndarray of bool, shape (N,), optional
        Segments joining independent motions stored one after the other: solved as
        degenerate, so that no condition of theirs changes the knot data, and left in the
        cubic group as they came out, for the caller to drop.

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
    original_v = knot_data.v
    local = knot_data.local()
    ratios = cramer_ratios(local.q0, local.q1, local.u0, local.u1, local.v0, local.v1)
    if bridges is not None:
        ratios.degenerate[bridges] = True
    knot_data, local, first = _perturb(knot_data, local, ratios, bridges)
    # Every segment is solved as if solvable (the others give NaN and are masked out), in
    # one pass over blocks of segments.
    solved = _solve_all(local, ratios)
    rejected = solvable(ratios) & ~_shape(solved).passed
    steps = [first]
    if rejected.any():
        # Shape remedy (SPEC section 4): curvature data estimated from rough keyframes make
        # many cubics balloon; the C1 cubic spline's curvature at their knots (the mean of
        # both sides) measured 7% instead of 49% rejected segments on rough rotation walks.
        seg = np.flatnonzero(rejected)
        knots = np.unique(np.concatenate([seg, seg + 1]))
        v = knot_data.v.copy()
        v[knots] = _c1_mean_curvature(knot_data, knots, bridges)
        steps.append(Perturbations(knots=knots, rules=np.full(len(knots), 'c1_cubic_mean'),
                                   v_old_wxyz=knot_data.v[knots], v_new_wxyz=v[knots]))
        knot_data, local = _with_curvature(knot_data, local, v, knots)
        _redo_ratios(local, ratios, knots, bridges)
        knot_data, local, again = _perturb(knot_data, local, ratios, bridges, knots)
        steps.append(again)
        redo = _adjacent(np.concatenate([knots, again.knots]), n_seg)
        with np.errstate(invalid='ignore', divide='ignore'):
            part = _solve_cubics(*(x[redo] for x in (local.q0, local.q1, local.u0, local.u1,
                                                     local.v0, local.v1)), ratios.d[redo],
                                 local.c[redo], local.t[redo], local.f[redo])
        for full, values in zip(solved, part):
            full[redo] = values
    perturbations = _merge(steps, original_v, knot_data.v)
    phi, lam, q_ctrl, w_ctrl, min_norm, max_norm, excursion, bound = solved
    shape = _shape(solved)
    ok = solvable(ratios)
    # Codes into _REASONS: a lookup is several times faster than np.where on strings.
    code = np.where(ratios.degenerate, 1, 2)
    code[ok] = np.where(shape.passed[ok], 0, 3)
    reason = _REASONS[code]
    ok &= shape.passed
    phi[~ok], lam[~ok] = UNIT_PHI, 0.0
    # Nothing reads a bridge's curve: moving every other cubic out of the way and building
    # quintics for the bridges took 15% of a joint fit of 100-keyframe motions.
    kept = ok if bridges is None else ok | bridges
    cubic = np.flatnonzero(kept)
    if len(cubic) < n_seg:
        q_ctrl, w_ctrl = take_segments(q_ctrl, cubic), take_segments(w_ctrl, cubic)
    groups = [SegmentGroup(index=cubic, q_ctrl=q_ctrl, w_ctrl=w_ctrl)]
    scheme = _SCHEMES[ok.view(np.int8)]
    degree = np.where(ok, 6, 10)

    fallback = np.flatnonzero(~kept)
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


def _solve_cubics(q0, q1, u0, u1, v0, v1, d, c, t, f):
    """Theorem 5's cubic, its shape check and its translation for every segment."""
    phi1, lam1, phi2, lam2 = g2_parameters(d)
    q_ctrl = g2_cubic_ctrl(q0, q1, u0, u1, phi1, lam1)
    shape = check_shape(q_ctrl)
    rd = hermite_weight_derivatives(phi1, lam1, phi2, lam2, q0, q1, u0, u1, v0, v1)
    w_ctrl = translation_ctrl(rd, phi1, phi2, c, t, f)
    return (np.concatenate([phi1, phi2], axis=1), np.concatenate([lam1, lam2], axis=1),
            q_ctrl, w_ctrl, shape.min_norm, shape.max_norm, shape.excursion, shape.bound)


def _solve_all(local, ratios):
    """``_solve_cubics`` on every segment."""
    with np.errstate(invalid='ignore', divide='ignore'):
        return list(_solve_cubics(local.q0, local.q1, local.u0, local.u1, local.v0, local.v1,
                                  ratios.d, local.c, local.t, local.f))


def _shape(solved):
    """Return the ShapeCheck within ``_solve_cubics``' results."""
    return ShapeCheck(min_norm=solved[4], max_norm=solved[5], excursion=solved[6],
                      bound=solved[7])


def _adjacent(knots, n_seg):
    """Return the segments ``(K,)`` sharing one of the knots, whose curvature enters only them."""
    touched = np.zeros(n_seg + 1, dtype=bool)
    touched[knots] = True
    # Segment s touches knots s and s + 1 (np.unique would sort: slower for small fits).
    return np.flatnonzero(touched[:-1] | touched[1:])


def _with_curvature(knot_data, local, v, knots):
    """Set new curvature data at ``knots``; the local arrays (this build's own) in place."""
    seg = _adjacent(knots, len(local.v0))
    h2 = knot_data.h[seg, None] ** 2
    local.v0[seg] = h2 * v[seg]
    local.v1[seg] = h2 * v[seg + 1]
    return knot_data.with_curvature(v), local


def _redo_ratios(local, ratios, knots, bridges):
    """Update ``ratios`` in place on the segments of changed knots."""
    seg = _adjacent(knots, len(local.q0))
    redo = cramer_ratios(local.q0[seg], local.q1[seg], local.u0[seg], local.u1[seg],
                         local.v0[seg], local.v1[seg])
    for field in ('d', 'degenerate', 'normal'):
        getattr(ratios, field)[seg] = getattr(redo, field)
    if bridges is not None:
        ratios.degenerate[bridges] = True


def _perturb(knot_data, local, ratios, bridges, knots=None):
    """Remark 6 where the conditions fail (among ``knots``); ``ratios`` follow the new data."""
    v_new, perturbations = perturb_curvatures(knot_data.q, knot_data.u, knot_data.v,
                                              knot_data.h, ratios, knots)
    if len(perturbations.knots):
        knot_data, local = _with_curvature(knot_data, local, v_new, perturbations.knots)
        _redo_ratios(local, ratios, perturbations.knots, bridges)
    return knot_data, local, perturbations


def _c1_mean_curvature(knot_data, knots, bridges):
    """Mean of the C1 cubics' second derivatives from both sides of each knot ``(K, 4)``."""
    q, u, h = knot_data.q, knot_data.u, knot_data.h
    n_seg = len(h)
    solo = np.zeros(n_seg, dtype=bool) if bridges is None else bridges
    left = (knots >= 1) & ~solo[np.maximum(knots - 1, 0)]
    right = (knots < n_seg) & ~solo[np.minimum(knots, n_seg - 1)]
    seg_l = np.maximum(knots - 1, 0)
    seg_r = np.minimum(knots, n_seg - 1)
    r_l = c1_curvatures(q, u, h, seg_l, 1)
    r_r = c1_curvatures(q, u, h, seg_r, 0)
    weight = np.stack([left, right], axis=1).astype(float)
    weight /= weight.sum(axis=1, keepdims=True)
    return weight[:, :1] * r_l + weight[:, 1:] * r_r


def _merge(steps, v_before, v_after):
    """One record per changed knot: the first old value, the final one, the last rule."""
    knots = np.unique(np.concatenate([p.knots for p in steps]))
    rules = np.empty(len(knots), dtype='<U16')
    for p in steps:
        rules[np.searchsorted(knots, p.knots)] = p.rules
    return Perturbations(knots=knots, rules=rules, v_old_wxyz=v_before[knots],
                         v_new_wxyz=v_after[knots])
