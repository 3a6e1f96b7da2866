"""
Every check of the core's input, one function per rule, and the messages they raise.

A motion's keyframes are checked by ``validate_motion``; many motions at once by
``validate_entries``, which applies the same row-wise rules to all entries stored one after
the other and lets ``validate_motion`` word the error of any entry that breaks one.
"""

from __future__ import annotations

import contextlib
from dataclasses import dataclass
import numbers
from typing import Any, Iterator, Sequence

import numpy as np

from .constants import AMBIGUOUS_DOT, ESTIMATIONS, G1_INSERTED, GAP_NEIGHBOURS
from .constants import MAX_G1_PHI, MAX_POSITION, MAX_QUAT_RATE, MAX_SAMPLES, MAX_TIME_SPAN
from .constants import MIN_GAP_RATIO, MIN_QUAT_NORM, MIN_TIME_GAP, SCHEMES
from .errors import MotionInputError
from .estimation.pauses import same_poses
from .hermite_data import given_derivatives, GivenDerivatives, HermiteData
from .keyframes import aligned_quaternions, Keyframes, quaternion_norms
from .schemes.stage import SchemeOptions

_ONE_MOTION = np.zeros(1, dtype=np.int64)
# dtype kinds taken for real numbers: signed and unsigned integers, floats. Not bool,
# complex, datetime, timedelta, object, string or void.
_REAL_KINDS = 'iuf'
_ENTRY = 'a tuple (positions, quat_xyzw, times or None)'


@dataclass(frozen=True)
class ValidMotion:
    """
    One motion's validated input.

    Attributes
    ----------
    keyframes : Keyframes
    given : GivenDerivatives
    options : SchemeOptions

    """

    keyframes: Keyframes
    given: GivenDerivatives
    options: SchemeOptions


def validate_motion(positions: Any, quat_xyzw: Any, times: Any, scheme: Any,
                    hermite: Any = None, g1_phi: Any = None,
                    g1_inserted: Any = None) -> ValidMotion:
    """Validate one motion's input (every ``MotionInputError`` of ``interpolate_motion``)."""
    positions, position_peak = _real_array('positions', positions, 3)
    n_knots = len(positions)
    if n_knots < 2:
        raise MotionInputError(f'positions must hold at least 2 keyframes, got {n_knots}')
    quat_xyzw, quat_peak = _real_array('quat_xyzw', quat_xyzw, 4, n_knots)
    options = scheme_options(scheme, g1_phi, g1_inserted, n_knots)
    knots = _knots(times, n_knots)
    hermite, peaks = _hermite(hermite, n_knots)
    # The gate of the row rules: the peaks are finite only if every value is.
    if not (position_peak <= MAX_POSITION and quat_peak < np.inf and _times_pass(times, knots)):
        raise MotionInputError(first_violation(positions, quat_xyzw, knots))
    aligned = aligned_quaternions(quat_xyzw, _ONE_MOTION)
    if np.min(aligned.norms) < MIN_QUAT_NORM:
        raise MotionInputError(first_violation(positions, quat_xyzw, knots))
    _hermite_bounded(hermite, peaks, knots[-1] - knots[0], aligned.norms)
    keyframes = Keyframes(knots=knots, positions=positions, q=aligned.q, signs=aligned.signs,
                          norms=aligned.norms, starts=_ONE_MOTION,
                          pause=same_poses(positions, aligned.dots),
                          warnings=ambiguity_warnings(aligned.dots))
    return ValidMotion(keyframes=keyframes, given=given_derivatives(hermite, keyframes),
                       options=options)


