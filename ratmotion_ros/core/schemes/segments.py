"""Per-segment records of a spline motion and the control points they carry."""

from __future__ import annotations

from dataclasses import dataclass, fields
from typing import Iterator

import numpy as np


@dataclass(frozen=True)
class Segment:
    """
    One segment of a motion, as reported by ``SplineMotion.segments[i]``.

    Attributes
    ----------
    index : int
        Segment ``i`` spans knots ``i`` and ``i + 1``.
    scheme : str
        ``'g2'``, ``'c2'``, ``'g1'`` or ``'c2_fallback'`` (a G2 segment replaced by the C2
        quintic of doc/theory.md, section 6).
    degree : int
        Degree of every point trajectory on this segment (twice the quaternion degree).
    phi : tuple of float
        ``(phi_0', phi_1', phi_0'', phi_1'')``, derivatives of the reparameterization.
    lam : tuple of float
        ``(lambda_0', lambda_1', lambda_0'', lambda_1'')``, derivatives of the scaling.
    fallback_reason : str
        Empty, or why the scheme's own construction was not used: ``'degenerate'``,
        ``'unsolvable'``, ``'shape'`` (the rotation guard, or the origin or rotation strayed
        from the C2 quintic's: ``quintic_guard``) or ``'time_law'`` (the time law would
        not be monotone) for the G2 cubic; G1: ``g1_quartic.build_g1``. Both:
        ``'pause'``, a segment starting or ending at rest (``pauses``).
    min_norm, max_norm : float
        Smallest and largest ``|q(t)|`` seen by the shape guard.
    excursion : float
        Largest rotation angle (rad) between the motion and the shortest arc between the
        keyframe rotations.
    excursion_bound : float
        The guard's bound for this segment.

    """

    index: int
    scheme: str
    degree: int
    phi: tuple[float, ...]
    lam: tuple[float, ...]
    fallback_reason: str
    min_norm: float
    max_norm: float
    excursion: float
    excursion_bound: float


@dataclass(frozen=True)
class SegmentTable:
    """
    All segments as arrays, with one ``Segment`` record per index on demand.

    Attributes
    ----------
    scheme, fallback_reason : ndarray of str, shape (S,)
    degree : ndarray of int, shape (S,)
    phi, lam : ndarray, shape (S, 4)
    min_norm, max_norm, excursion, excursion_bound : ndarray, shape (S,)

    """

    scheme: np.ndarray
    degree: np.ndarray
    phi: np.ndarray
    lam: np.ndarray
    fallback_reason: np.ndarray
    min_norm: np.ndarray
    max_norm: np.ndarray
    excursion: np.ndarray
    excursion_bound: np.ndarray

    def take(self, index: slice | np.ndarray) -> SegmentTable:
        """Return the table of the segments selected by ``index`` (a slice or indices)."""
        return SegmentTable(**{f.name: getattr(self, f.name)[index] for f in fields(self)})

    def __len__(self) -> int:
        """Return the number of segments."""
        return len(self.scheme)

    def __getitem__(self, index: int) -> Segment:
        """Return the record of segment ``index``."""
        i = range(len(self))[index]
        return Segment(index=i, scheme=str(self.scheme[i]), degree=int(self.degree[i]),
                       phi=tuple(float(x) for x in self.phi[i]),
                       lam=tuple(float(x) for x in self.lam[i]),
                       fallback_reason=str(self.fallback_reason[i]),
                       min_norm=float(self.min_norm[i]), max_norm=float(self.max_norm[i]),
                       excursion=float(self.excursion[i]),
                       excursion_bound=float(self.excursion_bound[i]))

    def __iter__(self) -> Iterator[Segment]:
        """Iterate over the segment records."""
        return (self[i] for i in range(len(self)))


@dataclass(frozen=True)
class SegmentGroup:
    """
    Segments that share one quaternion degree, with their native control points.

    Attributes
    ----------
    index : ndarray of int, shape (K,)
        Which segments of the motion.
    q_ctrl : ndarray, shape (K, n + 1, 4)
        Bézier control quaternions (``quat_wxyz``), local parameter ``t in [0, 1]``.
    w_ctrl : ndarray, shape (K, m + 1, 3)
        Bézier control points of the numerator ``w`` of the origin's trajectory
        ``c0 + w / r``, ``c0`` the position at the segment's first knot (``knot_data.c``).

    """

    index: np.ndarray
    q_ctrl: np.ndarray
    w_ctrl: np.ndarray

    def part(self, lo: int, hi: int) -> SegmentGroup:
        """Return the segments ``lo .. hi - 1`` of this group, renumbered from ``lo``."""
        a, b = np.searchsorted(self.index, [lo, hi])
        return SegmentGroup(index=self.index[a:b] - lo, q_ctrl=self.q_ctrl[a:b],
                            w_ctrl=self.w_ctrl[a:b])
