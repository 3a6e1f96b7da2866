"""
Many independent motions through the stages of one: ``interpolate_motions``, ``sample_motions``.

The valid entries' keyframes are stored one after the other in one knot sequence, each motion
with its own knots; the segments that join two motions are marked inactive
(``Keyframes.active``), so that the stages treat every motion as if it were alone. Estimation,
scheme build and sampling then run once for all entries, and the joint build is cut into the
motions. For the short keyframe sequences of bag messages this is many times faster than one
``interpolate_motion`` call each, and the motions are the same.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any, Sequence

import numpy as np

from .errors import MotionInputError
from .hermite_data import GivenDerivatives
from .motion.report import MotionReport
from .motion.sampling import sample_parameters, sample_poses
from .motion.spline_motion import SplineMotion
from .pipeline import Fit, fit, joined_keyframes
from .schemes.build import SchemeBuild
from .validation import estimation_checked, samples_allocated, samples_per_segment_checked
from .validation import scheme_options
from .validation import validate_entries

# One motion's keyframes: ``(positions, quat_xyzw, times or None)``, as array-likes.
Entry = tuple[Any, Any, Any]


@dataclass(frozen=True)
class SampledMotion:
    """
    The dense samples of one motion, as ``SplineMotion.sample`` gives them, and its report.

    Attributes
    ----------
    u : ndarray, shape (M,)
    positions : ndarray, shape (M, 3)
    quat_xyzw : ndarray, shape (M, 4)
    report : MotionReport

    """

    u: np.ndarray
    positions: np.ndarray
    quat_xyzw: np.ndarray
    report: MotionReport


def interpolate_motions(keyframes: Sequence[Entry], *, scheme: str = 'g2',
                        estimation: str = 'auto',
                        time_law: bool = True) -> list[SplineMotion | MotionInputError]:
    """
    Many independent motions at once, from keyframes alone.

    All valid entries are estimated and solved in one vectorised pass, which is much faster
    than one ``interpolate_motion`` call each for many short keyframe sequences (e.g. the
    messages of a bag); the motions are the same.

    Parameters
    ----------
    keyframes : sequence of tuple
        ``(positions (N_i + 1, 3), quat_xyzw (N_i + 1, 4), times (N_i + 1,) or None)`` per
        motion, as for ``interpolate_motion``.
    scheme : str
        One of ``SCHEMES`` for every motion (``'g1'`` with its default options).
    estimation : str
        One of ``ESTIMATIONS``, as for ``interpolate_motion``; ``'auto'`` decides for each
        motion on its own.
    time_law : bool
        As for ``interpolate_motion``.

    Returns
    -------
    list
        Per entry, its ``SplineMotion``, or the ``MotionInputError`` that
        ``interpolate_motion`` raises for it.

    Raises
    ------
    MotionInputError
        For an unknown scheme or estimation, or a ``time_law`` that is not a bool.

    """
    estimation = estimation_checked(estimation, time_law)
    results: list[Any] = validate_entries(keyframes, scheme)
    joint = _joint_build(results, scheme, estimation)
    if joint is not None:
        reports = joint.reports()
        for i, first, size, report in zip(joint.index, joint.firsts, joint.sizes, reports):
            results[i] = SplineMotion(joint.build.part(first, size), report, time_law)
    return results


def sample_motions(keyframes: Sequence[Entry], samples_per_segment: int, *, scheme: str = 'g2',
                   estimation: str = 'auto',
                   time_law: bool = True) -> list[SampledMotion | MotionInputError]:
    """
    Dense samples of many independent motions, from keyframes alone.

    Equals ``interpolate_motion(...).sample(samples_per_segment)`` entry by entry (within
    rounding), but solves and samples all entries together and builds no ``SplineMotion``:
    the fastest way through the messages of a bag.

    Parameters
    ----------
    keyframes : sequence of tuple
        As for ``interpolate_motions``.
    samples_per_segment : int
        At least 1, as for ``SplineMotion.sample``.
    scheme : str
        One of ``SCHEMES`` for every motion (``'g1'`` with its default options).
    estimation : str
        As for ``interpolate_motions``.
    time_law : bool
        As for ``interpolate_motion``.

    Returns
    -------
    list
        Per entry, its ``SampledMotion``, or the ``MotionInputError`` that
        ``interpolate_motion`` raises for it.

    Raises
    ------
    MotionInputError
        For an unknown scheme or estimation, a ``time_law`` that is not a bool or a bad
        ``samples_per_segment``.

    """
    k = samples_per_segment_checked(samples_per_segment)
    estimation = estimation_checked(estimation, time_law)
    results: list[Any] = validate_entries(keyframes, scheme)
    joint = _joint_build(results, scheme, estimation)
    if joint is None:
        return results
    build = joint.build
    samples_per_segment_checked(k, len(build.table))
    first, last = joint.knot_range()
    with samples_allocated(k, len(build.table)):
        poses = sample_poses(build, k, last, time_law)
        u = sample_parameters(build.knot_data.knots, k)
    for i, lo, hi, report in zip(joint.index, (first * k).tolist(), (last * k + 1).tolist(),
                                 joint.reports()):
        results[i] = SampledMotion(u=u[lo:hi], positions=poses[lo:hi, :3],
                                   quat_xyzw=poses[lo:hi, 3:], report=report)
    return results


@dataclass(frozen=True)
class _JointBuild:
    """
    The build of the valid entries stored one after the other, and where each lies in it.

    Attributes
    ----------
    index : list of int
        The entries, in order.
    firsts, sizes : list of int
        First keyframe and number of keyframes of each in the joint sequence.
    warnings : list of tuple of str
        Each entry's validation notes.
    fitted : Fit
        The joint build and the estimation of every keyframe.

    """

    index: list[int]
    firsts: list[int]
    sizes: list[int]
    warnings: list[tuple[str, ...]]
    fitted: Fit

    @property
    def build(self) -> SchemeBuild:
        """Return the joint ``SchemeBuild``."""
        return self.fitted.build

    def knot_range(self) -> tuple[np.ndarray, np.ndarray]:
        """Return the first and last knot ``(E,)`` of every entry in the joint build."""
        firsts, sizes = np.array(self.firsts), np.array(self.sizes)
        return self.build.pieces * firsts, self.build.pieces * (firsts + sizes - 1)

    def reports(self) -> list[MotionReport]:
        """Return the ``MotionReport`` of every entry."""
        first, last = self.knot_range()
        return MotionReport.of(self.build, self.fitted.estimation).split(
            first, last, self.warnings, self.build.pieces)


def _joint_build(results: list, scheme: str, estimation: str) -> _JointBuild | None:
    """Build the entries that ``results`` holds ``Keyframes`` for, together; None if none."""
    index = [i for i, r in enumerate(results) if not isinstance(r, MotionInputError)]
    if not index:
        return None
    motions = [results[i] for i in index]
    joined = joined_keyframes(motions)
    options = scheme_options(scheme, None, None, len(joined.knots))
    return _JointBuild(index=index, firsts=joined.starts.tolist(),
                       sizes=[len(m.knots) for m in motions],
                       warnings=[m.warnings for m in motions],
                       fitted=fit(joined, GivenDerivatives(), estimation, options))