def validate_entries(entries: Sequence[Any], scheme: str) -> list[Keyframes | MotionInputError]:
    """
    Validate many motions given by keyframes alone.

    Parameters
    ----------
    entries : sequence of tuple
        ``(positions, quat_xyzw, times or None)`` per motion.
    scheme : str
        The scheme every motion will use.

    Returns
    -------
    list
        Per entry its ``Keyframes``, or the ``MotionInputError`` of ``validate_motion``.

    Raises
    ------
    MotionInputError
        For an unknown scheme.

    """
    scheme_checked(scheme)
    try:
        entries = list(entries)
    except TypeError:
        raise MotionInputError(f'keyframes must be a sequence of {_ENTRY} per motion, got '
                               f'{type(entries).__name__}') from None
    plain = [i for i, entry in enumerate(entries) if _plain(entry)]
    results: list[Any] = [None] * len(entries)
    for i, keyframes in zip(plain, _plain_entries([entries[i] for i in plain])):
        results[i] = keyframes
    for i, entry in enumerate(entries):
        if results[i] is None:
            try:
                positions, quat_xyzw, times = _entry_checked(entry)
                results[i] = validate_motion(positions, quat_xyzw, times, scheme).keyframes
            except MotionInputError as exc:
                results[i] = exc
    return results


def _entry_checked(entry: Any) -> Sequence[Any]:
    """``entry`` if it is a tuple (or list) of three, or MotionInputError."""
    if isinstance(entry, (tuple, list)) and len(entry) == 3:
        return entry
    found = (f'a {type(entry).__name__} of length {len(entry)}'
             if isinstance(entry, (tuple, list)) else type(entry).__name__)
    raise MotionInputError(f'each entry must be {_ENTRY}, got {found}')


def _plain(entry):
    """Whether an entry is made of float arrays of consistent shapes, at least 2 keyframes."""
    if not (isinstance(entry, (tuple, list)) and len(entry) == 3):
        return False
    positions, quat_xyzw, times = entry
    if not (isinstance(positions, np.ndarray) and positions.dtype == np.float64
            and isinstance(quat_xyzw, np.ndarray) and quat_xyzw.dtype == np.float64
            and (times is None or isinstance(times, np.ndarray) and times.dtype == np.float64)):
        return False
    n = len(positions) if positions.ndim else 0
    return (n >= 2 and positions.shape == (n, 3) and quat_xyzw.shape == (n, 4)
            and (times is None or times.shape == (n,)))


def _plain_entries(entries):
    """
    Per plain entry its ``Keyframes``, or the ``MotionInputError`` of the first rule it breaks.

    The row rules are applied to all entries as one array; ``first_violation`` words the
    error of an entry that breaks one.
    """
    if not entries:
        return []
    sizes = np.array([len(positions) for positions, _, _ in entries])
    starts = np.concatenate([[0], np.cumsum(sizes)[:-1]]).astype(np.int64)
    # One entry's arrays as they are (C-contiguous, as the kernels take them): a long motion
    # is not copied.
    positions, quat_xyzw = (np.ascontiguousarray(array) for array in (
        np.concatenate([entry[column] for entry in entries]) if len(entries) > 1
        else entries[0][column] for column in (0, 1)))
    if all(times is None for _, _, times in entries):
        # Knots 0..N of every entry at once: the row number minus the entry's first row.
        knots = (np.arange(len(positions)) - np.repeat(starts, sizes)).astype(float)
    elif len(entries) == 1:
        knots = np.ascontiguousarray(entries[0][2])
    else:
        knots = np.concatenate([np.arange(n, dtype=float) if times is None else times
                                for (_, _, times), n in zip(entries, sizes)])
    aligned = aligned_quaternions(quat_xyzw, starts)
    lasts = starts + sizes - 1
    first, last = np.repeat(starts, sizes), np.repeat(lasts, sizes)
    broken = _broken_rows(positions, quat_xyzw, knots, aligned.norms, first, last)
    bad = np.logical_or.reduceat(broken, starts) | long_spans(_span(knots, starts, lasts))
    pause = same_poses(positions, aligned.dots)
    ambiguous = np.logical_or.reduceat(np.append(aligned.dots <= AMBIGUOUS_DOT, False), starts)
    out = []
    for start, size, is_bad, is_ambiguous in zip(starts.tolist(), sizes.tolist(), bad.tolist(),
                                                 ambiguous.tolist()):
        rows = slice(start, start + size)
        if is_bad:
            out.append(MotionInputError(first_violation(positions[rows], quat_xyzw[rows],
                                                        knots[rows])))
            continue
        warnings = ambiguity_warnings(aligned.dots[start:start + size - 1]) if is_ambiguous \
            else ()
        out.append(Keyframes(knots=knots[rows], positions=positions[rows], q=aligned.q[rows],
                             signs=aligned.signs[rows], norms=aligned.norms[rows],
                             starts=_ONE_MOTION, pause=pause[start:start + size - 1],
                             warnings=warnings))
    return out


