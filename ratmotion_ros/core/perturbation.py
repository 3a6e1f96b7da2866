"""
Curvature-data perturbation that makes every G2 segment solvable (Remark 6, SPEC section 4).

Knot ``k`` sees two conditions on its curvature quaternion ``V_k``: the left one
``D^L_{1,4}(V_k) > 0`` from segment ``k - 1`` and the right one ``D^R_{0,4}(V_k) < 0`` from
segment ``k``. Both are sign conditions on ``<n, V_k>`` for a hyperplane normal ``n``, so the
scale of the local parameter does not matter. End knots and knots next to a degenerate segment
carry one condition only.
"""

from dataclasses import dataclass

import numpy as np

from .g2_cubic import c1_cubic_second_derivatives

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


def perturb_curvatures(q, u, v, h, ratios, knots=None):
    """
    Change ``V`` where Theorem 5's conditions fail, locally per knot.

    Parameters
    ----------
    q, u, v : ndarray, shape (N + 1, 4)
        Hemisphere-aligned unit quaternions and their first and second derivatives with
        respect to the knot parameter (``quat_wxyz``).
    h : ndarray, shape (N,)
        Segment lengths in the knot parameter.
    ratios : CramerRatios
        Of the unperturbed data: hyperplane normals, and the degenerate segments, which will
        use the fallback whatever ``V`` is and whose conditions are therefore ignored.
    knots : ndarray of int, optional
        Check these knots only (the others are known to meet their conditions); default all.

    Returns
    -------
    v_new : ndarray, shape (N + 1, 4)
    perturbations : Perturbations

    """
    n_knots = q.shape[0]
    # Left condition of knot k lives on end 1 of segment k - 1, right condition on end 0 of
    # segment k; ``num`` is <normal, U> at the segment's other end.
    normal_left = np.zeros((n_knots, 4))
    normal_right = np.zeros((n_knots, 4))
    num_left = np.zeros(n_knots)
    num_right = np.zeros(n_knots)
    if knots is None:
        normal_left[1:] = ratios.normal[:, 1]
        normal_right[:-1] = ratios.normal[:, 0]
        num_left[1:] = np.einsum('ij,ij->i', normal_left[1:], u[:-1])
        num_right[:-1] = np.einsum('ij,ij->i', normal_right[:-1], u[1:])
    else:
        left, right = knots[knots > 0], knots[knots < n_knots - 1]
        normal_left[left] = ratios.normal[left - 1, 1]
        normal_right[right] = ratios.normal[right, 0]
        num_left[left] = np.einsum('ij,ij->i', normal_left[left], u[left - 1])
        num_right[right] = np.einsum('ij,ij->i', normal_right[right], u[right + 1])
    need_left = np.concatenate(([False], ~ratios.degenerate))
    need_right = np.concatenate((~ratios.degenerate, [False]))

    def left_ok(k, x):
        return ~need_left[k] | (num_left[k] * np.einsum('ij,ij->i', normal_left[k], x) > 0.0)

    def right_ok(k, x):
        return ~need_right[k] | (num_right[k] * np.einsum('ij,ij->i', normal_right[k], x) < 0.0)

    every = slice(None) if knots is None else knots
    ok_l, ok_r = left_ok(every, v[every]), right_ok(every, v[every])
    # Only the failing knots (a few percent on smooth data) are worked on from here.
    failing = np.flatnonzero(~(ok_l & ok_r))
    ok_l, ok_r = ok_l[failing], ok_r[failing]
    k = failing if knots is None else knots[failing]
    negate = ~ok_l & ~ok_r & need_left[k] & need_right[k]
    fix_left = ~ok_l & ~negate
    fix_right = ~ok_r & ~negate
    # The C1 cubic's second derivative at the knot meets the condition of its own segment:
    # the left segment's end for a failing left condition, else the right segment's start.
    seg = np.where(fix_left, k - 1, k)
    hs = h[seg][:, None]
    r_dd = c1_cubic_second_derivatives(q[seg], q[seg + 1], u[seg] * hs, u[seg + 1] * hs)
    candidate = np.where(fix_left[:, None], r_dd[:, 1], r_dd[:, 0]) / hs ** 2
    direct = (fix_left | fix_right) & left_ok(k, candidate) & right_ok(k, candidate)

    v_k = v[k]
    v_pi = _hyperplane_choice(v_k, candidate, normal_left[k], normal_right[k])
    flip = ~(left_ok(k, v_pi) & right_ok(k, v_pi))
    v_pi = np.where(flip[:, None], -v_pi, v_pi)
    new = np.where(negate[:, None], -v_k, np.where(direct[:, None], candidate, v_pi))

    rule = np.where(negate, 'negate', np.where(
        direct, np.where(fix_left, 'c1_cubic_left', 'c1_cubic_right'), 'hyperplane'))
    v_new = v.copy()
    v_new[k] = new
    return v_new, Perturbations(knots=k, rules=rule.astype(str), v_old_wxyz=v_k,
                                v_new_wxyz=new)


def _hyperplane_choice(v, target, normal_left, normal_right):
    """``V_Pi``: the midpoint of where the segment ``v -> target`` crosses both hyperplanes."""
    gl0 = np.einsum('ij,ij->i', normal_left, v)
    gl1 = np.einsum('ij,ij->i', normal_left, target)
    gr0 = np.einsum('ij,ij->i', normal_right, v)
    gr1 = np.einsum('ij,ij->i', normal_right, target)
    # Knots outside the hyperplane case give 0 / 0 here; their values are not used.
    with np.errstate(divide='ignore', invalid='ignore'):
        s = 0.5 * (gl0 / (gl0 - gl1) + gr0 / (gr0 - gr1))
        return v + s[:, None] * (target - v)
