"""``interpolate_motion``: the public entry point for one motion, and its validation."""

from dataclasses import dataclass

import numpy as np

from .c2_quintic import build_c2
from .errors import MotionInputError
from .estimation import local_polynomial_derivatives
from .g1_quartic import build_g1, INSERTED
from .g2_scheme import build_g2
from .hermite_data import HermiteData
from .keyframes import aligned_keyframes, IDENTICAL_DOT
from .knot_data import KnotData
from .perturbation import Perturbations
from .quaternion import unit_curve_derivatives, xyzw_to_wxyz
from .spline_motion import SplineMotion

SCHEMES = ('g2', 'g1', 'c2')
# Quaternions shorter than this are taken for zero: no rotation can be read from them.
MIN_QUAT_NORM = 1e-12
# Neighbouring rotations at least this far apart (rad) are reported: near 180 degrees the
# shorter way round is decided by noise, for any interpolator.
AMBIGUOUS_ANGLE = np.deg2rad(175.0)
# The angle is 2 arccos(dot): the dot products at most this are the ambiguous ones.
AMBIGUOUS_DOT = np.cos(AMBIGUOUS_ANGLE / 2.0)


def interpolate_motion(positions, quat_xyzw, *, times=None, scheme='g2', hermite=None,
                       g1_phi=None, g1_inserted=None):
    """
    Rational spline motion through keyframe poses.

    Parameters
    ----------
    positions : array_like, shape (N + 1, 3)
        Keyframe positions of the body origin, ``N >= 1``.
    quat_xyzw : array_like, shape (N + 1, 4)
        Keyframe rotations; normalised here, and ``q`` and ``-q`` give the same motion.
    times : array_like, shape (N + 1,), optional
        Strictly increasing knots (e.g. stamps in seconds); default ``0, 1, ..., N``.
    scheme : str
        ``'g2'`` (degree-6 G2 motion, the default), ``'g1'`` (degree-4 G1 motion, two
        pieces per interval: see ``g1_quartic``) or ``'c2'`` (degree-10 C2 motion).
    hermite : HermiteData, optional
        Derivatives at the keyframes with respect to the knot parameter; missing fields
        are estimated by local quartic fits.
    g1_phi : array_like, shape (2,) or (M, 2), optional
        ``'g1'`` only: shape parameters ``phi_0', phi_1' > 0`` of every interval or of each
        of the M intervals; default 1.
    g1_inserted : str, optional
        ``'g1'`` only: ``'auto'`` (default; every keyframe ends an interval and the inserted
        points are chosen by Remark 4) or ``'keyframes'`` (keyframes ``2i + 1`` are the
        inserted points, the paper's choice; needs an odd number of keyframes).

    Returns
    -------
    SplineMotion

    Raises
    ------
    MotionInputError
        For wrong shapes, NaN or inf, zero quaternions, non-increasing times, fewer than two
        keyframes, identical consecutive keyframes, an unknown scheme or G1 options that do
        not fit.

    """
    prepared = prepare_motion(positions, quat_xyzw, times, scheme, hermite, g1_phi, g1_inserted)
    return build_motion(complete_knot_data(prepared), prepared)


def sample_count(n_keyframes, samples_per_segment, scheme='g2'):
    """
    Count the poses ``interpolate_motion(...).sample(samples_per_segment)`` returns.

    Lets a caller bound the output before computing it: the G1 scheme (default options)
    has two pieces per keyframe interval.

    Parameters
    ----------
    n_keyframes : int
        Keyframes of the motion, ``>= 2``.
    samples_per_segment : int
        As for ``SplineMotion.sample``.
    scheme : str
        One of ``SCHEMES``.

    Returns
    -------
    int

    """
    pieces = 2 if scheme == 'g1' else 1
    return pieces * (n_keyframes - 1) * samples_per_segment + 1


@dataclass(frozen=True)
class PreparedMotion:
    """Validated, normalised, hemisphere-aligned keyframes and the given derivatives."""

    knots: np.ndarray
    positions: np.ndarray
    q: np.ndarray
    t: np.ndarray
    f: np.ndarray
    u: np.ndarray
    v: np.ndarray
    warnings: list
    scheme: str
    g1_phi: np.ndarray
    g1_inserted: str