def _broken_rows(positions, quat_xyzw, knots, norms, first, last):
    """
    Rows ``(M,)`` that break a row rule of their motion; a pair of rows counts for its first.

    ``first`` and ``last`` ``(M,)`` are the first and last row of each row's motion.
    """
    broken = (nonfinite_rows(positions) | nonfinite_rows(quat_xyzw) | ~np.isfinite(knots)
              | large_rows(positions) | zero_quaternions(norms))
    within = first[:-1] == first[1:]
    broken[:-1] |= within & (falling_pairs(knots) | short_gaps(knots, first, last))
    return broken


# The rules of keyframe rows, one mask function each: True where a row (or pair of rows)
# breaks the rule. ``first_violation`` words the first one broken.

def nonfinite_rows(array: np.ndarray) -> np.ndarray:
    """
    Rows holding NaN or inf.

    Parameters
    ----------
    array : ndarray, shape (M, k)
        Rows of values.

    Returns
    -------
    ndarray of bool, shape (M,)

    """
    finite = np.isfinite(array)
    # The common case in one reduction: a reduction along the short rows is much slower.
    if finite.all():
        return np.zeros(len(array), dtype=bool)
    return ~finite.all(axis=1)


def large_rows(array: np.ndarray, limit: float = MAX_POSITION) -> np.ndarray:
    """
    Rows holding a value larger than ``limit`` in absolute value (NaN is not larger).

    Parameters
    ----------
    array : ndarray, shape (M, k)
        Rows of values.
    limit : float
        The largest absolute value allowed.

    Returns
    -------
    ndarray of bool, shape (M,)

    """
    large = np.abs(array) > limit
    if not large.any():
        return np.zeros(len(array), dtype=bool)
    return large.any(axis=1)


def zero_quaternions(norms: np.ndarray) -> np.ndarray:
    """
    Quaternions too short to give a rotation: ``|q| < MIN_QUAT_NORM``.

    Parameters
    ----------
    norms : ndarray, shape (M,)
        ``|quat_xyzw|`` of every row, as ``keyframes.quaternion_norms`` gives them.

    Returns
    -------
    ndarray of bool, shape (M,)

    """
    return norms < MIN_QUAT_NORM


def falling_pairs(knots: np.ndarray) -> np.ndarray:
    """
    Knot pairs that do not increase.

    Parameters
    ----------
    knots : ndarray, shape (M,)
        Knots of one or more motions stored one after the other.

    Returns
    -------
    ndarray of bool, shape (M - 1,)

    """
    return ~(_gaps(knots) > 0.0)


def _gaps(knots):
    """``np.diff(knots)``; inf where the difference of two finite knots overflows."""
    with np.errstate(over='ignore'):
        return np.diff(knots)


