"""
Curvature-data perturbation that makes every G2 segment solvable (Remark 6; doc/theory.md, 4).

Knot ``k`` sees two conditions on its curvature quaternion ``V_k``: the left one
``D^L_{1,4}(V_k) > 0`` from segment ``k - 1`` and the right one ``D^R_{0,4}(V_k) < 0`` from
segment ``k``. Both are sign conditions on ``<n, V_k>`` for a hyperplane normal ``n``, so the
scale of the local parameter does not matter. End knots and knots next to a degenerate segment
carry one condition only, and so do knots next to an inactive segment (``KnotData.active``).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .cubic import CramerRatios
from ...kernels import dot4, inline, kernel
from ...knot_data import KnotData
from ...maths.c1_cubic import c1_curvature

# The first four are Remark 6's; 'c1_cubic_mean' is the shape remedy of ``build_g2``.
RULES = ('negate', 'c1_cubic_left', 'c1_cubic_right', 'hyperplane', 'c1_cubic_mean')


@dataclass(frozen=True)
class Perturbations:
    """
    Every change made to the curvature data, one row per perturbed knot.

    Attributes
    ----------
    knots : ndarray of int, shape (K,)
        Indices of the perturbed knots, increasing.
    rules : ndarray of str, shape (K,)
        Which construction gave the new value (one of ``RULES``).
    v_old_wxyz, v_new_wxyz : ndarray, shape (K, 4)
        Curvature quaternion before and after, in the knot parameter.

    """

    knots: np.ndarray
    rules: np.ndarray
    v_old_wxyz: np.ndarray
    v_new_wxyz: np.ndarray

    @classmethod
    def none(cls) -> Perturbations:
        """Return the record of a motion whose curvature data were not changed."""
        return cls(knots=np.zeros(0, dtype=int), rules=np.zeros(0, str),
                   v_old_wxyz=np.zeros((0, 4)), v_new_wxyz=np.zeros((0, 4)))

    def part(self, lo: int, hi: int) -> Perturbations:
        """Return the rows of knots ``lo .. hi - 1``, renumbered from ``lo``."""
        a, b = np.searchsorted(self.knots, [lo, hi])
        return Perturbations(knots=self.knots[a:b] - lo, rules=self.rules[a:b],
                             v_old_wxyz=self.v_old_wxyz[a:b], v_new_wxyz=self.v_new_wxyz[a:b])


def perturb_curvatures(knot_data: KnotData, ratios: CramerRatios,
                       knots: np.ndarray | None = None) -> Perturbations:
    """
    Change ``V`` where Theorem 5's conditions fail, locally per knot.

    Parameters
    ----------
    knot_data : KnotData
        Hemisphere-aligned unit quaternions and their first and second derivatives with
        respect to the knot parameter. Inactive segments impose no condition.
    ratios : CramerRatios
        Of ``knot_data``: hyperplane normals, and the degenerate segments, which will use the
        fallback whatever ``V`` is and whose conditions are therefore ignored.
    knots : ndarray of int, optional
        Check these knots only, increasing (the others are known to meet their conditions);
        default all.

    Returns
    -------
    Perturbations

    """
    q, dq, ddq = knot_data.q, knot_data.dq, knot_data.ddq
    checked = np.arange(len(q)) if knots is None else knots
    ddq_new = ddq.copy()
    rule = np.zeros(len(checked), dtype=np.int8)
    ignored = ratios.degenerate | ~knot_data.active
    _perturb_kernel(q, dq, ddq, knot_data.h, ratios.normal, ignored, checked, ddq_new, rule)
    changed = np.flatnonzero(rule)
    k = checked[changed]
    return Perturbations(knots=k, rules=np.array(RULES)[rule[changed] - 1], v_old_wxyz=ddq[k],
                         v_new_wxyz=ddq_new[k])


@kernel
def _perturb_kernel(q, dq, ddq, h, normal, ignored, knots, ddq_new, rule):
    """
    Remark 6 at each of ``knots``: ``ddq_new`` and ``rule`` (1 + index in RULES, 0: unchanged).

    The left condition of knot k lives on end 1 of segment k - 1, the right one on end 0 of
    segment k (``condition_met``).
    """
    n_seg = h.shape[0]
    zero = np.zeros(4)
    candidate, v_pi = np.empty((2, 4))
    for i in range(knots.shape[0]):
        k = knots[i]
        need_left = k > 0 and not ignored[k - 1]
        need_right = k < n_seg and not ignored[k]
        # A side a knot does not have is not read: any row serves (no choice of views here,
        # which would cost every knot).
        left, right = max(k - 1, 0), min(k, n_seg - 1)
        if (condition_met(need_left, normal[left, 1], dq[left], ddq[k], True)
                and condition_met(need_right, normal[right, 0], dq[right + 1], ddq[k], False)):
            continue
        n_left = normal[k - 1, 1] if k > 0 else zero
        n_right = normal[k, 0] if k < n_seg else zero
        # Knots without a side pass a row they do not read.
        u_left, u_right = dq[k - 1] if k > 0 else zero, dq[k + 1] if k < n_seg else zero
        ok_l = condition_met(need_left, n_left, u_left, ddq[k], True)
        ok_r = condition_met(need_right, n_right, u_right, ddq[k], False)
        if not ok_l and not ok_r and need_left and need_right:
            for c in range(4):
                ddq_new[k, c] = -ddq[k, c]
            rule[i] = 1
            continue
        # The C1 cubic's second derivative at the knot meets the condition of its own segment:
        # the left segment's end for a failing left condition, else the right segment's start.
        fix_left = not ok_l
        c1_curvature(q, dq, h, k - 1 if fix_left else k, 1 if fix_left else 0, candidate)
        if (condition_met(need_left, n_left, u_left, candidate, True)
                and condition_met(need_right, n_right, u_right, candidate, False)):
            for c in range(4):
                ddq_new[k, c] = candidate[c]
            rule[i] = 2 if fix_left else 3
            continue
        # V_Pi: the midpoint of where the segment v -> candidate crosses both hyperplanes.
        # Knots with one condition give 0 / 0 here, as they cannot need this rule.
        gl0, gl1 = dot4(n_left, ddq[k]), dot4(n_left, candidate)
        gr0, gr1 = dot4(n_right, ddq[k]), dot4(n_right, candidate)
        step = 0.5 * (gl0 / (gl0 - gl1) + gr0 / (gr0 - gr1))
        if not np.isfinite(step):
            # v -> candidate parallel to a hyperplane (nearly constant rotations): no
            # crossing. The candidate keeps the data finite; an unsolvable segment falls back.
            step = 1.0
        for c in range(4):
            v_pi[c] = ddq[k, c] + step * (candidate[c] - ddq[k, c])
        flip = not (condition_met(need_left, n_left, u_left, v_pi, True)
                    and condition_met(need_right, n_right, u_right, v_pi, False))
        for c in range(4):
            ddq_new[k, c] = -v_pi[c] if flip else v_pi[c]
        rule[i] = 4


@inline
def condition_met(need: bool, normal: np.ndarray, dq_other: np.ndarray, ddq: np.ndarray,
                  left: bool) -> bool:
    """
    Whether curvature ``ddq`` meets one side's condition at a knot (True if it has none).

    ``normal``: the side segment's hyperplane normal at this knot; ``dq_other``: ``U`` at
    that segment's other knot. Left: ``<n, U> <n, V> > 0``; right: ``< 0``.
    """
    if not need:
        return True
    sign = dot4(normal, dq_other) * dot4(normal, ddq)
    return sign > 0.0 if left else sign < 0.0
