"""
Pauses: segments whose two keyframes are the same pose (a robot standing still).

The motion holds the pose over a pause and stays C2 in the knot parameter around it. Every
knot that bounds a pause is at rest: its first and second derivatives are zero, for the
translation and the rotation. The other knots' derivatives are estimated on the moving runs
(maximal sequences of segments that are not pauses) as on separate motions, with the spline
ends at rest clamped (zero slope or rate), so that no estimate reaches across a pause; next
to a knot at rest they are then limited so that the motion does not overshoot
(``without_overshoot``). On a pause the C2 quintic of the zero data is the constant pose, and
next to it the quintic comes to rest with zero velocity and acceleration. A G2 cubic cannot
meet zero first derivatives (Theorem 5's systems are singular): the G2 scheme builds the
quintic there, its fallback for degenerate segments, and such segments are reported with the
reason ``'pause'``.
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass

import numpy as np

from ..constants import DEGENERATE_FALLBACK, PAUSE_DOT, PAUSE_FALLBACK
from ..keyframes import Keyframes
from ..schemes.build import SchemeBuild

# Next to a knot at rest, the motion strays from the chord between the keyframes by at most
# this fraction of it (``without_overshoot``): room for a curved approach (the arc of a
# quarter turn strays 0.21 of its chord), none for a loop that noise at low speed would make.
MAX_ACROSS = 0.25
# Largest values on [0, 1] of the quintic Hermite basis functions of the first and second
# derivative at one end, t (1 - t)^3 (1 + 3 t) and t^2 (1 - t)^3 / 2: at 1/3 and 2/5.
H1 = 16.0 / 81.0
H2 = 54.0 / 3125.0


def same_poses(positions: np.ndarray, dots: np.ndarray) -> np.ndarray:
    """
    Neighbouring keyframes that are the same pose, ``(M - 1,)`` bool.

    Parameters
    ----------
    positions : ndarray, shape (M, 3)
        Keyframe positions of one or more motions stored one after the other.
    dots : ndarray, shape (M - 1,)
        Dot products of neighbouring unit, hemisphere-aligned quaternions (``q`` and ``-q``
        alike); NaN between two motions, which is never a pause.

    """
    same = dots > PAUSE_DOT
    # Positions are compared where the rotations repeat only: few pairs, if any.
    if not same.any():
        return same
    pairs = np.flatnonzero(same)
    same[pairs] = np.all(positions[pairs] == positions[pairs + 1], axis=1)
    return same


@dataclass(frozen=True)
class MovingRuns:
    """
    The keyframes of motions with pauses, regrouped for the estimation stage.

    Attributes
    ----------
    index : ndarray of int, shape (K,)
        Knots of the moving runs, increasing: a knot joining a run and a pause belongs to
        the run, a knot between two pauses to none.
    starts : ndarray of int, shape (R,)
        First entry of every run in ``index``, increasing from 0.
    rest : ndarray of bool, shape (M,)
        Knots at rest: those bounding a pause.
    clamped : ndarray of bool, shape (R, 2)
        Whether each run's first / last knot is at rest.

    """

    index: np.ndarray
    starts: np.ndarray
    rest: np.ndarray
    clamped: np.ndarray


def moving_runs(keyframes: Keyframes) -> MovingRuns:
    """
    Split validated keyframes into their moving runs.

    Parameters
    ----------
    keyframes : Keyframes
        One or more motions stored one after the other.

    Returns
    -------
    MovingRuns

    """
    moving = keyframes.active & ~keyframes.pause
    before, after = _sides(moving)
    in_run = before | after
    index = np.flatnonzero(in_run)
    # A run starts at a knot with a moving segment after it and none before it.
    starts = np.flatnonzero((after & ~before)[index])
    before, after = _sides(keyframes.pause)
    rest = before | after
    lasts = np.append(starts[1:], len(index)) - 1
    return MovingRuns(index=index, starts=starts, rest=rest,
                      clamped=np.stack([rest[index[starts]], rest[index[lasts]]], axis=1)
                      if len(index) else np.zeros((0, 2), dtype=bool))


def _sides(segments: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Knots ``(M,)`` whose segment before, and after, is marked in ``segments (M - 1,)``."""
    before = np.zeros(len(segments) + 1, dtype=bool)
    after = np.zeros(len(segments) + 1, dtype=bool)
    before[1:] = segments
    after[:-1] = segments
    return before, after