def short_gaps(knots: np.ndarray, first: np.ndarray, last: np.ndarray) -> np.ndarray:
    """
    Gaps between consecutive knots too short for the fits around them.

    A gap must be at least ``MIN_TIME_GAP`` and at least ``MIN_GAP_RATIO`` of the time from
    ``GAP_NEIGHBOURS`` knots before it to as many after it, within its motion.

    Parameters
    ----------
    knots : ndarray, shape (M,)
        Increasing knots of one or more motions stored one after the other.
    first, last : ndarray of int, shape (M,)
        The first and last row of each row's motion.

    Returns
    -------
    ndarray of bool, shape (M - 1,)
        Whether the gap after each knot is too short (meaningless between two motions).

    """
    return ~(_gaps(knots) >= _required_gaps(knots, first, last)[0])


def _required_gaps(knots, first, last):
    """
    Smallest gap allowed after each knot, ``(M - 1,)``, and the knots it is relative to.

    ``first`` and ``last`` ``(M,)`` are the first and last row of each row's motion.
    """
    k = np.arange(len(knots) - 1)
    lo = np.maximum(k - GAP_NEIGHBOURS, first[:-1])
    hi = np.minimum(k + 1 + GAP_NEIGHBOURS, last[:-1])
    return np.maximum(MIN_TIME_GAP, MIN_GAP_RATIO * _span(knots, lo, hi)), lo, hi


def _span(knots, first, last):
    """``knots[last] - knots[first]``; inf where it overflows."""
    with np.errstate(over='ignore'):
        return knots[last] - knots[first]


def long_spans(spans: np.ndarray) -> np.ndarray:
    """
    Motions whose knots span more than ``MAX_TIME_SPAN``.

    Parameters
    ----------
    spans : ndarray, shape (E,)
        ``knots[-1] - knots[0]`` of every motion.

    Returns
    -------
    ndarray of bool, shape (E,)

    """
    return ~(spans <= MAX_TIME_SPAN)


def _times_pass(times, knots):
    """Whether the knots pass their rules: given times finite, increasing, long enough."""
    if times is None:
        return True
    n_knots = len(knots)
    first, last = np.zeros(n_knots, dtype=int), np.full(n_knots, n_knots - 1)
    return bool(np.isfinite(knots[0]) and np.isfinite(knots[-1])
                and not long_spans(_span(knots, 0, -1))
                and not (falling_pairs(knots) | short_gaps(knots, first, last)).any())


def first_violation(positions: np.ndarray, quat_xyzw: np.ndarray,
                    knots: np.ndarray | None) -> str | None:
    """
    Word the first row rule that the keyframes of one motion break.

    The rules in the order ``validate_motion`` reports them: positions not finite, positions
    too large, quaternions not finite, times not finite, not increasing, spanning too long,
    too close, quaternions zero.

    Parameters
    ----------
    positions : ndarray, shape (N + 1, 3)
        Keyframe positions.
    quat_xyzw : ndarray, shape (N + 1, 4)
        Keyframe rotations.
    knots : ndarray, shape (N + 1,)
        Knots: the times, or ``0 .. N``.

    Returns
    -------
    str or None
        The text of the ``MotionInputError``; None if no rule is broken.

    """
    for name, array in (('positions', positions), ('quat_xyzw', quat_xyzw)):
        bad = np.flatnonzero(nonfinite_rows(array))
        if len(bad):
            return f'{name}[{bad[0]}] contains NaN or inf'
        if name == 'positions':
            large = np.flatnonzero(large_rows(positions))
            if len(large):
                return (f'positions must be at most {MAX_POSITION:g} in absolute value '
                        f'(larger ones overflow), got positions[{large[0]}] = '
                        f'{positions[large[0]].tolist()}')
    times = _times_violation(knots)
    if times is not None:
        return times
    # Every value is finite here.
    zero = np.flatnonzero(zero_quaternions(quaternion_norms(quat_xyzw)))
    if len(zero):
        return f'quat_xyzw[{zero[0]}] is a zero quaternion'
    return None


