"""The G2 sextic scheme: perturb, solve every cubic at once, guard, fall back where needed."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .cubic import cramer_scratch, CramerRatios, cubic_into, g2_cubic_ctrl, solvable
from .cubic import solve_into
from .perturbation import perturb_curvatures, Perturbations
from .quintic_guard import guard_arrays, stray_scratch, strays
from .time_law import law_into, MAX_BISECTIONS, monotone, monotone_scratch
from ..build import SchemeBuild
from ..c2_quintic import quintic_group, UNIT_PHI
from ..segments import SegmentGroup, SegmentTable
from ..shape_guard import check_shape, passes, sample_basis, shape_into
from ..translation import numerator_planes
from ...constants import DEGENERATE_FALLBACK, SHAPE_FALLBACK, TIME_LAW_FALLBACK
from ...constants import UNSOLVABLE_FALLBACK
from ...kernels import kernel
from ...knot_data import KnotData, LocalData
from ...maths.c1_cubic import c1_curvatures

# Why a segment's cubic does not serve, by code (0: it serves), in the order the kernel tests.
_DEGENERATE, _UNSOLVABLE, _ROTATION_GUARD, _TIME_LAW, _QUINTIC_GUARD = range(1, 6)
# Segment table columns, indexed by code: both guards are reported as 'shape'.
_REASONS = np.array(['', DEGENERATE_FALLBACK, UNSOLVABLE_FALLBACK, SHAPE_FALLBACK,
                     TIME_LAW_FALLBACK, SHAPE_FALLBACK])
_SCHEMES = np.array(['c2_fallback', 'g2'])


@dataclass
class _Solved:
    """
    Every segment's Cramer ratios, Theorem 5's cubic (solved as if solvable), guards and code.

    Build-local: ``build_g2`` solves all segments once, then again those whose curvature data
    it changes (``solve``, in place). The control points are not kept: the guards and the
    final group build them from the parameters.

    Attributes
    ----------
    ratios : CramerRatios
    phi, lam : ndarray, shape (S, 4)
        ``(phi_0', phi_1', phi_0'', phi_1'')`` and the same of ``lambda``.
    shape : ndarray, shape (4, S)
        ``min_norm, max_norm, excursion, bound`` of the rotation guard (``shape_guard``).
    code : ndarray of int8, shape (S,)
        Index into ``_REASONS``: 0 where the G2 cubic serves.

    """

    ratios: CramerRatios
    phi: np.ndarray
    lam: np.ndarray
    shape: np.ndarray
    code: np.ndarray

    @classmethod
    def empty(cls, n_seg: int) -> _Solved:
        """Return arrays for ``n_seg`` segments, to be solved."""
        return cls(ratios=CramerRatios(d=np.empty((n_seg, 2, 4)),
                                       degenerate=np.empty(n_seg, dtype=bool),
                                       normal=np.empty((n_seg, 2, 4))),
                   phi=np.empty((n_seg, 4)), lam=np.empty((n_seg, 4)),
                   shape=np.empty((4, n_seg)), code=np.empty(n_seg, dtype=np.int8))

    def solve(self, local: LocalData, active: np.ndarray, index: np.ndarray) -> None:
        """Solve the segments ``index`` on ``local`` (their rows are replaced)."""
        ratios = self.ratios
        _segment_kernel(np.asarray(index, dtype=np.int64), active, local.stacks,
                        (sample_basis(3), guard_arrays(), MAX_BISECTIONS),
                        (ratios.d, ratios.degenerate, ratios.normal, self.phi, self.lam,
                         self.shape, self.code))

    @property
    def shape_rejected(self) -> np.ndarray:
        """Segments whose solvable cubic the rotation guard rejects, ``(S,)`` bool."""
        return self.code == _ROTATION_GUARD


@kernel
def _segment_kernel(index, active, local, guards, out):
    """
    ``_Solved.solve``: per segment, ratios, cubic, rotation guard, time law, quintic guard.

    ``local``: ``LocalData.stacks``; ``guards``: the rotation guard's sample basis, the
    quintic guard's ``guard_arrays()`` and the time law's bisections; ``out``: the arrays of
    ``_Solved``, ratios first. The tests in the order of the fallback reasons: degenerate,
    unsolvable, ``'shape'`` (rotation guard), ``'time_law'`` (monotone psi), ``'shape'``
    (quintic guard).
    """
    q0, q1, dq0, dq1, ddq0, ddq1 = local[0]
    shape_basis, guard, max_bisections = guards
    d, degenerate, normal, phi, lam, shape, code = out
    cramer = cramer_scratch()
    stray = stray_scratch()
    law_scratch = monotone_scratch(max_bisections)
    p = np.empty((4, 2))
    ctrl = np.empty((4, 4))
    result = np.empty(4)
    law = np.empty((1, 6))
    for k in range(index.shape[0]):
        s = index[k]
        # Every segment is solved as if solvable (the others give NaN and are masked out).
        degenerate[s] = solve_into((q0[s], q1[s], dq0[s], dq1[s], ddq0[s], ddq1[s]),
                                   cramer, d[s], normal[s], p)
        for e in range(2):
            phi[s, e], phi[s, 2 + e] = p[0, e], p[2, e]
            lam[s, e], lam[s, 2 + e] = p[1, e], p[3, e]
        cubic_into(q0[s], q1[s], dq0[s], dq1[s], p[0, 0], p[0, 1], p[1, 0], p[1, 1], ctrl)
        arc = shape_into(ctrl, shape_basis, result)
        for r in range(4):
            shape[r, s] = result[r]
        if not (solvable(degenerate[s], d[s, 0, 3], d[s, 1, 3]) and active[s]):
            code[s] = _DEGENERATE if degenerate[s] else _UNSOLVABLE
        elif not passes(result):
            code[s] = _ROTATION_GUARD
        else:
            # A G2 segment is traversed through its time law, which must be monotone.
            law_into(p[0, 0], p[0, 1], p[2, 0], p[2, 1], law[0])
            if not monotone(law[0], max_bisections, law_scratch):
                code[s] = _TIME_LAW
            elif strays(s, (phi, lam), law, 0, local, arc, guard, stray):
                code[s] = _QUINTIC_GUARD
            else:
                code[s] = 0


def solve_segments(local: LocalData, active: np.ndarray) -> _Solved:
    """Solve every segment of ``local`` (``active (S,)``: the motions' own), ``_Solved``."""
    solved = _Solved.empty(len(active))
    solved.solve(local, active, np.arange(len(active)))
    return solved


def build_g2(knot_data: KnotData) -> SchemeBuild:
    """
    G2 rational motion of degree 6 through all knots (Theorem 5; doc/theory.md).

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
    original_ddq = knot_data.ddq
    active = knot_data.active
    local = knot_data.local()
    # Every segment in one pass; the few whose curvature data change are solved again.
    solved = solve_segments(local, active)
    knot_data, first = _perturb(knot_data, local, solved)
    rejected = solved.shape_rejected
    steps = [first]
    if rejected.any():
        # Shape remedy (doc/theory.md, section 6): curvature data estimated from rough
        # keyframes make many cubics balloon; the C1 cubic spline's curvature at their knots
        # (the mean of both sides) makes far fewer of them fail the guard (design notes).
        seg = np.flatnonzero(rejected)
        knots = np.unique(np.concatenate([seg, seg + 1]))
        ddq = knot_data.ddq.copy()
        ddq[knots] = _c1_mean_curvature(knot_data, knots)
        steps.append(Perturbations(knots=knots, rules=np.full(len(knots), 'c1_cubic_mean'),
                                   v_old_wxyz=knot_data.ddq[knots], v_new_wxyz=ddq[knots]))
        knot_data = _with_curvature(knot_data, local, solved, ddq, knots)
        knot_data, again = _perturb(knot_data, local, solved, knots)
        steps.append(again)
    perturbations = _merge(steps, original_ddq, knot_data.ddq)
    code, phi, lam, shape = solved.code, solved.phi, solved.lam, solved.shape
    # The Cramer ratios go before the control points are made and the local data before the
    # table's columns: a lower peak of memory, which a fit of many keyframes pays for in
    # fresh pages.
    del solved
    ok = code == 0
    phi[~ok], lam[~ok] = UNIT_PHI, 0.0
    groups = [_cubic_group(phi, lam, np.flatnonzero(ok), local)]
    # The C2 quintic on the same data serves the others. Inactive segments get no curve:
    # nothing reads them.
    fallback = np.flatnonzero(active & ~ok)
    if len(fallback):
        group = quintic_group(local, fallback)
        groups.append(group)
        fallback_shape = check_shape(group.q_ctrl)
        shape[:, fallback] = (fallback_shape.min_norm, fallback_shape.max_norm,
                              fallback_shape.excursion, fallback_shape.bound)
    del local
    min_norm, max_norm, excursion, bound = shape
    table = SegmentTable(scheme=_SCHEMES[ok.view(np.int8)], degree=np.where(ok, 6, 10),
                         phi=phi, lam=lam, fallback_reason=_REASONS[code], min_norm=min_norm,
                         max_norm=max_norm, excursion=excursion, excursion_bound=bound)
    return SchemeBuild(knot_data=knot_data, groups=tuple(g for g in groups if len(g.index)),
                       table=table, perturbations=perturbations, warnings=(), pieces=1)


def _cubic_group(phi: np.ndarray, lam: np.ndarray, index: np.ndarray,
                 local: LocalData) -> SegmentGroup:
    """Return the G2 cubics of the segments ``index`` as a group (``phi, lam``: ``_Solved``'s)."""
    w_planes = numerator_planes(index, phi, lam, local)
    # The whole rows: the kernel reads phi' and lambda' from columns 0 and 1, and a strided
    # view would be copied to the one layout.
    q_ctrl = g2_cubic_ctrl(local.q0, local.q1, local.dq0, local.dq1, phi, lam, index)
    return SegmentGroup(index=index, q_ctrl=q_ctrl, w_ctrl=w_planes.transpose(2, 1, 0))


def _adjacent(knots: np.ndarray, n_seg: int) -> np.ndarray:
    """Return the segments ``(K,)`` sharing one of the knots, whose curvature enters only them."""
    touched = np.zeros(n_seg + 1, dtype=bool)
    touched[knots] = True
    # Segment s touches knots s and s + 1 (a mask: np.unique would sort).
    return np.flatnonzero(touched[:-1] | touched[1:])


def _with_curvature(knot_data: KnotData, local: LocalData, solved: _Solved, ddq: np.ndarray,
                    knots: np.ndarray) -> KnotData:
    """Take new curvature data at ``knots``: this build's local data and segments follow."""
    seg = _adjacent(knots, len(local.ddq0))
    local.set_curvature(seg, knot_data.h, ddq)
    solved.solve(local, knot_data.active, seg)
    return knot_data.with_curvature(ddq)


def _perturb(knot_data: KnotData, local: LocalData, solved: _Solved,
             knots: np.ndarray | None = None) -> tuple[KnotData, Perturbations]:
    """Remark 6 where the conditions fail (among ``knots``); local data and segments follow."""
    perturbations = perturb_curvatures(knot_data, solved.ratios, knots)
    if len(perturbations.knots):
        ddq = knot_data.ddq.copy()
        ddq[perturbations.knots] = perturbations.v_new_wxyz
        knot_data = _with_curvature(knot_data, local, solved, ddq, perturbations.knots)
    return knot_data, perturbations


def _c1_mean_curvature(knot_data: KnotData, knots: np.ndarray) -> np.ndarray:
    """Mean of the C1 cubics' second derivatives from both sides of each knot ``(K, 4)``."""
    q, dq, h, active = knot_data.q, knot_data.dq, knot_data.h, knot_data.active
    n_seg = len(h)
    seg_l = np.maximum(knots - 1, 0)
    seg_r = np.minimum(knots, n_seg - 1)
    left = (knots >= 1) & active[seg_l]
    right = (knots < n_seg) & active[seg_r]
    r_l = c1_curvatures(q, dq, h, seg_l, 1)
    r_r = c1_curvatures(q, dq, h, seg_r, 0)
    weight = np.stack([left, right], axis=1).astype(float)
    weight /= weight.sum(axis=1, keepdims=True)
    return weight[:, :1] * r_l + weight[:, 1:] * r_r


def _merge(steps: list[Perturbations], v_before: np.ndarray, v_after: np.ndarray) -> Perturbations:
    """One record per changed knot: the first old value, the final one, the last rule."""
    knots = np.unique(np.concatenate([p.knots for p in steps]))
    rules = np.empty(len(knots), dtype='<U16')
    for p in steps:
        rules[np.searchsorted(knots, p.knots)] = p.rules
    return Perturbations(knots=knots, rules=rules, v_old_wxyz=v_before[knots],
                         v_new_wxyz=v_after[knots])