def prepare_motion(positions, quat_xyzw, times, scheme, hermite=None, g1_phi=None,
                   g1_inserted=None):
    """Validate one motion's input (every ``MotionInputError`` of the public API)."""
    positions = _finite_array('positions', positions, 3)
    n_knots = len(positions)
    if n_knots < 2:
        raise MotionInputError(f'positions must hold at least 2 keyframes, got {n_knots}')
    quat_xyzw = _finite_array('quat_xyzw', quat_xyzw, 4, n_knots)
    if scheme not in SCHEMES:
        raise MotionInputError(f'scheme must be one of {SCHEMES}, got {scheme!r}')
    g1_phi, g1_inserted = _g1_options(scheme, g1_phi, g1_inserted, n_knots)
    knots = _knots(times, n_knots)
    if hermite is None:
        hermite = HermiteData()
    if not isinstance(hermite, HermiteData):
        raise MotionInputError(f'hermite must be a HermiteData, got {type(hermite).__name__}')
    given = {name: None if getattr(hermite, name) is None else
             _finite_array(f'hermite.{name}', getattr(hermite, name), width, n_knots)
             for name, width in (('T', 3), ('F', 3), ('U', 4), ('V', 4))}

    aligned = aligned_keyframes(positions, quat_xyzw, knots, np.zeros(1, dtype=np.int64),
                                MIN_QUAT_NORM, AMBIGUOUS_DOT)
    norms, q, signs, dots = aligned.norms, aligned.q, aligned.signs, aligned.dots
    zero = np.flatnonzero(norms < MIN_QUAT_NORM)
    if len(zero):
        raise MotionInputError(f'quat_xyzw[{zero[0]}] is a zero quaternion')
    same = np.flatnonzero(np.all(positions[:-1] == positions[1:], axis=1)
                          & (dots > IDENTICAL_DOT))
    if len(same):
        raise MotionInputError(
            f'keyframes {same[0]} and {same[0] + 1} of positions/quat_xyzw are identical; '
            'remove the duplicate')
    warnings = ambiguity_warnings(dots)

    # Given derivatives may belong to any representative curve through the keyframes;
    # those of the unit curve q / |q| are the ones the C2 scheme (no scaling freedom) needs,
    # and G2 is indifferent. Signs follow the hemisphere flips of Q.
    u = v = None
    if given['U'] is not None:
        raw = xyzw_to_wxyz(quat_xyzw)
        du = xyzw_to_wxyz(given['U'])
        # Without V only the first derivative can be converted; V alone is just rescaled.
        dv = np.zeros_like(du) if given['V'] is None else xyzw_to_wxyz(given['V'])
        _, u, v = unit_curve_derivatives(raw, du, dv)
        u = u * signs[:, None]
        v = None if given['V'] is None else v * signs[:, None]
    elif given['V'] is not None:
        v = xyzw_to_wxyz(given['V']) * (signs / norms)[:, None]
    return PreparedMotion(knots=knots, positions=positions, q=q, t=given['T'], f=given['F'],
                          u=u, v=v, warnings=warnings, scheme=scheme, g1_phi=g1_phi,
                          g1_inserted=g1_inserted)


def complete_knot_data(prep, starts=None):
    """Estimate the derivatives that were not given; return the ``KnotData``."""
    t, f, u, v = prep.t, prep.f, prep.u, prep.v
    if t is None or f is None or u is None or v is None:
        # One fit for positions and quaternions: the weights depend on the knots only.
        first, second = local_polynomial_derivatives(
            prep.knots, np.concatenate([prep.positions, prep.q], axis=1), starts)
        t = first[:, :3] if t is None else t
        f = second[:, :3] if f is None else f
        u = first[:, 3:] if u is None else u
        v = second[:, 3:] if v is None else v
    t, f, u, v = (np.ascontiguousarray(x) for x in (t, f, u, v))
    return KnotData(knots=prep.knots, c=prep.positions, t=t, f=f, q=prep.q, u=u, v=v)


def build_motion(knot_data, prep):
    """Solve the prepared motion with its scheme."""
    warnings = list(prep.warnings)
    if prep.scheme == 'g2':
        groups, table, knot_data, perturbations = build_g2(knot_data)
    elif prep.scheme == 'c2':
        groups, table = build_c2(knot_data)
        perturbations = no_perturbations()
    else:
        groups, table, knot_data, missed = build_g1(knot_data, prep.g1_phi, prep.g1_inserted)
        warnings += missed
        perturbations = no_perturbations()
    return SplineMotion(knot_data, groups, table, perturbations, warnings)


