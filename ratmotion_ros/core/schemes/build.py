"""What every scheme builds from knot data, in one type for all schemes."""

from __future__ import annotations

from dataclasses import dataclass

from .g2.perturbation import Perturbations
from .segments import SegmentGroup, SegmentTable
from ..knot_data import KnotData


@dataclass(frozen=True)
class SchemeBuild:
    """
    The segments of a motion and the data they interpolate, as a scheme returns them.

    Attributes
    ----------
    knot_data : KnotData
        The data at the motion's knots: the input data, with the G2 scheme's perturbed
        curvature quaternions, or the G1 scheme's knots of the pieces.
    groups : tuple of SegmentGroup
        The segments by degree, with their control points: every active segment once.
        Inactive segments (``knot_data.active``) are in a group where building them costs
        less than leaving them out, and nothing reads their curves.
    table : SegmentTable
        One record per segment; those of inactive segments are unspecified.
    perturbations : Perturbations
        Every change made to the curvature data.
    warnings : tuple of str
        Notes of the scheme on the motion (knot indices of ``knot_data``).
    pieces : int
        Segments per keyframe interval: keyframe ``i`` is knot ``pieces * i``.

    """

    knot_data: KnotData
    groups: tuple[SegmentGroup, ...]
    table: SegmentTable
    perturbations: Perturbations
    warnings: tuple[str, ...]
    pieces: int

    def part(self, first: int, count: int) -> SchemeBuild:
        """
        Return the build of keyframes ``first .. first + count - 1``: one motion of several.

        The warnings are not carried over: they name knots of the joint build.
        """
        lo, hi = self.pieces * first, self.pieces * (first + count - 1)
        return SchemeBuild(knot_data=self.knot_data.part(lo, hi + 1),
                           groups=tuple(g for g in (g.part(lo, hi) for g in self.groups)
                                        if len(g.index)),
                           table=self.table.take(slice(lo, hi)),
                           perturbations=self.perturbations.part(lo, hi + 1), warnings=(),
                           pieces=self.pieces)
