"""``interpolate_motion``: the pipeline for one motion, and ``sample_count``."""

from __future__ import annotations

from numpy.typing import ArrayLike

from .constants import G1_INSERTED
from .hermite_data import HermiteData
from .motion.report import MotionReport
from .motion.spline_motion import SplineMotion
from .pipeline import fit
from .schemes.g1_quartic import pieces_per_interval
from .validation import estimation_checked, validate_motion


def interpolate_motion(positions: ArrayLike, quat_xyzw: ArrayLike, *,
                       times: ArrayLike | None = None, scheme: str = 'g2',
                       hermite: HermiteData | None = None, g1_phi: ArrayLike | None = None,
                       g1_inserted: str | None = None, estimation: str = 'auto',
                       time_law: bool = True) -> SplineMotion:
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
        are estimated (``estimation``).
    g1_phi : array_like, shape (2,) or (M, 2), optional
        ``'g1'`` only: shape parameters ``phi_0', phi_1' > 0`` of every interval or of each
        of the M intervals; default 1.
    g1_inserted : str, optional
        ``'g1'`` only: ``'auto'`` (default; every keyframe ends an interval and the inserted
        points are chosen by Remark 4) or ``'keyframes'`` (keyframes ``2i + 1`` are the
        inserted points, the paper's choice; needs an odd number of keyframes).
    estimation : str
        How the derivatives not given are estimated: ``'quartic'`` (local quartic fits
        through five keyframes, the paper's method: best on exact smooth keyframes),
        ``'spline'`` (the C2 cubic spline through the positions and scipy's C2
        angular-rate rotation spline: best on noisy recordings) or ``'auto'`` (the default:
        quartic data where the G2 solve finds them consistent, spline data for the whole
        motion otherwise; ``estimation.choice``). ``report.estimation`` says which per
        keyframe.
    time_law : bool
        True (default): G2 segments are traversed through their time law, which makes the
        motion C2 in the knot parameter (``evaluate``, ``sample``, ``point``,
        ``velocity``, ``acceleration``). False: the raw parameterization of the paper's
        construction. The geometry and ``point_bezier`` are the same.

    Returns
    -------
    SplineMotion

    Raises
    ------
    MotionInputError
        For wrong shapes, NaN or inf, zero quaternions, non-increasing times, fewer than two
        keyframes, an unknown scheme or estimation, G1 options that do not fit, or a
        ``time_law`` that is not a bool.

    """
    valid = validate_motion(positions, quat_xyzw, times, scheme, hermite, g1_phi, g1_inserted)
    estimation = estimation_checked(estimation, time_law)
    done = fit(valid.keyframes, valid.given, estimation, valid.options)
    return SplineMotion(done.build, MotionReport.of(done.build, done.estimation,
                                                    valid.keyframes.warnings), time_law)


def sample_count(n_keyframes: int, samples_per_segment: int, scheme: str = 'g2') -> int:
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
    pieces = pieces_per_interval(G1_INSERTED[0]) if scheme == 'g1' else 1
    return pieces * (n_keyframes - 1) * samples_per_segment + 1