def no_perturbations():
    """Return the record of a motion whose curvature data were not changed."""
    return Perturbations(knots=np.zeros(0, dtype=int), rules=np.zeros(0, str),
                         v_old_wxyz=np.zeros((0, 4)), v_new_wxyz=np.zeros((0, 4)))


def _finite_array(name, value, width, length=None):
    """``value`` as a finite float array ``(length, width)``, or MotionInputError."""
    try:
        array = np.asarray(value, dtype=float)
    except (TypeError, ValueError) as exc:
        raise MotionInputError(f'{name} must be a numeric array: {exc}') from None
    expected = f'({"N + 1" if length is None else length}, {width})'
    wrong_length = length is not None and array.shape[:1] != (length,)
    if array.ndim != 2 or array.shape[1] != width or wrong_length:
        raise MotionInputError(f'{name} must have shape {expected}, got {array.shape}')
    if not np.isfinite(array).all():
        bad = np.flatnonzero(~np.all(np.isfinite(array), axis=1))
        raise MotionInputError(f'{name}[{bad[0]}] contains NaN or inf')
    # One memory layout (C order, writeable) for every caller: each new layout, or a read-only
    # array, would make numba compile the kernels again.
    return np.require(array, requirements='CW')


def _g1_options(scheme, phi, inserted, n_knots):
    """Validate the G1 options: ``(phi (M, 2), inserted)`` for ``'g1'``, else ``(None, None)``."""
    if scheme != 'g1':
        for name, value in (('g1_phi', phi), ('g1_inserted', inserted)):
            if value is not None:
                raise MotionInputError(f"{name} applies to scheme='g1' only, got scheme "
                                       f'{scheme!r}')
        return None, None
    inserted = INSERTED[0] if inserted is None else inserted
    if inserted not in INSERTED:
        raise MotionInputError(f'g1_inserted must be one of {INSERTED}, got {inserted!r}')
    n_int = n_knots - 1
    if inserted == 'keyframes':
        if n_knots % 2 == 0:
            raise MotionInputError("g1_inserted='keyframes' needs an odd number (>= 3) of "
                                   f'keyframes, got {n_knots}')
        n_int //= 2
    try:
        phi = np.asarray((1.0, 1.0) if phi is None else phi, dtype=float)
    except (TypeError, ValueError) as exc:
        raise MotionInputError(f'g1_phi must be a numeric array: {exc}') from None
    if phi.shape not in ((2,), (n_int, 2)):
        raise MotionInputError(f'g1_phi must have shape (2,) or ({n_int}, 2), got {phi.shape}')
    if not np.all(np.isfinite(phi) & (phi > 0.0)):
        raise MotionInputError('g1_phi must be finite and positive')
    return np.broadcast_to(phi, (n_int, 2)), inserted


def _knots(times, n_knots):
    """Return the validated knots ``(n_knots,)``: ``times`` or ``0 .. N``."""
    if times is None:
        return np.arange(n_knots, dtype=float)
    try:
        knots = np.asarray(times, dtype=float)
    except (TypeError, ValueError) as exc:
        raise MotionInputError(f'times must be a numeric array: {exc}') from None
    if knots.shape != (n_knots,):
        raise MotionInputError(f'times must have shape ({n_knots},), got {knots.shape}')
    if not np.all(np.isfinite(knots)):
        raise MotionInputError('times contains NaN or inf')
    step = np.flatnonzero(np.diff(knots) <= 0.0)
    if len(step):
        raise MotionInputError(
            f'times must be strictly increasing: times[{step[0]}] = {knots[step[0]]} and '
            f'times[{step[0] + 1}] = {knots[step[0] + 1]}')
    return np.require(knots, requirements='CW')


def ambiguity_warnings(dots):
    """
    Warn of neighbouring rotations at least AMBIGUOUS_ANGLE apart.

    Parameters
    ----------
    dots : ndarray, shape (N,)
        Dot products of consecutive hemisphere-aligned unit quaternions of one motion.

    Returns
    -------
    list of str

    """
    # Compare the dot products; take arccos of the few found only.
    idx = np.flatnonzero(dots <= AMBIGUOUS_DOT)
    angles = 2.0 * np.arccos(np.clip(dots[idx], -1.0, 1.0))
    return [f'keyframes {i} and {i + 1}: rotations {np.degrees(a):.1f} degrees apart, '
            'the direction of turn is ambiguous' for i, a in zip(idx, angles)]
