"""
Long motions built a piece at a time: bounded memory, the segments of a whole build.

A ``SplineMotion`` holds about a kilobyte per segment once it is evaluated (control points,
monomial planes, time laws, the segment table), so a recorded stream of a million keyframes
would need a gigabyte. :func:`fit_pieces` validates and estimates the keyframes of one or many
motions at once, as ``interpolate_motions`` does (the estimation is global: one spline through
all the keyframes of a motion), and returns a :class:`PiecewiseMotion`, which builds the
segments ``piece_intervals`` keyframe intervals at a time when it is evaluated there and keeps
the last piece built.

Each piece is built on its knots' data and ``HALO`` keyframe intervals more on either side,
and keeps its own segments: they are those of the whole build, to the bit. What a scheme does
at a knot depends on the data of the knots around it only (the G2 scheme's perturbation of
Remark 6 and its shape remedy reach three knots each way at most, the G1 and C2 schemes'
none), and every other step of a segment is computed from the data at its two ends.
``'auto'`` decides each motion on the pieces of a trial G2 build in the same way
(``estimation.choice``).
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass
import functools
from typing import Any, Sequence

import numpy as np
from numpy.typing import ArrayLike

from .batch import Entry
from .constants import FALLBACK_REASONS, SHAPE_FALLBACK
from .errors import MotionInputError
from .estimation.choice import estimated_data, inconsistent_knots, motions_consistent
from .estimation.choice import EstimatedData
from .estimation.pauses import paused_keyframes, with_pause_reasons
from .hermite_data import GivenDerivatives
from .knot_data import KnotData
from .motion.kinematics import Kinematics
from .motion.report import MotionReport
from .motion.spline_motion import SplineMotion
from .pipeline import joined_keyframes
from .schemes.build import SchemeBuild
from .schemes.g2.scheme import build_g2
from .schemes.stage import build_scheme
from .schemes.stage import SchemeOptions
from .validation import estimation_checked, parameters_checked, scheme_options
from .validation import validate_entries

# Keyframe intervals of a piece: some 25 MB of segments while it is built.
PIECE_INTERVALS = 1 << 14
# Keyframe intervals of data on either side of a piece, past the reach of any scheme's step.
HALO = 8


@dataclass(frozen=True, eq=False)
class FittedPieces:
    """
    What ``fit_pieces`` made of its entries.

    Attributes
    ----------
    results : list
        Per entry: None where it is part of ``motion``, else the ``MotionInputError`` that
        ``interpolate_motion`` raises for it.
    motion : PiecewiseMotion or None
        The entries fitted, stored one after the other in their order; None if none is.

    """

    results: list[MotionInputError | None]
    motion: PiecewiseMotion | None


def fit_pieces(keyframes: Sequence[Entry], *, scheme: str = 'g2', estimation: str = 'auto',
               time_law: bool = True, piece_intervals: int = PIECE_INTERVALS) -> FittedPieces:
    """
    Validate and estimate many motions at once, to be built piece by piece as evaluated.

    Parameters
    ----------
    keyframes : sequence of tuple
        ``(positions, quat_xyzw, times or None)`` per motion, as for ``interpolate_motions``.
        To be evaluated as one ``PiecewiseMotion``, the fitted motions' knots must increase
        from one motion to the next (timed motions on one clock, in time order).
    scheme : str
        One of ``SCHEMES`` for every motion (``'g1'`` with its default options).
    estimation : str
        One of ``ESTIMATIONS``, as for ``interpolate_motions``.
    time_law : bool
        As for ``interpolate_motion``.
    piece_intervals : int
        Keyframe intervals built at a time.

    Returns
    -------
    FittedPieces

    Raises
    ------
    MotionInputError
        For an unknown scheme or estimation, or a ``time_law`` that is not a bool.

    """
    estimation = estimation_checked(estimation, time_law)
    results = validate_entries(keyframes, scheme)
    fitted = [r for r in results if not isinstance(r, MotionInputError)]
    out = [r if isinstance(r, MotionInputError) else None for r in results]
    if not fitted:
        return FittedPieces(out, None)
    joined = joined_keyframes(fitted)
    options = scheme_options(scheme, None, None, len(joined.knots))
    data = estimated_data(joined, GivenDerivatives(), estimation,
                          functools.partial(_piece_trial, piece_intervals=piece_intervals))
    return FittedPieces(out, PiecewiseMotion(
        data, options, paused_keyframes(joined), joined.starts,
        tuple(m.warnings for m in fitted), time_law, piece_intervals))


def _bounds(n_intervals: int, piece: int, piece_intervals: int) -> tuple[int, int, int, int]:
    """Keyframe intervals ``[lo, hi)`` of a piece, and ``[a, b)`` of its data, halo included."""
    lo = piece * piece_intervals
    hi = min(lo + piece_intervals, n_intervals)
    return lo, hi, max(lo - HALO, 0), min(hi + HALO, n_intervals)


def _piece_trial(knot_data: KnotData, starts: np.ndarray,
                 piece_intervals: int) -> tuple[np.ndarray, None]:
    """``estimation.choice.g2_trial`` piece by piece: the motions' verdicts, no build kept."""
    n_knots = len(knot_data.knots)
    bad, solved = np.empty(n_knots, dtype=bool), np.empty(n_knots, dtype=bool)
    for piece in range(-(-(n_knots - 1) // piece_intervals)):
        lo, hi, a, b = _bounds(n_knots - 1, piece, piece_intervals)
        piece_bad, piece_solved = inconsistent_knots(build_g2(knot_data.part(a, b + 1)))
        # Its knots lo .. hi - 1 (the last piece: the last knot too).
        end = hi + 1 if hi == n_knots - 1 else hi
        bad[lo:end], solved[lo:end] = piece_bad[lo - a:end - a], piece_solved[lo - a:end - a]
    return motions_consistent(bad, solved, starts), None


# The fallback reasons of the pieces' reports, by code: a byte per segment, not a string.
_REASONS = np.array(('',) + FALLBACK_REASONS)


@dataclass(frozen=True)
class _PieceReport:
    """What a piece's build did, in the knots and segments of the whole (``MotionReport``)."""

    perturbed_knots: np.ndarray
    fallback_segments: np.ndarray
    # Indices into ``_REASONS``.
    fallback_codes: np.ndarray
    # Segments per keyframe interval (``SchemeBuild.pieces``).
    pieces: int


class PiecewiseMotion:
    """
    Motions stored one after the other, built a piece at a time where they are evaluated.

    Evaluated at increasing parameters (chunk after chunk, as a stream's output is), it holds
    one piece's segments; evaluated anywhere, it builds the pieces it needs again. Its poses,
    velocities and accelerations are those of ``interpolate_motions`` on the same entries, to
    the bit: each parameter is evaluated in the motion it lies in, whose last knot belongs to
    its last segment.

    Attributes
    ----------
    knots : ndarray, shape (K,)
        The keyframes' knots of every motion, one motion after the other.
    starts : ndarray of int, shape (E,)
        The first keyframe of every motion.

    """

    def __init__(self, data: EstimatedData, options: SchemeOptions, paused: np.ndarray,
                 starts: np.ndarray, warnings: tuple[tuple[str, ...], ...], time_law: bool,
                 piece_intervals: int) -> None:
        self.knots = data.knot_data.knots
        self.starts = starts
        self._data, self._options, self._paused = data, options, paused
        self._warnings, self._time_law = warnings, time_law
        self._piece_intervals = piece_intervals
        self._ends = np.append(starts[1:], len(self.knots)) - 1
        # The piece built last: its index, its build and the motions made of it so far.
        self._built: tuple[int | None, SchemeBuild | None, dict[int, SplineMotion]] = (
            None, None, {})
        self._reports: dict[int, _PieceReport] = {}

    @property
    def _pieces(self) -> int:
        return -(-(len(self.knots) - 1) // self._piece_intervals)

    def _build(self, piece: int) -> SchemeBuild:
        """Return the ``SchemeBuild`` of one piece's keyframes, as the last one built or anew."""
        built = self._built[1]
        if self._built[0] == piece and built is not None:
            return built
        lo, hi, a, b = _bounds(len(self.knots) - 1, piece, self._piece_intervals)
        options = self._options
        if options.g1_phi is not None:
            options = dataclasses.replace(options, g1_phi=options.g1_phi[a:b])
        build = with_pause_reasons(build_scheme(self._data.knot_data.part(a, b + 1), options),
                                   self._paused[a:b + 1]).part(lo - a, hi - lo + 1)
        if piece not in self._reports:
            self._reports[piece] = self._report(build, lo, hi)
        self._built = (piece, build, {})
        return build

    def _motion(self, piece: int, motion: int) -> SplineMotion:
        """Return the ``SplineMotion`` of one motion's keyframes within one piece."""
        build = self._build(piece)
        made = self._built[2]
        if motion not in made:
            lo = piece * self._piece_intervals
            first = max(lo, int(self.starts[motion]))
            last = min(lo + self._piece_intervals, int(self._ends[motion]))
            made[motion] = SplineMotion(build.part(first - lo, last - first + 1), None,
                                        self._time_law)
        return made[motion]

    def _report(self, build: SchemeBuild, lo: int, hi: int) -> _PieceReport:
        """Report the piece's changes in the whole's numbering, its last knot to the next."""
        pieces = build.pieces
        knots = build.perturbations.knots
        if hi < len(self.knots) - 1:
            knots = knots[knots < pieces * (hi - lo)]
        reason = build.table.fallback_reason
        fallback = np.flatnonzero(reason != '')
        codes = np.zeros(len(fallback), dtype=np.int8)
        for code, name in enumerate(FALLBACK_REASONS, 1):
            codes[reason[fallback] == name] = code
        return _PieceReport(perturbed_knots=knots + pieces * lo,
                            fallback_segments=fallback + pieces * lo, fallback_codes=codes,
                            pieces=pieces)

    def _groups(self, u: ArrayLike) -> tuple[np.ndarray, list[tuple[tuple[int, int], Any]]]:
        """
        Validate ``u``, and group its rows by the piece and motion they lie in, in order.

        A knot belongs to the interval it starts, a motion's last knot to its last one.
        """
        u = parameters_checked(u, self.knots[0], self.knots[-1])
        interval = np.searchsorted(self.knots, u, side='right') - 1
        motion = np.searchsorted(self.starts, interval, side='right') - 1
        end = self._ends[motion]
        outside = (interval >= end) & (u > self.knots[end])
        if outside.any():
            at = np.flatnonzero(outside)[0]
            raise MotionInputError(f'u must lie within one of the motions; got u[{at}] = '
                                   f'{u[at]}, between two of them')
        interval = np.minimum(interval, end - 1)
        key = (interval // self._piece_intervals) * len(self.starts) + motion
        if len(key) and (key == key[0]).all():
            # The usual chunk of samples: all in one motion and piece.
            groups: list[tuple[int, Any]] = [(int(key[0]), slice(None))]
        else:
            groups = [(k, np.flatnonzero(key == k)) for k in np.unique(key).tolist()]
        return u, [(divmod(k, len(self.starts)), rows) for k, rows in groups]

    def evaluate(self, u: ArrayLike) -> tuple[np.ndarray, np.ndarray]:
        """
        Pose of the body at parameters ``u``, as ``SplineMotion.evaluate``.

        Parameters
        ----------
        u : array_like, shape (M,)
            Parameters within the motions.

        Returns
        -------
        positions : ndarray, shape (M, 3)
        quat_xyzw : ndarray, shape (M, 4)

        """
        u, groups = self._groups(u)
        poses = np.empty((len(u), 7))
        for (piece, motion), rows in groups:
            poses[rows, :3], poses[rows, 3:] = self._motion(piece, motion).evaluate(u[rows])
        return poses[:, :3], poses[:, 3:]

    def kinematics(self, u: ArrayLike) -> Kinematics:
        """
        Velocities and accelerations at ``u``, as ``SplineMotion.kinematics``.

        Parameters
        ----------
        u : array_like, shape (M,)
            Parameters within the motions.

        Returns
        -------
        Kinematics

        """
        u, groups = self._groups(u)
        parts = [(rows, self._motion(piece, motion).kinematics(u[rows]))
                 for (piece, motion), rows in groups]
        if len(parts) == 1:
            return parts[0][1]
        fields = [f.name for f in dataclasses.fields(parts[0][1])]
        out = {name: np.empty((len(u), 3)) for name in fields}
        for rows, part in parts:
            for name in fields:
                out[name][rows] = getattr(part, name)
        return type(parts[0][1])(**out)

    def reports(self) -> list[MotionReport]:
        """
        Return the ``MotionReport`` of every motion, as ``interpolate_motions`` gives them.

        The pieces not evaluated yet are built for it (and not kept).

        Returns
        -------
        list of MotionReport
            In the order of the motions.

        """
        kept = self._built
        for piece in range(self._pieces):
            if piece not in self._reports:
                self._build(piece)
        self._built = kept
        parts = [self._reports[piece] for piece in range(self._pieces)]
        reasons = _REASONS[np.concatenate([p.fallback_codes for p in parts])]
        fallback = np.concatenate([p.fallback_segments for p in parts])
        joint = MotionReport(
            perturbed_knots=np.concatenate([p.perturbed_knots for p in parts]),
            fallback_segments=fallback, fallback_reasons=reasons,
            shape_guard_segments=fallback[reasons == SHAPE_FALLBACK], warnings=(),
            estimation=self._data.estimation)
        pieces = parts[0].pieces
        return joint.split(pieces * self.starts, pieces * self._ends, self._warnings, pieces)
