"""
Estimation and scheme build together: ``'auto'`` decides per motion from a G2 solve.

Local quartic fits are the more accurate data on exact smooth keyframes, but on noisy ones
neighbouring fits disagree, and the G2 solve absorbs the disagreement in ``phi``
(doc/theory.md, section 7). The solve itself tells the two apart: ``'auto'`` keeps the quartic
data of a motion whose G2 solve on them perturbed no knot, fell back nowhere except on
degenerate segments, solved at least one segment, and kept every solved segment's
reparameterization near the identity (``|phi' - 1| <= MAX_PHI1_OFFSET``, ``|phi''| <=
MAX_PHI2`` at both ends; its time law monotone). Every other motion gets the spline data
(``'spline'``) for all of its knots (design notes: Recorded data).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Callable

import numpy as np

from .quartic import fit_rows, WINDOW
from .stage import estimate_knot_data
from ..constants import DEGENERATE_FALLBACK
from ..hermite_data import GivenDerivatives
from ..kernels import inline, kernel
from ..keyframes import Keyframes
from ..knot_data import KnotData, local_quaternions_into
from ..schemes.build import SchemeBuild
from ..schemes.g2.cubic import cramer_scratch, solvable, solve_into
from ..schemes.g2.perturbation import condition_met
from ..schemes.g2.scheme import build_g2

MAX_PHI1_OFFSET = 0.25
MAX_PHI2 = 1.0

# ``trial(knot_data, starts) -> (consistent, build or None)`` (``estimated_data``).
Trial = Callable[[KnotData, np.ndarray], tuple[np.ndarray, SchemeBuild | None]]


@dataclass(frozen=True)
class EstimatedData:
    """
    The Hermite data of every knot, and where they came from.

    Attributes
    ----------
    knot_data : KnotData
    estimation : ndarray of str, shape (N + 1,)
        Per keyframe: ``'given'`` (all four derivatives given), else the estimation of the
        derivatives not given, ``'quartic'`` or ``'spline'``.
    g2_build : SchemeBuild or None
        The G2 build of ``knot_data``, where ``'auto'`` made one to decide (its trial served
        every motion); None otherwise.

    """

    knot_data: KnotData
    estimation: np.ndarray
    g2_build: SchemeBuild | None = None


def estimated_data(keyframes: Keyframes, given: GivenDerivatives, estimation: str,
                   trial: Trial | None = None) -> EstimatedData:
    """
    Estimate the derivatives not given.

    Parameters
    ----------
    keyframes : Keyframes
        One or more motions stored one after the other; ``'auto'`` decides for each.
    given : GivenDerivatives
        Derivatives the caller supplied.
    estimation : str
        One of ``ESTIMATIONS``.
    trial : callable, optional
        ``trial(knot_data, starts) -> (consistent, build)``: for ``'auto'``, whether the G2
        build of quartic data says each motion's data are consistent, ``(E,)`` bool, and that
        build (or None where it is not kept). Default: the whole G2 build, ``g2_trial``.

    Returns
    -------
    EstimatedData

    """
    n_knots = len(keyframes.knots)
    if all(x is not None for x in (given.dc, given.ddc, given.dq, given.ddq)):
        return EstimatedData(estimate_knot_data(keyframes, given), np.full(n_knots, 'given'))
    if estimation != 'auto':
        return EstimatedData(estimate_knot_data(keyframes, given, estimation),
                             np.full(n_knots, estimation))
    passed, quartic = _screened_quartic(keyframes, given)
    sizes = np.diff(np.append(keyframes.starts, n_knots))
    keep = np.repeat(passed, sizes)
    build = None
    # No motion passes the screen where it gives no quartic data.
    if keep.any() and quartic is not None:
        consistent, build = (trial or g2_trial)(quartic, keyframes.starts)
        keep &= np.repeat(consistent, sizes)
    if keep.all() and quartic is not None:
        return EstimatedData(quartic, np.full(n_knots, 'quartic'), build)
    # The trial is not the motion's, and the quartic data serve no motion unless some keep
    # them: their memory goes before the spline data are estimated.
    del build
    if quartic is None or not keep.any():
        del quartic
        return EstimatedData(estimate_knot_data(keyframes, given, 'spline'),
                             np.full(n_knots, 'spline'))
    mixed = _mixed(quartic, estimate_knot_data(keyframes, given, 'spline'), keep)
    return EstimatedData(mixed, np.where(keep, 'quartic', 'spline'))


def g2_trial(knot_data: KnotData, starts: np.ndarray) -> tuple[np.ndarray, SchemeBuild]:
    """
    Build the G2 scheme on ``knot_data`` and tell which motions it finds consistent.

    Parameters
    ----------
    knot_data : KnotData
        Quartic data of motions stored one after the other.
    starts : ndarray of int, shape (E,)
        First knot of every motion.

    Returns
    -------
    consistent : ndarray of bool, shape (E,)
        As ``consistent_motions``.
    build : SchemeBuild
        The build.

    """
    build = build_g2(knot_data)
    return consistent_motions(build, starts), build


def consistent_motions(build: SchemeBuild, starts: np.ndarray) -> np.ndarray:
    """
    Whether each motion's G2 build says its data are consistent, ``(E,)`` bool.

    Parameters
    ----------
    build : SchemeBuild
        A G2 build of one or more motions stored one after the other.
    starts : ndarray of int, shape (E,)
        First knot of every motion.

    """
    return motions_consistent(*inconsistent_knots(build), starts)


def inconsistent_knots(build: SchemeBuild) -> tuple[np.ndarray, np.ndarray]:
    """
    Tell what a G2 build says of each knot's data: inconsistent there, and solved there.

    Parameters
    ----------
    build : SchemeBuild
        A G2 build of one or more motions stored one after the other.

    Returns
    -------
    bad : ndarray of bool, shape (N + 1,)
        Knots perturbed, or starting a segment of the motion that fell back for a reason
        other than degenerate data, or whose reparameterization is far from the identity.
    solved : ndarray of bool, shape (N + 1,)
        Knots starting a segment of the motion that the G2 cubic serves.

    """
    n_knots = len(build.knot_data.knots)
    table, active = build.table, build.knot_data.active
    reason = table.fallback_reason
    g2 = active & (reason == '')
    far = np.empty(len(reason), dtype=bool)
    _far_kernel(table.phi, far)
    # Per knot, so that one reduction over every motion's knots covers its segments too:
    # segment s starts at knot s, and the inactive segment after a motion marks nothing.
    bad = np.zeros(n_knots, dtype=bool)
    bad[:-1] = active & ((reason != '') & (reason != DEGENERATE_FALLBACK) | g2 & far)
    bad[build.perturbations.knots] = True
    solved = np.zeros(n_knots, dtype=bool)
    solved[:-1] = g2
    return bad, solved


def motions_consistent(bad: np.ndarray, solved: np.ndarray, starts: np.ndarray) -> np.ndarray:
    """
    Reduce ``inconsistent_knots`` to motions: no knot bad, at least one solved.

    Parameters
    ----------
    bad, solved : ndarray of bool, shape (N + 1,)
        As ``inconsistent_knots`` gives them.
    starts : ndarray of int, shape (E,)
        First knot of every motion.

    Returns
    -------
    ndarray of bool, shape (E,)

    """
    return ~np.logical_or.reduceat(bad, starts) & np.logical_or.reduceat(solved, starts)


@dataclass(frozen=True)
class _Screen:
    """
    What ``_screened`` found, and the quartic data it screened.

    Attributes
    ----------
    passed : ndarray of bool, shape (E,)
    knot_data : KnotData or None
        The quartic data, or None where the screen fitted the rotations itself: ``dq`` and
        ``ddq`` then hold their rows up to each motion's first failure, all of them for a
        motion that passed.
    dq, ddq : ndarray, shape (N + 1, 4)
        The quaternion derivatives screened.

    """

    passed: np.ndarray
    knot_data: KnotData | None
    dq: np.ndarray
    ddq: np.ndarray

    def quartic(self, keyframes: Keyframes, given: GivenDerivatives) -> KnotData:
        """Return the quartic knot data, with the screen's rotation fits if it has them all."""
        if self.knot_data is not None:
            return self.knot_data
        if self.passed.all():
            given = GivenDerivatives(dc=given.dc, ddc=given.ddc, dq=self.dq, ddq=self.ddq)
        return estimate_knot_data(keyframes, given, 'quartic')