def paused_keyframes(keyframes: Keyframes) -> np.ndarray:
    """
    Keyframes of the motions that pause somewhere, ``(M,)`` bool.

    Parameters
    ----------
    keyframes : Keyframes
        One or more motions stored one after the other.

    """
    if not keyframes.pause.any():
        return np.zeros(len(keyframes.knots), dtype=bool)
    paused = np.logical_or.reduceat(np.append(keyframes.pause, False), keyframes.starts)
    return np.repeat(paused, np.diff(np.append(keyframes.starts, len(keyframes.knots))))


def with_pause_reasons(build: SchemeBuild, paused: np.ndarray) -> SchemeBuild:
    """
    Report the degenerate segments of motions with pauses that touch a knot at rest.

    Their reason becomes ``'pause'``: the pauses, their neighbours and the segments next to
    a knot that ``without_overshoot`` brought to rest (unless given derivatives say
    otherwise). A G2 cubic cannot meet zero first derivatives.

    Parameters
    ----------
    build : SchemeBuild
        Any scheme's build; a keyframe interval of ``build.pieces`` segments counts as one.
    paused : ndarray of bool, shape (M,)
        Per keyframe of the build, whether its motion pauses (``paused_keyframes``).

    Returns
    -------
    SchemeBuild
        ``build`` itself where no segment changes.

    """
    if not paused.any():
        return build
    # The keyframes' knots (keyframe i is knot pieces * i) at rest, in motions with a pause.
    data = build.knot_data
    keys = slice(None, None, build.pieces)
    rest = ~(np.any(data.dc[keys] != 0.0, axis=1) | np.any(data.ddc[keys] != 0.0, axis=1)
             | np.any(data.dq[keys] != 0.0, axis=1) | np.any(data.ddq[keys] != 0.0, axis=1))
    rest &= paused
    reason = build.table.fallback_reason
    interval = np.arange(len(reason)) // build.pieces
    relabel = (rest[interval] | rest[interval + 1]) & (reason == DEGENERATE_FALLBACK)
    if not relabel.any():
        return build
    table = dataclasses.replace(build.table,
                                fallback_reason=np.where(relabel, PAUSE_FALLBACK, reason))
    return dataclasses.replace(build, table=table)


