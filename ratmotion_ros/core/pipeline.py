"""
The stages every motion goes through: derivatives estimated, the scheme built, pauses named.

:func:`fit` is the one chain of stages after validation, for every entry point:
``interpolate_motion`` on one motion, ``interpolate_motions`` and ``sample_motions`` on many
stored one after the other (``batch``), and ``fit_pieces`` on long ones built a piece at a
time (``pieces``), which runs its stages on parts of the knots.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Sequence

import numpy as np

from .estimation.choice import estimated_data
from .estimation.pauses import paused_keyframes, with_pause_reasons
from .hermite_data import GivenDerivatives
from .keyframes import Keyframes
from .schemes.build import SchemeBuild
from .schemes.stage import build_scheme, SchemeOptions


@dataclass(frozen=True)
class Fit:
    """
    A scheme build and the estimation behind its data.

    Attributes
    ----------
    build : SchemeBuild
        Degenerate segments next to a pause reported as ``'pause'``.
    estimation : ndarray of str, shape (N + 1,)
        Per keyframe: ``'given'`` (all four derivatives given), else the estimation of the
        derivatives not given, ``'quartic'`` or ``'spline'``.

    """

    build: SchemeBuild
    estimation: np.ndarray


def fit(keyframes: Keyframes, given: GivenDerivatives, estimation: str,
        options: SchemeOptions) -> Fit:
    """
    Estimate the derivatives not given, build the scheme on the data, name the pauses.

    Parameters
    ----------
    keyframes : Keyframes
        Validated keyframes of one or more motions stored one after the other.
    given : GivenDerivatives
        Derivatives the caller supplied.
    estimation : str
        One of ``ESTIMATIONS``; ``'auto'`` decides for each motion.
    options : SchemeOptions
        The scheme to build.

    Returns
    -------
    Fit

    """
    data = estimated_data(keyframes, given, estimation)
    if data.g2_build is not None and options.scheme == 'g2':
        build = data.g2_build
    else:
        build = build_scheme(data.knot_data, options)
    return Fit(build=with_pause_reasons(build, paused_keyframes(keyframes)),
               estimation=data.estimation)


def joined_keyframes(motions: Sequence[Keyframes]) -> Keyframes:
    """
    Store the keyframes of independent motions one after the other, as one sequence.

    Parameters
    ----------
    motions : sequence of Keyframes
        One motion each, at least one.

    Returns
    -------
    Keyframes
        ``starts`` marks each motion; the segments joining two motions are inactive
        (``Keyframes.active``) and no pauses. A single motion is returned as it is.

    """
    if len(motions) == 1:
        return motions[0]
    sizes = [len(m.knots) for m in motions]
    starts = np.concatenate([[0], np.cumsum(sizes)[:-1]]).astype(np.int64)
    return Keyframes(knots=np.concatenate([m.knots for m in motions]),
                     positions=np.concatenate([m.positions for m in motions]),
                     q=np.concatenate([m.q for m in motions]),
                     signs=np.concatenate([m.signs for m in motions]),
                     norms=np.concatenate([m.norms for m in motions]),
                     starts=starts, warnings=(),
                     pause=np.concatenate([np.append(m.pause, False) for m in motions])[:-1])