def _screened_quartic(keyframes: Keyframes,
                      given: GivenDerivatives) -> tuple[np.ndarray, KnotData | None]:
    """Motions ``(E,)`` that pass the screen, and the quartic data (None if none passes)."""
    # The screened derivatives are not kept: a motion that fails left them incomplete.
    screen = _screened(keyframes, given)
    passed = screen.passed
    return passed, screen.quartic(keyframes, given) if passed.any() else None


def _screened(keyframes: Keyframes, given: GivenDerivatives) -> _Screen:
    """
    Motions that pass the tests of ``consistent_motions`` that need no G2 build, ``_Screen``.

    No knot to perturb, and every solvable segment's reparameterization near the identity: a
    motion that fails these fails ``consistent_motions`` too, and its quartic data need no
    build. Each motion is screened segment by segment up to its first failure (noisy
    motions fail within a few segments), with the build's own per-segment steps, on the
    quartic data of its rotations. Without pauses and given rotation derivatives the kernel
    fits them itself as it goes (``quartic.fit_rows``, the same bits), so that a motion
    that fails early is fitted only that far.
    """
    fit = given.dq is None and given.ddq is None and not keyframes.pause.any()
    if fit:
        knot_data = None
        dq, ddq = np.empty((2,) + keyframes.q.shape)
    else:
        knot_data = estimate_knot_data(keyframes, given, 'quartic')
        dq, ddq = knot_data.dq, knot_data.ddq
    passed = np.empty(len(keyframes.starts), dtype=bool)
    bounds = np.append(keyframes.starts, len(keyframes.knots)).astype(np.int64)
    _screen_kernel(keyframes.knots, keyframes.q, (dq, ddq), fit, bounds, passed)
    return _Screen(passed=passed, knot_data=knot_data, dq=dq, ddq=ddq)


