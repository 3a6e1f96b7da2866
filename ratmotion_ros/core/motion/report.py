"""
What an interpolation changed or noticed: the report of a motion, and its split by motion.

``MotionReport.of`` reports a scheme build; a build of many motions stored one after the
other (``batch``, ``pieces``) is reported once and split into the motions' reports.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Sequence

import numpy as np

from ..constants import SHAPE_FALLBACK
from ..schemes.build import SchemeBuild


@dataclass(frozen=True)
class MotionReport:
    """
    What the interpolation changed or noticed.

    Attributes
    ----------
    perturbed_knots : ndarray of int
        Knots whose curvature data were changed (Remark 6; doc/theory.md, section 4).
    fallback_segments : ndarray of int
        Segments that do not use the requested scheme's own construction.
    fallback_reasons : ndarray of str
        The reason of each of ``fallback_segments`` (``constants``: ``'degenerate'`` and
        ``'pause'`` are expected paths, the others say the scheme could not serve the data).
    shape_guard_segments : ndarray of int
        Fallback segments whose G2 cubic the shape guard rejected.
    warnings : tuple of str
        Notes on the input, e.g. neighbouring rotations close to 180 degrees apart.
    estimation : ndarray of str, shape (N + 1,)
        Per keyframe, where its derivatives came from: ``'given'`` (all four given), else
        the estimation of those not given, ``'quartic'`` or ``'spline'``.

    """

    perturbed_knots: np.ndarray
    fallback_segments: np.ndarray
    fallback_reasons: np.ndarray
    shape_guard_segments: np.ndarray
    warnings: tuple[str, ...]
    estimation: np.ndarray

    @classmethod
    def of(cls, build: SchemeBuild, estimation: np.ndarray,
           warnings: Sequence[str] = ()) -> MotionReport:
        """
        Report a scheme build.

        Parameters
        ----------
        build : SchemeBuild
            The motion's segments and knot data.
        estimation : ndarray of str, shape (N + 1,)
            Per keyframe, the estimation of its data (``estimation.choice``).
        warnings : tuple of str
            Notes on the input, before the build's own.

        Returns
        -------
        MotionReport

        """
        reason = build.table.fallback_reason
        fallback = np.flatnonzero(reason != '')
        return cls(perturbed_knots=build.perturbations.knots, fallback_segments=fallback,
                   fallback_reasons=reason[fallback],
                   shape_guard_segments=np.flatnonzero(reason == SHAPE_FALLBACK),
                   warnings=tuple(warnings) + build.warnings, estimation=estimation)

    def split(self, first_knots: np.ndarray, last_knots: np.ndarray,
              warnings: Sequence[Sequence[str]], pieces: int = 1) -> list[MotionReport]:
        """
        Split the report of a joint build into those of its motions.

        Parameters
        ----------
        first_knots, last_knots : ndarray of int, shape (E,)
            First and last knot of every motion in the joint knot sequence.
        warnings : sequence of tuple of str
            Each motion's own notes.
        pieces : int
            Segments per keyframe interval (``SchemeBuild.pieces``): ``estimation`` is per
            keyframe.

        Returns
        -------
        list of MotionReport

        """
        knots = _by_motion(self.perturbed_knots, first_knots, last_knots + 1)
        fallback = _by_motion(self.fallback_segments, first_knots, last_knots)
        reasons = [self.fallback_reasons[part]
                   for part in _slices(self.fallback_segments, first_knots, last_knots)]
        shape = _by_motion(self.shape_guard_segments, first_knots, last_knots)
        return [MotionReport(perturbed_knots=k, fallback_segments=f, fallback_reasons=r,
                             shape_guard_segments=g, warnings=tuple(w),
                             estimation=self.estimation[lo:hi + 1])
                for k, f, r, g, w, lo, hi in zip(knots, fallback, reasons, shape, warnings,
                                                 (first_knots // pieces).tolist(),
                                                 (last_knots // pieces).tolist())]


def _slices(sorted_index: np.ndarray, lo: np.ndarray, hi: np.ndarray) -> list[slice]:
    """Per motion ``e``, the slice of ``sorted_index`` holding its values in ``[lo[e], hi[e])``."""
    a, b = np.searchsorted(sorted_index, lo), np.searchsorted(sorted_index, hi)
    return [slice(x, y) for x, y in zip(a.tolist(), b.tolist())]


def _by_motion(sorted_index: np.ndarray, lo: np.ndarray, hi: np.ndarray) -> list[np.ndarray]:
    """Per motion ``e``, the values of ``sorted_index`` in ``[lo[e], hi[e])`` minus ``lo[e]``."""
    # Most motions have none: their empty slices need no arithmetic.
    return [sorted_index[part] - low if part.stop > part.start else sorted_index[part]
            for part, low in zip(_slices(sorted_index, lo, hi), lo.tolist())]
