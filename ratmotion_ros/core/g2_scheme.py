"""The G2 sextic scheme: perturb, solve every cubic at once, guard, fall back where needed."""

from dataclasses import dataclass

import numpy as np

from .c1_cubic import c1_curvatures
from .c2_quintic import quintic_group, UNIT_PHI
from .g2_cubic import cramer_ratios, cubic_into, g2_cubic_ctrl, parameters_into
from .g2_cubic import solvable
from .kernels import kernel
from .perturbation import perturb_curvatures, Perturbations
from .quintic_guard import strays_from_quintic
from .scheme_build import SchemeBuild
from .segments import SegmentGroup, SegmentTable
from .shape_guard import check_shape, sample_basis, shape_into, ShapeCheck
from .time_law import is_monotone, time_law_coefficients
from .translation import translation_end_into, weight_into

# Segment table columns, indexed by code.
_REASONS = np.array(['', 'degenerate', 'unsolvable', 'shape', 'time_law'])
_SCHEMES = np.array(['c2_fallback', 'g2'])


@dataclass
class _Cubics:
    """
    Theorem 5's cubic of every segment, solved as if solvable, with its shape guard.

    Build-local: ``build_g2`` replaces the rows of the segments it solves again. The control
    points are not kept: the guards and the final group build them from the parameters.
    """

    phi: np.ndarray
    lam: np.ndarray
    min_norm: np.ndarray
    max_norm: np.ndarray
    excursion: np.ndarray
    bound: np.ndarray

    @property
    def shape(self):
        """Return the ShapeCheck of the cubics."""
        return ShapeCheck(min_norm=self.min_norm, max_norm=self.max_norm,
                          excursion=self.excursion, bound=self.bound)

    def set_rows(self, seg, cubics):
        """Replace the rows ``seg`` by those of ``cubics`` (of these segments only)."""
        for name in self.__dataclass_fields__:
            getattr(self, name)[seg] = getattr(cubics, name)

    def set_shape(self, seg, shape):
        """Record the ShapeCheck of the segments ``seg`` (their fallback's)."""
        self.min_norm[seg], self.max_norm[seg] = shape.min_norm, shape.max_norm
        self.excursion[seg], self.bound[seg] = shape.excursion, shape.bound


def build_g2(knot_data):
    """
    G2 rational motion of degree 6 through all knots (Theorem 5, SPEC sections 3-5, 7).

    Parameters
    ----------
    knot_data : KnotData
        Consistent Hermite data at all knots.

    Returns
    -------
    SchemeBuild
        ``knot_data`` with the curvature quaternions perturbed; inactive segments are in no
        group.

    """
    n_seg = len(knot_data.knots) - 1
    original_v = knot_data.v
    active = knot_data.active
    local = knot_data.local()
    ratios = cramer_ratios(local.q0, local.q1, local.u0, local.u1, local.v0, local.v1)
    knot_data, first = _perturb(knot_data, local, ratios)
    # Every segment is solved as if solvable (the others give NaN and are masked out), in
    # one pass over blocks of segments.
    cubics = solve_cubics(local, ratios)
    rejected = solvable(ratios) & active & ~cubics.shape.passed
    steps = [first]
    if rejected.any():
        # Shape remedy (SPEC section 4): curvature data estimated from rough keyframes make
        # many cubics balloon; the C1 cubic spline's curvature at their knots (the mean of
        # both sides) makes far fewer of them fail the guard (design notes).
        seg = np.flatnonzero(rejected)
        knots = np.unique(np.concatenate([seg, seg + 1]))
        v = knot_data.v.copy()
        v[knots] = _c1_mean_curvature(knot_data, knots)
        steps.append(Perturbations(knots=knots, rules=np.full(len(knots), 'c1_cubic_mean'),
                                   v_old_wxyz=knot_data.v[knots], v_new_wxyz=v[knots]))
        knot_data = _with_curvature(knot_data, local, ratios, v, knots)
        knot_data, again = _perturb(knot_data, local, ratios, knots)
        steps.append(again)
        redo = _adjacent(np.concatenate([knots, again.knots]), n_seg)
        cubics.set_rows(redo, solve_cubics(local.take(redo), ratios.take(redo)))
    perturbations = _merge(steps, original_v, knot_data.v)
    ok = solvable(ratios) & active
    passed = cubics.shape.passed
    # Codes into _REASONS: one lookup instead of string operations per segment.
    code = np.where(ratios.degenerate, 1, 2)
    code[ok] = np.where(passed[ok], 0, 3)
    ok &= passed
    # A G2 segment is traversed through its time law, which must be monotone.
    laws = time_law_coefficients(cubics.phi[:, :2], cubics.phi[:, 2:])
    monotone = is_monotone(laws)
    code[ok & ~monotone] = 4
    ok &= monotone
    # The translation guard compares with the quintic on the same data, which is also the
    # fallback of the segments that fail it or an earlier test.
    cubic = np.flatnonzero(ok)
    stray = strays_from_quintic(cubic, cubics.phi, cubics.lam, laws, local)
    code[cubic[stray]] = 3
    ok[cubic[stray]] = False
    cubics.phi[~ok], cubics.lam[~ok] = UNIT_PHI, 0.0
    groups = [_cubic_group(cubics, np.flatnonzero(ok), local)]
    # Inactive segments get no curve: nothing reads them.
    fallback = np.flatnonzero(active & ~ok)
    if len(fallback):
        group = quintic_group(local, fallback)
        groups.append(group)
        cubics.set_shape(fallback, check_shape(group.q_ctrl))
    table = SegmentTable(scheme=_SCHEMES[ok.view(np.int8)], degree=np.where(ok, 6, 10),
                         phi=cubics.phi, lam=cubics.lam, fallback_reason=_REASONS[code],
                         min_norm=cubics.min_norm, max_norm=cubics.max_norm,
                         excursion=cubics.excursion, excursion_bound=cubics.bound)
    return SchemeBuild(knot_data=knot_data, groups=tuple(g for g in groups if len(g.index)),
                       table=table, perturbations=perturbations, warnings=(), pieces=1)


