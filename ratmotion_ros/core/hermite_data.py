"""User-supplied Hermite data: derivatives at the keyframes with respect to the knot parameter."""

from __future__ import annotations

from dataclasses import dataclass
from typing import cast

import numpy as np
from numpy.typing import ArrayLike

from .keyframes import Keyframes
from .maths.quaternion import unit_curve_derivatives, xyzw_to_wxyz


@dataclass(frozen=True)
class HermiteData:
    """
    First and second derivatives at every keyframe, in one parameter (doc/theory.md, 2).

    Any field may be None: missing derivatives are estimated from the keyframes.

    Attributes
    ----------
    T, F : array_like, shape (N + 1, 3), optional
        ``dc/du`` and ``d^2c/du^2`` of the position.
    U, V : array_like, shape (N + 1, 4), optional
        ``dq/du`` and ``d^2q/du^2`` of the quaternion, ``quat_xyzw`` order.

    """

    T: ArrayLike | None = None
    F: ArrayLike | None = None
    U: ArrayLike | None = None
    V: ArrayLike | None = None


@dataclass(frozen=True)
class GivenDerivatives:
    """
    The given derivatives in the core's form; None where the estimation stage supplies them.

    Attributes
    ----------
    dc, ddc : ndarray, shape (N + 1, 3) or None
        ``dc/du``, ``d^2c/du^2`` (``T``, ``F``).
    dq, ddq : ndarray, shape (N + 1, 4) or None
        ``dq/du``, ``d^2q/du^2`` of the unit, hemisphere-aligned curve (``quat_wxyz``;
        ``U``, ``V``).

    """

    dc: np.ndarray | None = None
    ddc: np.ndarray | None = None
    dq: np.ndarray | None = None
    ddq: np.ndarray | None = None


def given_derivatives(hermite: HermiteData, keyframes: Keyframes) -> GivenDerivatives:
    """
    Convert validated ``HermiteData`` to the derivatives of the aligned unit curve.

    Given derivatives may belong to any representative curve through the keyframes; those of
    the unit curve ``q / |q|`` are the ones the C2 scheme (no scaling freedom) needs, and G2 is
    indifferent. Signs follow the hemisphere flips of ``keyframes.q``.

    Parameters
    ----------
    hermite : HermiteData
        Fields None or float arrays of the validated shapes.
    keyframes : Keyframes
        The validated keyframes of this motion.

    Returns
    -------
    GivenDerivatives

    """
    dq = ddq = None
    # The curve scaled by sign / |q| at each keyframe has the same unit curve: it passes
    # through the aligned unit quaternions, and no square of a large |q| can overflow.
    scale = keyframes.signs[:, None] / keyframes.norms[:, None]
    if hermite.U is not None:
        # C order: the reordered view's layout would be copied again by the kernel.
        first = np.multiply(xyzw_to_wxyz(hermite.U), scale, order='C')
        # Without V only the first derivative can be converted; V alone is just rescaled.
        second = (np.zeros_like(first) if hermite.V is None
                  else np.multiply(xyzw_to_wxyz(hermite.V), scale, order='C'))
        _, dq, ddq = unit_curve_derivatives(keyframes.q, first, second)
        ddq = None if hermite.V is None else ddq
    elif hermite.V is not None:
        ddq = xyzw_to_wxyz(hermite.V) * scale
    # Validated: the position fields are None or float arrays.
    dc, ddc = (cast('np.ndarray | None', x) for x in (hermite.T, hermite.F))
    return GivenDerivatives(dc=dc, ddc=ddc, dq=dq, ddq=ddq)
