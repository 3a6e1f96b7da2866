"""
Estimation and scheme build together: ``'auto'`` decides per motion from a G2 solve.

Local quartic fits are the more accurate data on exact smooth keyframes, but on noisy ones
neighbouring fits disagree, and the G2 solve absorbs the disagreement in ``phi`` (SPEC
section 10). The solve itself tells the two apart: ``'auto'`` keeps the quartic data of a
motion whose G2 solve on them perturbed no knot, fell back nowhere except on degenerate
segments, solved at least one segment, and kept every solved segment's reparameterization
near the identity (``|phi' - 1| <= MAX_PHI1_OFFSET``, ``|phi''| <= MAX_PHI2`` at both ends;
its time law monotone). Every other motion gets the spline data (``'spline'``) for all of
its knots (design notes: Recorded data).
"""

from dataclasses import dataclass

import numpy as np

from .estimation import estimate_knot_data
from .g2_cubic import cramer_ratios, g2_parameters, solvable
from .g2_scheme import build_g2
from .knot_data import KnotData
from .perturbation import perturb_curvatures
from .scheme_build import SchemeBuild
from .schemes import build_scheme

MAX_PHI1_OFFSET = 0.25
MAX_PHI2 = 1.0


@dataclass(frozen=True)
class EstimatedBuild:
    """
    A scheme build and the estimation behind its data.

    Attributes
    ----------
    build : SchemeBuild
    estimation : ndarray of str, shape (N + 1,)
        Per keyframe: ``'given'`` (all four derivatives given), else the estimation of the
        derivatives not given, ``'quartic'`` or ``'spline'``.

    """

    build: SchemeBuild
    estimation: np.ndarray


def estimated_build(keyframes, given, estimation, options):
    """
    Estimate the derivatives not given and build the scheme on the data.

    Parameters
    ----------
    keyframes : Keyframes
        One or more motions stored one after the other; ``'auto'`` decides for each.
    given : GivenDerivatives
        Derivatives the caller supplied.
    estimation : str
        One of ``ESTIMATIONS``.
    options : SchemeOptions
        The scheme to build.

    Returns
    -------
    EstimatedBuild

    """
    n_knots = len(keyframes.knots)
    if all(x is not None for x in (given.t, given.f, given.u, given.v)):
        return EstimatedBuild(build=build_scheme(estimate_knot_data(keyframes, given), options),
                              estimation=np.full(n_knots, 'given'))
    if estimation != 'auto':
        return EstimatedBuild(
            build=build_scheme(estimate_knot_data(keyframes, given, estimation), options),
            estimation=np.full(n_knots, estimation))
    quartic = estimate_knot_data(keyframes, given, 'quartic')
    sizes = np.diff(np.append(keyframes.starts, n_knots))
    keep = np.repeat(_screened(quartic, keyframes.starts), sizes)
    if keep.any():
        trial = build_g2(quartic)
        keep &= np.repeat(consistent_motions(trial, keyframes.starts), sizes)
    if keep.all():
        build = trial if options.scheme == 'g2' else build_scheme(quartic, options)
    else:
        spline = estimate_knot_data(keyframes, given, 'spline')
        build = build_scheme(spline if not keep.any() else _mixed(quartic, spline, keep),
                             options)
    return EstimatedBuild(build=build, estimation=np.where(keep, 'quartic', 'spline'))


def consistent_motions(build, starts):
    """
    Whether each motion's G2 build says its data are consistent, ``(E,)`` bool.

    Parameters
    ----------
    build : SchemeBuild
        A G2 build of one or more motions stored one after the other.
    starts : ndarray of int, shape (E,)
        First knot of every motion.

    """
    n_knots = len(build.knot_data.knots)
    table, active = build.table, build.knot_data.active
    reason = table.fallback_reason
    solved = active & (reason == '')
    phi = table.phi
    far = ((np.abs(phi[:, :2] - 1.0) > MAX_PHI1_OFFSET)
           | (np.abs(phi[:, 2:]) > MAX_PHI2)).any(axis=1)
    # Per knot, so that one reduction over every motion's knots covers its segments too:
    # segment s starts at knot s, and the inactive segment after a motion marks nothing.
    bad = np.zeros(n_knots, dtype=bool)
    bad[:-1] = active & ((reason != '') & (reason != 'degenerate') | solved & far)
    bad[build.perturbations.knots] = True
    any_solved = np.zeros(n_knots, dtype=bool)
    any_solved[:-1] = solved
    return (~np.logical_or.reduceat(bad, starts)
            & np.logical_or.reduceat(any_solved, starts))


def _screened(knot_data, starts):
    """
    Motions ``(E,)`` that pass the tests of ``consistent_motions`` that need no G2 build.

    No knot to perturb, and every solvable segment's reparameterization near the identity: a
    motion that fails these fails ``consistent_motions`` too, and its quartic data need no
    build.
    """
    local = knot_data.local()
    ratios = cramer_ratios(local.q0, local.q1, local.u0, local.u1, local.v0, local.v1)
    n_knots = len(knot_data.knots)
    bad = np.zeros(n_knots, dtype=bool)
    bad[perturb_curvatures(knot_data, ratios).knots] = True
    with np.errstate(invalid='ignore', divide='ignore'):
        p = g2_parameters(ratios.d)
        far = ((np.abs(p.phi1 - 1.0) > MAX_PHI1_OFFSET)
               | (np.abs(p.phi2) > MAX_PHI2)).any(axis=1)
    bad[:-1] |= solvable(ratios) & knot_data.active & far
    return ~np.logical_or.reduceat(bad, starts)


def _mixed(quartic, spline, keep):
    """Knot data of ``quartic`` where ``keep (N + 1,)``, of ``spline`` elsewhere."""
    column = keep[:, None]
    return KnotData(knots=quartic.knots, c=quartic.c, q=quartic.q, active=quartic.active,
                    **{name: np.where(column, getattr(quartic, name), getattr(spline, name))
                       for name in ('t', 'f', 'u', 'v')})