def without_overshoot(knots: np.ndarray, values: np.ndarray, first: np.ndarray,
                      second: np.ndarray, rest: np.ndarray, active: np.ndarray) -> None:
    """
    Limit the derivatives next to knots at rest so that the quintics there do not overshoot.

    On a segment from a moving knot ``e`` to a knot at rest, with ``d`` the chord from ``e``
    to the knot at rest, the quintic Hermite interpolant is at rest at one end, which gives
    two bounds for the data ``x'_e``, ``x''_e`` at the other:

    - Along ``d``, in the local parameter towards the knot at rest and relative to ``|d|``,
      it has the derivative ``(1 - t)^2 g(t)`` with ``g(t) = m + (2 m + a) t +
      (30 - 15 m - 5 a / 2) t^2``, ``m = h <x'_e, d> / |d|^2``, ``a = h^2 <x''_e, d> /
      |d|^2``: it neither passes the pose at rest nor backs away from it iff ``g >= 0`` on
      [0, 1].
    - Across ``d``, its distance from the chord is at most ``H1 h |p'| + H2 h^2 |p''|``
      (``p'``, ``p''`` the parts of ``x'_e``, ``x''_e`` across ``d``, ``H1``, ``H2`` the
      largest values of the quintic Hermite basis functions of the first and second
      derivative), which must stay below ``MAX_ACROSS |d|``.

    Scaling ``x'_e`` and ``x''_e`` by ``lambda`` scales the non-constant part of ``g`` and the
    distance, and ``lambda = 0`` gives the smoothstep along the chord: each moving knot takes
    the largest ``lambda <= 1`` that keeps its segments to both bounds (a smaller one would
    too). A knot whose ``lambda`` is zero comes to rest and limits its other segment in turn.
    The data stay those of both segments at every knot, so the motion stays C2 there.

    Parameters
    ----------
    knots : ndarray, shape (M,)
        Knots of one or more motions stored one after the other.
    values : ndarray, shape (M, d)
        Keyframe values (positions, or aligned quaternions).
    first, second : ndarray, shape (M, d)
        Their derivatives, zero at the knots at rest; scaled in place.
    rest : ndarray of bool, shape (M,)
        Knots at rest.
    active : ndarray of bool, shape (M - 1,)
        Segments within a motion (``Keyframes.active``).

    """
    rest = rest.copy()
    changed = rest
    # Each pass limits the segments next to the knots that came to rest in the one before:
    # one pass, unless a knot had to be brought to rest.
    while changed.any():
        seg = np.flatnonzero(active & (rest[:-1] != rest[1:]) & (changed[:-1] | changed[1:]))
        moving = np.where(rest[seg], seg + 1, seg)
        chord = values[np.where(rest[seg], seg, seg + 1)] - values[moving]
        length = np.sqrt(np.sum(chord * chord, axis=1))
        x1, x2 = first[moving], second[moving]
        h = knots[seg + 1] - knots[seg]
        with np.errstate(divide='ignore', invalid='ignore'):
            along1 = np.sum(x1 * chord, axis=1) / length ** 2
            along2 = np.sum(x2 * chord, axis=1) / length ** 2
            across = (H1 * h * np.linalg.norm(x1 - along1[:, None] * chord, axis=1)
                      + H2 * h * h * np.linalg.norm(x2 - along2[:, None] * chord, axis=1))
            towards = np.where(rest[seg], -1.0, 1.0)
            scale = np.minimum(_monotone_scale(towards * h * along1, h * h * along2),
                               np.where(across > MAX_ACROSS * length,
                                        MAX_ACROSS * length / across, 1.0))
        # Equal keyframes (d = 0): only the knot at rest stays between them.
        scale[length == 0.0] = 0.0
        per_knot = np.ones(len(knots))
        np.minimum.at(per_knot, moving, scale)
        first *= per_knot[:, None]
        second *= per_knot[:, None]
        changed = (per_knot == 0.0) & ~rest
        rest |= changed


def _monotone_scale(m: np.ndarray, a: np.ndarray) -> np.ndarray:
    """
    Largest ``lambda`` in [0, 1] with ``g >= 0`` on [0, 1] for ``lambda m, lambda a``, ``(K,)``.

    ``g`` as in ``without_overshoot``; ``lambda = 0`` always qualifies.
    """
    with np.errstate(divide='ignore', invalid='ignore', over='ignore'):
        # Smallest B(x) = g(1 / x) / (1 / x)^2 - 30 over x >= 1, at the vertex or at x = 1.
        x = np.maximum(np.where(m > 0.0, -(2.0 * m + a) / (2.0 * m), 1.0), 1.0)
        lowest = m * x * x + (2.0 * m + a) * x - (15.0 * m + 2.5 * a)
        scale = np.where(lowest >= 0.0, 1.0, np.minimum(1.0, 30.0 / -lowest))
    # Moving away from the end at rest, or curving away from it at no speed: no scale is
    # monotone but zero; nor is any where the ratios are not finite.
    scale[(m < 0.0) | (m == 0.0) & (a < 0.0) | np.isnan(scale)] = 0.0
    return scale
