"""
G1 quartic motions: two parabolic quaternion pieces per interval (paper Section 5, Theorem 2).

An interval ``[u_a, u_b]`` between two keyframes is split at an inserted quaternion ``Q_A``:
the parabolas ``(Q_a, B_0, Q_A)`` and ``(Q_A, B_1, Q_b)`` of (13) join G1 there. Each parabola
is one segment of the motion, so ``SplineMotion.knots`` holds the keyframe knots and, between
them, the parameters of the inserted points. Where the inserted points come from:

- ``'keyframes'`` (the paper's Fig. 2): keyframes ``2i`` and ``2i + 2`` bound interval ``i`` and
  keyframe ``2i + 1`` is its inserted point, so the knots are the keyframe knots.
- ``'auto'``: neighbouring keyframes bound each interval and ``Q_A = r(t*)`` on the C1 cubic
  ``r`` of (20), ``t*`` by Remark 4 with the target the geodesic midpoint of ``Q_a`` and
  ``Q_b``; the inserted point sits at ``u_a + t* h``, so keyframe ``i`` is knot ``2i``.

An inserted keyframe with ``D_4 <= 0`` has no Theorem 2 solution; Remark 4 then replaces its
rotation by ``r(t*)`` with the keyframe as target (``D_4 > 0`` follows), and a warning says by
how much the motion misses that keyframe's rotation. ``Q_A`` is normalised: ``D_4`` does not
depend on its scale, and unit end quaternions keep every piece in standard form.

Each piece has its own local parameter, so the data enter as ``h_0 U_a`` and ``h_1 U_b`` with
``h_0 = u_A - u_a``, ``h_1 = u_b - u_A``; the shape parameters ``phi_0' = phi_1' = 1`` then
start and end each interval at the speed of the data.

Degenerate intervals (``A = (Q_a, Q_A, Q_b, U_b)`` singular or ill-conditioned: constant
orientation, rotation about one axis) take ``lambda' = 0``, ``B_0 = Q_a + phi_0' U_a / 2``,
``B_1 = Q_b - phi_1' U_b / 2`` and ``Q_A`` on the segment ``B_0 B_1``, at the point whose
direction is nearest the inserted rotation (left unnormalised, on the segment);
``q_0'(1) = s / (1 - s) q_1'(0)`` makes the join G1 whatever the data. On exactly planar
data (one fixed axis) that point has the inserted rotation itself. Intervals whose Theorem 2
pair fails the shape guard take the same construction (how often: design notes).

Translation (doc/theory.md, section 10): a cubic ``w`` per piece with ``c' = phi' T`` at the
interval ends and, at the inserted point, ``c_0'(1) = phi_A' c_1'(0)`` along the tangent
``T_A``. The split ``c_1'(0) = sqrt(h_0 h_1 / phi_A') T_A`` treats both pieces alike and equals
the data's speed ``h_1 T_A`` when ``phi_A' = h_0 / h_1``.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .build import SchemeBuild
from .g2.perturbation import Perturbations
from .segments import SegmentGroup, SegmentTable
from .shape_guard import check_shape
from .translation import weight_end_derivatives
from ..constants import DEGENERATE_FALLBACK, SHAPE_FALLBACK
from ..kernels import dot4, kernel
from ..knot_data import KnotData
from ..maths.bezier import bezier_at, bezier_on_grid, derivative_ctrl, product_weights
from ..maths.c1_cubic import c1_cubic_ctrl
from ..maths.gram_schmidt import copy4, ill_conditioned, normalise, remove, worse

# t* (and the degenerate construction's s) stay this far from the interval ends: a piece
# much shorter than its partner makes phi_A' extreme and the join visibly sharp.
T_STAR_MARGIN = 0.05
REMARK4_SAMPLES = 64
REMARK4_NEWTON_STEPS = 4
# An inserted keyframe whose rotation the motion misses by more than this (rad) is reported.
MISSED_ANGLE = 1e-9


def pieces_per_interval(inserted: str) -> int:
    """
    Segments per keyframe interval for the ``inserted`` option.

    ``'auto'`` splits every keyframe interval into two pieces; with ``'keyframes'`` each
    interval spans two keyframe intervals, one piece each.
    """
    return 1 if inserted == 'keyframes' else 2


def _dot(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    return np.einsum('sd,sd->s', a, b)


def _unit(x: np.ndarray) -> np.ndarray:
    return x / np.linalg.norm(x, axis=-1, keepdims=True)


def remark4_parameter(r_ctrl: np.ndarray, target: np.ndarray) -> np.ndarray:
    """
    Find ``t*`` minimising ``|target - r(t)|`` (Remark 4) over the admissible range.

    Parameters
    ----------
    r_ctrl : ndarray, shape (S, 4, 4)
        Control quaternions of the C1 cubic ``r`` of (20).
    target : ndarray, shape (S, 4)
        The quaternion ``r(t*)`` should come closest to.

    Returns
    -------
    ndarray, shape (S,)
        ``t*`` in ``[T_STAR_MARGIN, 1 - T_STAR_MARGIN]``.

    """
    lo, hi = T_STAR_MARGIN, 1.0 - T_STAR_MARGIN
    grid = np.linspace(lo, hi, REMARK4_SAMPLES)
    # |r(t) - target|^2 in the Bernstein basis of degree 6, from the Gram matrix of the
    # control points' offsets: one small product per segment instead of one per sample.
    diff = r_ctrl - target[:, None]
    gram = np.einsum('sid,sjd->sij', diff, diff)
    coeffs = np.einsum('ijm,sij->sm', product_weights(3), gram)
    dist_sq = bezier_on_grid(coeffs[:, :, None], grid)[:, :, 0]
    t = grid[np.argmin(dist_sq, axis=1)]
    d1, d2 = derivative_ctrl(r_ctrl, 1), derivative_ctrl(r_ctrl, 2)
    spacing = grid[1] - grid[0]
    for _ in range(REMARK4_NEWTON_STEPS):
        e, r1, r2 = bezier_at(r_ctrl, t) - target, bezier_at(d1, t), bezier_at(d2, t)
        grad, curv = _dot(e, r1), _dot(r1, r1) + _dot(e, r2)
        # Newton on the stationarity condition, towards minima only and within one grid
        # spacing, so that it refines the sampled minimum instead of leaving for another.
        step = np.where(curv > 0.0, grad / np.where(curv > 0.0, curv, 1.0), 0.0)
        t = np.clip(t - np.clip(step, -spacing, spacing), lo, hi)
    return t


@dataclass(frozen=True)
class Theorem2Ratios:
    """
    The ratios ``D_i`` of Section 5 and the conditioning of ``A``.

    Attributes
    ----------
    d : ndarray, shape (S, 4)
        ``d[:, i - 1] = D_i = det A^(i)(U_0) / det A``; NaN where ``degenerate``.
    degenerate : ndarray of bool, shape (S,)
        ``A`` is singular or ill-conditioned (``gram_schmidt``).

    """

    d: np.ndarray
    degenerate: np.ndarray


def theorem2_ratios(q0: np.ndarray, qa: np.ndarray, q1: np.ndarray, dq0: np.ndarray,
                    dq1: np.ndarray) -> Theorem2Ratios:
    """
    Solve ``A x = U_0`` with ``A = (Q_0, Q_A, Q_1, U_1)``: ``x_i = D_i`` of Section 5.

    Parameters
    ----------
    q0, qa, q1 : ndarray, shape (S, 4)
        Start, inserted and end quaternions of each interval.
    dq0, dq1 : ndarray, shape (S, 4)
        Derivatives at the start and end, in the local parameters of their pieces.

    Returns
    -------
    Theorem2Ratios

    """
    columns = np.ascontiguousarray(np.stack([q0, qa, q1, dq1], axis=1))
    d = np.empty((len(q0), 4))
    degenerate = np.empty(len(q0), dtype=bool)
    _theorem2_kernel(columns, np.ascontiguousarray(dq0), d, degenerate)
    return Theorem2Ratios(d=d, degenerate=degenerate)


@kernel
def _theorem2_kernel(columns, rhs, d, degenerate):
    """
    ``theorem2_ratios`` into ``d, degenerate``, one interval at a time.

    Modified Gram-Schmidt in the column order, the right-hand side swept along (Björck's
    augmented form), then back-substitution.
    """
    e = np.empty((4, 4))
    r = np.zeros((4, 4))
    b, y = np.empty((2, 4))
    for s in range(columns.shape[0]):
        worst = np.inf
        for j in range(4):
            copy4(e[j], columns[s, j])
            for i in range(j):
                r[i, j] = remove(e[j], e[i])
            r[j, j] = normalise(e[j])
            worst = worse(worst, r[j, j], np.sqrt(dot4(columns[s, j], columns[s, j])))
        copy4(b, rhs[s])
        for j in range(4):
            y[j] = remove(b, e[j])
        degenerate[s] = ill_conditioned(worst)
        for j in range(3, -1, -1):
            x = y[j]
            for i in range(j + 1, 4):
                x -= r[j, i] * d[s, i]
            d[s, j] = np.nan if degenerate[s] else x / r[j, j]


def theorem2_pair(q0: np.ndarray, qa: np.ndarray, q1: np.ndarray, dq0: np.ndarray,
                  dq1: np.ndarray, phi: np.ndarray,
                  d: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """
    Build the parabola pair of Theorem 2 from (14), (15) and (17).

    Parameters
    ----------
    q0, qa, q1 : ndarray, shape (S, 4)
        Start, inserted and end quaternions.
    dq0, dq1 : ndarray, shape (S, 4)
        Piece-local derivatives at the start and end.
    phi : ndarray, shape (S, 2)
        ``phi_0', phi_1' > 0``.
    d : ndarray, shape (S, 4)
        ``D_1 .. D_4`` with ``D_4 > 0``.

    Returns
    -------
    ctrl : ndarray, shape (S, 2, 3, 4)
        Control quaternions of ``q_0`` and ``q_1``.
    phi_a : ndarray, shape (S,)
        ``phi_A'`` of ``q_0'(1) = lambda_A' Q_A + phi_A' q_1'(0)``.
    lam : ndarray, shape (S, 3)
        ``lambda_0', lambda_A', lambda_1'``.

    """
    p0, p1 = phi[:, 0], phi[:, 1]
    phi_a = p0 * d[:, 3] / p1
    lam0 = -2.0 - p0 * d[:, 0]
    lam1 = 2.0 + p1 * d[:, 2] / d[:, 3]
    lam_a = 2.0 + 2.0 * phi_a - p0 * d[:, 1]
    b0 = q0 + (lam0[:, None] * q0 + p0[:, None] * dq0) / 2.0
    b1 = q1 - (lam1[:, None] * q1 + p1[:, None] * dq1) / 2.0
    ctrl = np.stack([np.stack([q0, b0, qa], axis=1), np.stack([qa, b1, q1], axis=1)], axis=1)
    return ctrl, phi_a, np.stack([lam0, lam_a, lam1], axis=1)


def collinear_pair(q0: np.ndarray, q1: np.ndarray, dq0: np.ndarray, dq1: np.ndarray,
                   phi: np.ndarray, target: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """
    Build a parabola pair joined on the segment ``B_0 B_1``, for degenerate intervals.

    Parameters
    ----------
    q0, q1 : ndarray, shape (S, 4)
        Start and end quaternions.
    dq0, dq1 : ndarray, shape (S, 4)
        Piece-local derivatives at the start and end.
    phi : ndarray, shape (S, 2)
        ``phi_0', phi_1' > 0``.
    target : ndarray, shape (S, 4)
        The rotation the inserted point should have.

    Returns
    -------
    ctrl : ndarray, shape (S, 2, 3, 4)
        Control quaternions of ``q_0`` and ``q_1``.
    phi_a : ndarray, shape (S,)
        ``s / (1 - s)`` for ``Q_A = (1 - s) B_0 + s B_1``; every ``lambda'`` is zero.

    """
    b0 = q0 + phi[:, :1] * dq0 / 2.0
    b1 = q1 - phi[:, 1:] * dq1 / 2.0
    d = b1 - b0
    # Least squares |b0 + s d - alpha target| over (s, alpha), by the 2 x 2 normal equations.
    dd, dt, tt = _dot(d, d), _dot(d, target), _dot(target, target)
    bd, bt = _dot(b0, d), _dot(b0, target)
    det = dd * tt - dt ** 2
    # A line along the target, or no line at all (b0 = b1): any s serves, the middle is kept.
    ok = det > 1e-12 * dd * tt
    s = np.where(ok, (dt * bt - bd * tt) / np.where(ok, det, 1.0), 0.5)
    s = np.clip(s, T_STAR_MARGIN, 1.0 - T_STAR_MARGIN)
    qa = b0 + s[:, None] * d
    ctrl = np.stack([np.stack([q0, b0, qa], axis=1), np.stack([qa, b1, q1], axis=1)], axis=1)
    return ctrl, s / (1.0 - s)


def _inserted_points(kd: KnotData, a: np.ndarray, b: np.ndarray, h: np.ndarray, inserted: str,
                     r_ctrl: np.ndarray) -> tuple[np.ndarray, ...]:
    """Rotation, knot, position and tangent of every inserted point."""
    if inserted == 'keyframes':
        m = a + 1
        return kd.q[m], kd.knots[m], kd.c[m], kd.dc[m]
    h = h[:, None]
    t_star = remark4_parameter(r_ctrl, _unit(kd.q[a] + kd.q[b]))
    pos_ctrl = c1_cubic_ctrl(kd.c[a], kd.c[b], h * kd.dc[a], h * kd.dc[b])
    return (_unit(bezier_at(r_ctrl, t_star)), kd.knots[a] + t_star * h[:, 0],
            bezier_at(pos_ctrl, t_star), bezier_at(derivative_ctrl(pos_ctrl, 1), t_star) / h)


def _w_ctrl(q_ctrl: np.ndarray, c: np.ndarray, vel: np.ndarray) -> np.ndarray:
    """
    Cubic ``w (S, 4, 3)`` of ``c = c0 + w / r`` with end positions and velocities ``(S, 2, 3)``.

    ``c0`` is each piece's start position: relative to it, the motion is
    translation-equivariant (doc/theory.md, section 8).
    """
    rd = weight_end_derivatives(q_ctrl)
    r, dr = rd[..., 0:1], rd[..., 1:2]
    c = c - c[:, :1]
    w, dw = r * c, dr * c + r * vel
    return c1_cubic_ctrl(w[:, 0], w[:, 1], dw[:, 0], dw[:, 1])


def build_g1(knot_data: KnotData, phi: np.ndarray, inserted: str) -> SchemeBuild:
    """
    Build the G1 rational motion of degree 4 through the keyframes (paper, Theorem 2).

    Parameters
    ----------
    knot_data : KnotData
        Keyframe data; ``inserted='keyframes'`` needs an odd number of keyframes.
    phi : ndarray, shape (M, 2)
        ``phi_0', phi_1' > 0`` of every interval.
    inserted : str
        ``'auto'`` or ``'keyframes'`` (see the module docstring).

    Returns
    -------
    SchemeBuild
        One group of parabolic pieces, two per interval, inactive ones included. In the
        table, ``fallback_reason`` ``'degenerate'`` or ``'shape'`` marks the pieces of
        intervals joined on ``B_0 B_1``; ``phi`` and ``lam`` hold ``(phi', phi', 0, 0)`` and
        ``(lambda', lambda', 0, 0)`` at the piece's start and end: ``phi_0'`` and ``phi_A'``
        for the first piece, ``1`` and ``phi_1'`` for the second, whose start is the
        reference of ``phi_A'``; the ``lambda'`` likewise, ``0`` at the second piece's start.
        ``knot_data`` holds the data at the pieces' knots: at auto-inserted points ``c``,
        ``dc`` and ``q`` are the position, tangent and rotation the motion passes with;
        ``dq``, ``ddc`` and ``ddq`` are NaN there, the scheme uses none of them.
        ``warnings`` name the inserted keyframes whose rotation the motion misses.

    """
    kd = knot_data
    step = 2 if inserted == 'keyframes' else 1
    a = np.arange(0, len(kd.knots) - 1, step)
    b = a + step
    n_int = len(a)
    # An interval of 'auto' is one segment, inactive ones of unit length (KnotData.h).
    h = kd.h if step == 1 else kd.knots[b] - kd.knots[a]
    q0, q1 = kd.q[a], kd.q[b]
    r_ctrl = c1_cubic_ctrl(q0, q1, h[:, None] * kd.dq[a], h[:, None] * kd.dq[b])
    target, u_mid, c_mid, dc_mid = _inserted_points(kd, a, b, h, inserted, r_ctrl)
    h0, h1 = u_mid - kd.knots[a], kd.knots[b] - u_mid
    dq0, dq1 = h0[:, None] * kd.dq[a], h1[:, None] * kd.dq[b]
    qa = target.copy()
    ratios = theorem2_ratios(q0, qa, q1, dq0, dq1)
    replace = ~ratios.degenerate & ~(ratios.d[:, 3] > 0.0)
    if np.any(replace):
        qa[replace] = _unit(bezier_at(r_ctrl[replace],
                                      remark4_parameter(r_ctrl[replace], target[replace])))
        ratios = theorem2_ratios(q0, qa, q1, dq0, dq1)
    d, degenerate = ratios.d, ratios.degenerate
    # D_4 > 0 holds now in exact arithmetic; a rounding-level D_4 means A is too close to
    # singular for the conditioning test, and the construction that needs no A serves.
    reason = np.where(degenerate | ~(d[:, 3] > 0.0), DEGENERATE_FALLBACK, '').astype('<U10')
    ok = np.flatnonzero(reason == '')

    ctrl = np.empty((n_int, 2, 3, 4))
    phi_a = np.empty(n_int)
    lam = np.zeros((n_int, 3))
    ctrl[ok], phi_a[ok], lam[ok] = theorem2_pair(q0[ok], qa[ok], q1[ok], dq0[ok], dq1[ok],
                                                 phi[ok], d[ok])
    passed = check_shape(ctrl[ok].reshape(-1, 3, 4)).passed.reshape(-1, 2).all(axis=1)
    reason[ok[~passed]] = SHAPE_FALLBACK
    line = reason != ''
    lam[line] = 0.0
    ctrl[line], phi_a[line] = collinear_pair(q0[line], q1[line], dq0[line], dq1[line], phi[line],
                                             target[line])
    q_mid = _unit(ctrl[:, 0, 2])
    q_ctrl = ctrl.reshape(2 * n_int, 3, 4)

    with np.errstate(invalid='ignore'):
        # NaN only on inactive intervals, whose knots need not increase: nothing reads them.
        speed = np.sqrt(h0 * h1 / phi_a)[:, None]
    pos = np.stack([np.stack([kd.c[a], c_mid], 1), np.stack([c_mid, kd.c[b]], 1)], 1)
    vel = np.stack([np.stack([phi[:, :1] * h0[:, None] * kd.dc[a],
                              phi_a[:, None] * speed * dc_mid], 1),
                    np.stack([speed * dc_mid, phi[:, 1:] * h1[:, None] * kd.dc[b]], 1)], 1)
    w_ctrl = _w_ctrl(q_ctrl, pos.reshape(-1, 2, 3), vel.reshape(-1, 2, 3))

    n_pieces = 2 * n_int
    phi_table = np.zeros((n_int, 2, 4))
    phi_table[:, 0, 0], phi_table[:, 0, 1] = phi[:, 0], phi_a
    phi_table[:, 1, 0], phi_table[:, 1, 1] = 1.0, phi[:, 1]
    lam_table = np.zeros((n_int, 2, 4))
    lam_table[:, 0, 0], lam_table[:, 0, 1], lam_table[:, 1, 1] = lam[:, 0], lam[:, 1], lam[:, 2]
    shape = check_shape(q_ctrl)
    table = SegmentTable(scheme=np.full(n_pieces, 'g1'), degree=np.full(n_pieces, 4),
                         phi=phi_table.reshape(n_pieces, 4), lam=lam_table.reshape(n_pieces, 4),
                         fallback_reason=np.repeat(reason, 2),
                         min_norm=shape.min_norm, max_norm=shape.max_norm,
                         excursion=shape.excursion, excursion_bound=shape.bound)
    group = SegmentGroup(index=np.arange(n_pieces), q_ctrl=q_ctrl, w_ctrl=w_ctrl)

    def interleave(at_a, mid, last):
        return np.concatenate([np.stack([at_a, mid], axis=1).reshape(-1, *last.shape), [last]])

    keyframes = inserted == 'keyframes'
    nan = np.full((n_int, 4), np.nan)
    dq_data, ddc_data, ddq_data = ((kd.dq[a + 1], kd.ddc[a + 1], kd.ddq[a + 1]) if keyframes
                                   else (nan, nan[:, :3], nan))
    pieces = KnotData(knots=interleave(kd.knots[a], u_mid, kd.knots[-1]),
                      c=interleave(kd.c[a], c_mid, kd.c[-1]),
                      dc=interleave(kd.dc[a], dc_mid, kd.dc[-1]),
                      ddc=interleave(kd.ddc[a], ddc_data, kd.ddc[-1]),
                      q=interleave(q0, q_mid, kd.q[-1]),
                      dq=interleave(kd.dq[a], dq_data, kd.dq[-1]),
                      ddq=interleave(kd.ddq[a], ddq_data, kd.ddq[-1]),
                      active=kd.active if keyframes else np.repeat(kd.active, 2))
    missed = []
    if keyframes:
        # Rotation angle between unit quaternions, accurate also for tiny angles.
        aligned = q_mid * np.sign(_dot(target, q_mid))[:, None]
        angle = 4.0 * np.arctan2(np.linalg.norm(target - aligned, axis=-1),
                                 np.linalg.norm(target + aligned, axis=-1))
        why = {'': 'D_4 <= 0, replaced by r(t*) of Remark 4',
               DEGENERATE_FALLBACK: 'degenerate interval',
               SHAPE_FALLBACK: 'the Theorem 2 pair failed the shape guard'}
        missed = [f'keyframe {k}: the G1 motion misses its rotation by {np.degrees(x):.3g} '
                  f'degrees ({why[r]})' for k, x, r in zip(a + 1, angle, reason)
                  if x > MISSED_ANGLE]
    return SchemeBuild(knot_data=pieces, groups=(group,), table=table,
                       perturbations=Perturbations.none(), warnings=tuple(missed),
                       pieces=pieces_per_interval(inserted))