def _times_violation(knots):
    """Word the first rule the knots of one motion break, or None."""
    bad = np.flatnonzero(~np.isfinite(knots))
    if len(bad):
        return f'times contains NaN or inf: times[{bad[0]}] = {knots[bad[0]]}'
    step = np.flatnonzero(falling_pairs(knots))
    if len(step):
        return (f'times must be strictly increasing: times[{step[0]}] = {knots[step[0]]} and '
                f'times[{step[0] + 1}] = {knots[step[0] + 1]}')
    span = _span(knots, 0, -1)
    if long_spans(span):
        return (f'times must span at most {MAX_TIME_SPAN:g} (times[-1] - times[0]), got '
                f'{span:g}')
    n_knots = len(knots)
    first, last = np.zeros(n_knots, dtype=int), np.full(n_knots, n_knots - 1)
    close = np.flatnonzero(short_gaps(knots, first, last))
    if len(close):
        i = close[0]
        _, lo, hi = _required_gaps(knots, first, last)
        return (f'consecutive times must be at least {MIN_TIME_GAP:g} apart, and at least '
                f'{MIN_GAP_RATIO:g} of the time the keyframes around them span; got '
                f'times[{i}] = {float(knots[i])!r} and times[{i + 1}] = '
                f'{float(knots[i + 1])!r}, while times[{lo[i]}] to times[{hi[i]}] span '
                f'{float(knots[hi[i]] - knots[lo[i]]):g}')
    return None


# What a stream drops pose by pose (``pose_faults``): the row rules of a single pose, by
# name, and why a pose breaking each is left out.
POSE_FAULTS = ('', 'not finite', 'position too large', 'zero quaternion')
POSE_FAULT_REASONS = (
    '', 'its pose is not finite (NaN or inf)',
    f'its position exceeds {MAX_POSITION:g} in absolute value (larger ones overflow)',
    f'its quaternion is zero (shorter than {MIN_QUAT_NORM:g})')


def pose_faults(positions: np.ndarray, quat_xyzw: np.ndarray) -> np.ndarray:
    """
    Find the first rule of a single pose each row breaks, as ``validate_motion`` has them.

    Parameters
    ----------
    positions : ndarray, shape (M, 3)
        Positions of the poses.
    quat_xyzw : ndarray, shape (M, 4)
        Their rotations, any length.

    Returns
    -------
    ndarray of int8, shape (M,)
        Index into ``POSE_FAULTS`` and ``POSE_FAULT_REASONS``: 0 where the pose can be a
        keyframe.

    """
    positions = np.ascontiguousarray(positions, dtype=float)
    quat_xyzw = np.ascontiguousarray(quat_xyzw, dtype=float)
    nonfinite = nonfinite_rows(positions) | nonfinite_rows(quat_xyzw)
    norms = np.zeros(len(quat_xyzw))
    norms[~nonfinite] = quaternion_norms(quat_xyzw[~nonfinite])
    faults = np.zeros(len(positions), dtype=np.int8)
    faults[zero_quaternions(norms)] = 3
    faults[large_rows(positions)] = 2
    faults[nonfinite] = 1
    return faults


def ambiguity_warnings(dots: np.ndarray) -> tuple[str, ...]:
    """
    Warn of neighbouring rotations at least ``AMBIGUOUS_ANGLE`` apart.

    Parameters
    ----------
    dots : ndarray, shape (N,)
        Dot products of consecutive hemisphere-aligned unit quaternions of one motion.

    Returns
    -------
    tuple of str

    """
    # Compare the dot products; take arccos of the few found only.
    idx = np.flatnonzero(dots <= AMBIGUOUS_DOT)
    if not len(idx):
        return ()
    angles = 2.0 * np.arccos(np.clip(dots[idx], -1.0, 1.0))
    return tuple(f'keyframes {i} and {i + 1}: rotations {np.degrees(a):.1f} degrees apart, '
                 'the direction of turn is ambiguous' for i, a in zip(idx, angles))


