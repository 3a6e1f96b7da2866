"""
The estimation stage: derivatives not given, from the keyframes.

``'quartic'``: local quartic fits through five keyframes (the paper's method, Section 8;
``quartic``). ``'spline'``: the not-a-knot C2 cubic spline through the positions and the C2
angular-rate rotation spline through the rotations (``spline``). Both: doc/theory.md, section
7. ``'auto'`` chooses between the two per motion from a G2 solve (``choice``). Knots bounding a
pause get zero derivatives, and the splines end there with zero slope or rate (``pauses``).
"""

from __future__ import annotations

from typing import Any

import numpy as np

from .pauses import moving_runs, without_overshoot
from .quartic import local_polynomial_derivatives
from .spline import rotation_spline_derivatives, spline_derivatives
from ..hermite_data import GivenDerivatives
from ..keyframes import Keyframes
from ..knot_data import KnotData

_NOTHING_GIVEN = GivenDerivatives()


def estimate_knot_data(keyframes: Keyframes, given: GivenDerivatives = _NOTHING_GIVEN,
                       estimation: str = 'quartic') -> KnotData:
    """
    Complete the Hermite data of validated keyframes.

    Knots bounding a pause (``keyframes.pause``) are at rest: their estimated derivatives
    are zero, and the other knots' are estimated on the moving runs between the pauses as
    on separate motions (``pauses``).

    Parameters
    ----------
    keyframes : Keyframes
        One or more motions stored one after the other; no fit reaches across two.
    given : GivenDerivatives
        Derivatives the caller supplied; the others are estimated.
    estimation : str
        ``'quartic'`` or ``'spline'``.

    Returns
    -------
    KnotData

    """
    estimated: tuple[Any, ...]
    positions = given.dc is None or given.ddc is None
    rotations = given.dq is None or given.ddq is None
    if not keyframes.pause.any():
        estimated = _estimated(keyframes.knots, keyframes.positions, keyframes.q,
                               keyframes.starts, None, estimation, positions, rotations)
    else:
        runs = moving_runs(keyframes)
        index = runs.index
        in_runs = _estimated(keyframes.knots[index], keyframes.positions[index],
                             keyframes.q[index], runs.starts, runs.clamped, estimation,
                             positions, rotations)
        estimated = tuple(None if x is None else _at_rest_elsewhere(x, index, runs.rest)
                          for x in in_runs)
        for values, first, second in ((keyframes.positions, *estimated[:2]),
                                      (keyframes.q, *estimated[2:])):
            if first is not None:
                without_overshoot(keyframes.knots, values, first, second, runs.rest,
                                  keyframes.active)
    # Where a field is not given it is estimated: every field is an array.
    supplied = given.dc, given.ddc, given.dq, given.ddq
    dc, ddc, dq, ddq = (e if g is None else g for e, g in zip(estimated, supplied))
    return KnotData(knots=keyframes.knots, c=keyframes.positions, dc=dc, ddc=ddc,
                    q=keyframes.q, dq=dq, ddq=ddq, active=keyframes.active)


def _estimated(knots: np.ndarray, positions: np.ndarray, q: np.ndarray, starts: np.ndarray,
               clamped: np.ndarray | None, estimation: str, with_positions: bool,
               with_rotations: bool) -> tuple[np.ndarray | None, ...]:
    """
    Estimated ``(dc, ddc, dq, ddq)`` of keyframes stored as ``starts`` says; None where not asked.

    There may be no sequence at all (motions that pause throughout). The spline ends marked
    in ``clamped`` ``(B, 2)`` (or None) are at rest: zero slope or rate.
    """
    dc = ddc = dq = ddq = None
    if not len(knots):
        return (np.zeros((0, 3)),) * 2 + (np.zeros((0, 4)),) * 2
    if estimation == 'spline':
        # Rotations first: the rate spline's scratch is the largest of the fits, and it is
        # gone before the positions' derivatives are made.
        if with_rotations:
            dq, ddq = rotation_spline_derivatives(knots, q, starts, clamped=clamped)
        if with_positions:
            dc, ddc = spline_derivatives(knots, positions, starts, clamped)
    else:
        # One fit each, as the splines: contiguous derivatives, which the kernels that read
        # them take as they are (columns of one fit would be copied at every call).
        if with_positions:
            dc, ddc = local_polynomial_derivatives(knots, positions, starts)
        if with_rotations:
            dq, ddq = local_polynomial_derivatives(knots, q, starts)
    return dc, ddc, dq, ddq


def _at_rest_elsewhere(values: np.ndarray, index: np.ndarray, rest: np.ndarray) -> np.ndarray:
    """``values (K, d)`` of the knots ``index``, zero at the knots ``rest (M,)`` and the others."""
    out = np.zeros((len(rest), values.shape[1]))
    out[index] = values
    out[rest] = 0.0
    return out