# Knots fitted at a time by the screen.
_FIT_CHUNK = 64


@kernel
def _screen_kernel(knots, q, derivatives, fit, bounds, out):
    """
    ``_screened`` into ``out``: motion ``e`` spans knots ``bounds[e] .. bounds[e + 1] - 1``.

    ``derivatives``: ``dq, ddq (N + 1, 4)``; with ``fit``, their rows are fitted from ``q``
    as the screen reaches them.
    """
    dq, ddq = derivatives
    scratch = cramer_scratch()
    fit_scratch = np.empty((4, WINDOW))
    local = np.empty((4, 4))
    d = np.empty((2, 2, 4))
    normal = np.empty((2, 2, 4))
    p = np.empty((4, 2))
    for e in range(bounds.shape[0] - 1):
        lo, hi = bounds[e], bounds[e + 1]
        fitted = lo
        good = True
        # Segment s's ratios go to slot s % 2; the left neighbour's are in the other slot.
        left_used = False
        for s in range(lo, hi - 1):
            if fit and s + 1 >= fitted:
                end = min(hi, fitted + _FIT_CHUNK)
                fit_rows(knots, q, lo, hi, fitted, end, fit_scratch, dq, ddq)
                fitted = end
            now, before = s % 2, 1 - s % 2
            # As the G2 build: KnotData.local (h as KnotData.h in a motion), then Theorem 5.
            local_quaternions_into(knots[s + 1] - knots[s], dq, ddq, s, local)
            degenerate = solve_into((q[s], q[s + 1], local[0], local[1], local[2], local[3]),
                                    scratch, d[now], normal[now], p)
            # Knot s, between segments s - 1 and s (Remark 6's conditions); the first knot
            # has no left one, and reads no row for it.
            if not (condition_met(left_used, normal[before, 1], dq[max(s - 1, lo)], ddq[s],
                                  True)
                    and condition_met(not degenerate, normal[now, 0], dq[s + 1], ddq[s],
                                      False)):
                good = False
                break
            if (solvable(degenerate, d[now, 0, 3], d[now, 1, 3])
                    and far_from_identity(p[0, 0], p[0, 1], p[2, 0], p[2, 1])):
                good = False
                break
            left_used = not degenerate
        # The last knot has its left condition only.
        if good:
            last = hi - 1
            good = condition_met(left_used, normal[1 - last % 2, 1], dq[last - 1], ddq[last],
                                 True)
        out[e] = good


@kernel
def _far_kernel(phi, out):
    """``far_from_identity`` of every row ``(phi_0', phi_1', phi_0'', phi_1'')`` of ``phi``."""
    for s in range(phi.shape[0]):
        out[s] = far_from_identity(phi[s, 0], phi[s, 1], phi[s, 2], phi[s, 3])


@inline
def far_from_identity(phi1_0: float, phi1_1: float, phi2_0: float, phi2_1: float) -> bool:
    """
    Whether a segment's reparameterization is far from the identity.

    ``|phi' - 1| > MAX_PHI1_OFFSET`` or ``|phi''| > MAX_PHI2`` at either end; NaN is not far.
    """
    return (abs(phi1_0 - 1.0) > MAX_PHI1_OFFSET or abs(phi1_1 - 1.0) > MAX_PHI1_OFFSET
            or abs(phi2_0) > MAX_PHI2 or abs(phi2_1) > MAX_PHI2)


def _mixed(quartic: KnotData, spline: KnotData, keep: np.ndarray) -> KnotData:
    """Knot data of ``quartic`` where ``keep (N + 1,)``, of ``spline`` elsewhere."""
    column = keep[:, None]
    return KnotData(knots=quartic.knots, c=quartic.c, q=quartic.q, active=quartic.active,
                    **{name: np.where(column, getattr(quartic, name), getattr(spline, name))
                       for name in ('dc', 'ddc', 'dq', 'ddq')})