def _real_array(name: str, value: Any, width: int,
                length: int | None = None) -> tuple[np.ndarray, float]:
    """
    ``value`` as a float array ``(length, width)``, and its largest absolute value.

    The peak (0 for an empty array) is finite only if every value is: one pass serves the
    row rules' gate.
    """
    array = _numeric(name, value)
    expected = f'({"N + 1" if length is None else length}, {width})'
    wrong_length = length is not None and array.shape[:1] != (length,)
    if array.ndim != 2 or array.shape[1] != width or wrong_length:
        raise MotionInputError(f'{name} must have shape {expected}, got {array.shape}')
    peak = float(np.abs(array).max()) if array.size else 0.0
    # One memory layout for every caller: each new layout would make numba compile the
    # kernels again.
    return np.ascontiguousarray(array), peak


def _finite_peak(name, value, width, length):
    """``_real_array`` of values that must all be finite, or MotionInputError."""
    array, peak = _real_array(name, value, width, length)
    if not peak < np.inf:
        bad = np.flatnonzero(nonfinite_rows(array))
        raise MotionInputError(f'{name}[{bad[0]}] contains NaN or inf')
    return array, peak


def _numeric(name: str, value: Any) -> np.ndarray:
    """``value`` as a float array, or MotionInputError unless it holds real numbers."""
    try:
        array = np.asarray(value)
    except (TypeError, ValueError) as exc:
        raise MotionInputError(f'{name} must be a numeric array: {exc}') from None
    if array.dtype.kind not in _REAL_KINDS:
        raise MotionInputError(f'{name} must be a numeric array of real numbers (int or '
                               f'float), got dtype {array.dtype}')
    return array.astype(float, copy=False)


def _knots(times, n_knots):
    """Return the knots ``(n_knots,)``: ``times`` (real, of the shape) or ``0 .. N``."""
    if times is None:
        return np.arange(n_knots, dtype=float)
    knots = _numeric('times', times)
    if knots.shape != (n_knots,):
        raise MotionInputError(f'times must have shape ({n_knots},), got {knots.shape}')
    return np.ascontiguousarray(knots)


def _hermite(hermite, n_knots):
    """
    ``hermite`` with every given field a finite float array of its shape, and their peaks.

    The peaks (largest absolute value of each given field, by name) serve
    ``_hermite_bounded``.
    """
    if hermite is None:
        return HermiteData(), {}
    if not isinstance(hermite, HermiteData):
        raise MotionInputError(f'hermite must be a HermiteData, got {type(hermite).__name__}')
    fields, peaks = {}, {}
    for name, width in (('T', 3), ('F', 3), ('U', 4), ('V', 4)):
        value = getattr(hermite, name)
        if value is None:
            fields[name] = None
        else:
            fields[name], peaks[name] = _finite_peak(f'hermite.{name}', value, width, n_knots)
    return HermiteData(**fields), peaks


def _hermite_bounded(hermite, peaks, span, norms):
    """Raise MotionInputError for given derivatives too large over one segment."""
    min_norm = None
    for name, order, relative in (('T', 1, False), ('F', 2, False), ('U', 1, True),
                                  ('V', 2, True)):
        field = getattr(hermite, name)
        if field is None:
            continue
        limit = MAX_QUAT_RATE if relative else MAX_POSITION
        if relative and min_norm is None:
            min_norm = float(np.min(norms))
        # The bound of every row at once: rounding is monotone, so no row's size (below)
        # exceeds it, and a field within it needs no pass over its short rows. Python
        # floats: an overflow gives inf, as numpy's, without a warning to silence.
        bound = peaks[name] * float(span ** order) / (min_norm if relative else 1.0)
        if bound <= limit:
            continue
        # The field's size over the longest possible segment, relative to |q| for rotations.
        size = np.max(np.abs(field), axis=1) * span ** order / (norms if relative else 1.0)
        large = np.flatnonzero(~(size <= limit))
        if len(large):
            term = (f'|hermite.{name}| (times[-1] - times[0])'
                    + ('^2' if order == 2 else '') + (' / |quat_xyzw|' if relative else ''))
            raise MotionInputError(
                f'{term} must be at most {limit:g}, got {size[large[0]]:g} at '
                f'hermite.{name}[{large[0]}] = {field[large[0]].tolist()}')