def _cubic_group(cubics, index, local):
    """Return the G2 cubics of the segments ``index`` as a group."""
    w_planes = np.empty((3, 6, len(index)))
    _numerator_kernel(index, cubics.phi, cubics.lam, local.q0, local.q1, local.u0, local.u1,
                      local.v0, local.v1, local.c, local.t, local.f, w_planes)
    q_ctrl = g2_cubic_ctrl(local.q0, local.q1, local.u0, local.u1, cubics.phi[:, :2],
                           cubics.lam[:, :2], index)
    return SegmentGroup(index=index, q_ctrl=q_ctrl, w_ctrl=w_planes.transpose(2, 1, 0))


@kernel
def _numerator_kernel(index, phi, lam, q0, q1, u0, u1, v0, v1, c, t, f, w_planes):
    """Numerators ``w`` of the G2 segments ``index`` into the planes ``w_planes (3, 6, K)``."""
    w_ctrl = np.empty((6, 3))
    rd, offset = np.empty(3), np.empty(3)
    for k in range(index.shape[0]):
        s = index[k]
        for e in range(2):
            q, u, v = (q0[s], u0[s], v0[s]) if e == 0 else (q1[s], u1[s], v1[s])
            weight_into(q, u, v, phi[s, e], lam[s, e], phi[s, 2 + e], lam[s, 2 + e], rd)
            # Relative to the segment's first keyframe: translation-equivariant (SPEC 10).
            for d in range(3):
                offset[d] = c[s, e, d] - c[s, 0, d]
            translation_end_into(rd[0], rd[1], rd[2], phi[s, e], phi[s, 2 + e], offset,
                                 t[s, e], f[s, e], e, w_ctrl)
        for j in range(6):
            for d in range(3):
                w_planes[d, j, k] = w_ctrl[j, d]


def solve_cubics(local, ratios):
    """Solve Theorem 5's cubic and its shape check on every segment, ``_Cubics``."""
    n_seg = len(local.q0)
    phi, lam, shape = np.empty((n_seg, 4)), np.empty((n_seg, 4)), np.empty((4, n_seg))
    _solve_kernel(local.q0, local.q1, local.u0, local.u1, ratios.d, sample_basis(3), phi, lam,
                  shape)
    return _Cubics(phi=phi, lam=lam, min_norm=shape[0], max_norm=shape[1],
                   excursion=shape[2], bound=shape[3])


@kernel
def _solve_kernel(q0, q1, u0, u1, d, basis, phi, lam, shape):
    """``solve_cubics`` into ``phi, lam (S, 4)`` (ends 0, 1 of ' then '') and ``shape (4, S)``."""
    p = np.empty((4, 2))
    ctrl = np.empty((4, 4))
    result = np.empty(4)
    for s in range(q0.shape[0]):
        parameters_into(d[s], p)
        for e in range(2):
            phi[s, e], phi[s, 2 + e] = p[0, e], p[2, e]
            lam[s, e], lam[s, 2 + e] = p[1, e], p[3, e]
        cubic_into(q0[s], q1[s], u0[s], u1[s], p[0, 0], p[0, 1], p[1, 0], p[1, 1], ctrl)
        shape_into(ctrl, basis, result)
        for r in range(4):
            shape[r, s] = result[r]


def _adjacent(knots, n_seg):
    """Return the segments ``(K,)`` sharing one of the knots, whose curvature enters only them."""
    touched = np.zeros(n_seg + 1, dtype=bool)
    touched[knots] = True
    # Segment s touches knots s and s + 1 (a mask: np.unique would sort).
    return np.flatnonzero(touched[:-1] | touched[1:])


def _with_curvature(knot_data, local, ratios, v, knots):
    """Take new curvature data at ``knots``: this build's local data and ratios follow."""
    seg = _adjacent(knots, len(local.v0))
    local.set_curvature(seg, knot_data.h, v)
    ratios.set_rows(seg, cramer_ratios(local.q0[seg], local.q1[seg], local.u0[seg],
                                       local.u1[seg], local.v0[seg], local.v1[seg]))
    return knot_data.with_curvature(v)


def _perturb(knot_data, local, ratios, knots=None):
    """Remark 6 where the conditions fail (among ``knots``); local data and ratios follow."""
    perturbations = perturb_curvatures(knot_data, ratios, knots)
    if len(perturbations.knots):
        v = knot_data.v.copy()
        v[perturbations.knots] = perturbations.v_new_wxyz
        knot_data = _with_curvature(knot_data, local, ratios, v, perturbations.knots)
    return knot_data, perturbations


def _c1_mean_curvature(knot_data, knots):
    """Mean of the C1 cubics' second derivatives from both sides of each knot ``(K, 4)``."""
    q, u, h, active = knot_data.q, knot_data.u, knot_data.h, knot_data.active
    n_seg = len(h)
    seg_l = np.maximum(knots - 1, 0)
    seg_r = np.minimum(knots, n_seg - 1)
    left = (knots >= 1) & active[seg_l]
    right = (knots < n_seg) & active[seg_r]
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