def scheme_checked(scheme: Any) -> str:
    """Return ``scheme`` if it is one of ``SCHEMES``, or raise MotionInputError."""
    if scheme not in SCHEMES:
        raise MotionInputError(f'scheme must be one of {SCHEMES}, got {scheme!r}')
    return scheme


def estimation_checked(estimation: Any, time_law: Any) -> str:
    """Return ``estimation`` if it is one of ``ESTIMATIONS`` and ``time_law`` is a bool."""
    if not isinstance(estimation, str) or estimation not in ESTIMATIONS:
        raise MotionInputError(f'estimation must be one of {ESTIMATIONS}, got {estimation!r}')
    if not isinstance(time_law, (bool, np.bool_)):
        raise MotionInputError(f'time_law must be True or False, got {time_law!r}')
    return estimation


def scheme_options(scheme: Any, phi: Any, inserted: Any, n_knots: int) -> SchemeOptions:
    """Validate the scheme and its options for a motion of ``n_knots`` keyframes."""
    scheme_checked(scheme)
    if scheme != 'g1':
        for name, value in (('g1_phi', phi), ('g1_inserted', inserted)):
            if value is not None:
                raise MotionInputError(f"{name} applies to scheme='g1' only, got scheme "
                                       f'{scheme!r}')
        return SchemeOptions(scheme=scheme)
    inserted = G1_INSERTED[0] if inserted is None else inserted
    if inserted not in G1_INSERTED:
        raise MotionInputError(f'g1_inserted must be one of {G1_INSERTED}, got {inserted!r}')
    n_int = n_knots - 1
    if inserted == 'keyframes':
        if n_knots % 2 == 0:
            raise MotionInputError("g1_inserted='keyframes' needs an odd number (>= 3) of "
                                   f'keyframes, got {n_knots}')
        n_int //= 2
    phi = _numeric('g1_phi', (1.0, 1.0) if phi is None else phi)
    if phi.shape not in ((2,), (n_int, 2)):
        raise MotionInputError(f'g1_phi must have shape (2,) or ({n_int}, 2), got {phi.shape}')
    bad = np.argwhere(~((phi > 0.0) & (phi <= MAX_G1_PHI)))
    if len(bad):
        at = tuple(bad[0].tolist())
        raise MotionInputError(f'g1_phi must be finite and positive (at most {MAX_G1_PHI:g}), '
                               f'got g1_phi[{", ".join(map(str, at))}] = {phi[at]}')
    return SchemeOptions(scheme=scheme, g1_phi=np.broadcast_to(phi, (n_int, 2)),
                         g1_inserted=inserted)


def samples_per_segment_checked(samples_per_segment: Any, n_segments: int | None = None) -> int:
    """
    Return ``samples_per_segment`` as an int ``>= 1``, or raise MotionInputError.

    Ints and integral floats (``4.0``) are taken. Given ``n_segments``, the
    ``n_segments * k + 1`` poses must fit in one array (``MAX_SAMPLES``).
    """
    k = samples_per_segment
    integral = (isinstance(k, numbers.Integral) and not isinstance(k, bool)
                or isinstance(k, float) and k.is_integer())
    if not integral or k < 1:
        raise MotionInputError(f'samples_per_segment must be an integer >= 1, got {k!r}')
    k = int(k)
    if n_segments is not None and n_segments * k + 1 > MAX_SAMPLES:
        raise MotionInputError(
            f'samples_per_segment must give at most {MAX_SAMPLES} poses, got {k}: '
            f'{n_segments} segments x {k} + 1 poses')
    return k


@contextlib.contextmanager
def samples_allocated(samples_per_segment: int, n_segments: int) -> Iterator[None]:
    """Turn a failed allocation of ``n_segments * k + 1`` poses into MotionInputError."""
    try:
        yield
    except MemoryError:
        poses = n_segments * samples_per_segment + 1
        raise MotionInputError(
            f'samples_per_segment must give poses that fit in memory, got '
            f'{samples_per_segment}: {poses} poses ({poses * 7 * 8 / 2 ** 30:.3g} GiB)') from None


def parameters_checked(u: Any, lo: float, hi: float) -> np.ndarray:
    """``u`` as a float array ``(M,)`` within ``[lo, hi]``, or MotionInputError."""
    u = _numeric('u', u)
    if u.ndim != 1:
        raise MotionInputError(f'u must be a 1-D array, got shape {u.shape}')
    bad = np.flatnonzero(~np.isfinite(u))
    if len(bad):
        raise MotionInputError(f'u contains NaN or inf: u[{bad[0]}] = {u[bad[0]]}')
    if len(u) and (u.min() < lo or u.max() > hi):
        raise MotionInputError(
            f'u must lie in [{lo}, {hi}], the knot range; got values in [{u.min()}, {u.max()}]')
    return np.ascontiguousarray(u)


def segments_checked(segment: Any, t: Any, n_seg: int) -> tuple[np.ndarray, np.ndarray]:
    """Segment indices and local parameters, ``(M,)`` each, or MotionInputError."""
    try:
        segment = np.asarray(segment)
    except (TypeError, ValueError) as exc:
        raise MotionInputError(f'segment must be an array of integers: {exc}') from None
    if segment.dtype.kind not in 'iu' or segment.ndim != 1:
        raise MotionInputError('segment must be a 1-D array of integers, got dtype '
                               f'{segment.dtype} and shape {segment.shape}')
    t = _numeric('t', t)
    if t.shape != segment.shape:
        raise MotionInputError(f't must have the shape of segment, {segment.shape}, got '
                               f'{t.shape}')
    bad = np.flatnonzero(~((segment >= 0) & (segment < n_seg)))
    if len(bad):
        raise MotionInputError(f'segment indices must lie in [0, {n_seg - 1}], got '
                               f'segment[{bad[0]}] = {segment[bad[0]]}')
    bad = np.flatnonzero(~((t >= 0.0) & (t <= 1.0)))
    if len(bad):
        raise MotionInputError(f't must lie in [0, 1], got t[{bad[0]}] = {t[bad[0]]}')
    return segment, t


def body_point_checked(p_hat: Any) -> np.ndarray:
    """``p_hat`` as a finite ``(3,)`` float vector, or MotionInputError."""
    p_hat = _numeric('p_hat', p_hat)
    if p_hat.shape != (3,) or not np.all(np.isfinite(p_hat)):
        raise MotionInputError(f'p_hat must be a finite (3,) vector, got {p_hat!r}')
    return p_hat


def body_points_checked(points: Any) -> np.ndarray:
    """``points`` as a finite ``(P, 3)`` float array, or MotionInputError."""
    points = _numeric('points', points)
    if points.ndim != 2 or points.shape[1] != 3 or not np.all(np.isfinite(points)):
        raise MotionInputError(f'points must be a finite (P, 3) array, got shape {points.shape}')
    return points


def order_checked(order: Any, orders: tuple[int, ...] = (0, 1, 2, 3)) -> int:
    """Return the derivative order as an int if it is one of ``orders``, or MotionInputError."""
    if isinstance(order, bool) or not isinstance(order, numbers.Integral) or \
            order not in orders:
        named = ', '.join(map(str, orders[:-1])) + f' or {orders[-1]}'
        raise MotionInputError(f'order must be {named} (an int), got {order!r}')
    return int(order)
