"""User-supplied Hermite data: derivatives at the keyframes with respect to the knot parameter."""

from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True)
class HermiteData:
    """
    First and second derivatives at every keyframe, in one parameter (SPEC section 2).

    Any field may be None: missing derivatives are estimated from the keyframes.

    Attributes
    ----------
    T, F : array_like, shape (N + 1, 3), optional
        ``dc/du`` and ``d^2c/du^2`` of the position.
    U, V : array_like, shape (N + 1, 4), optional
        ``dq/du`` and ``d^2q/du^2`` of the quaternion, ``quat_xyzw`` order.

    """

    T: np.ndarray = None
    F: np.ndarray = None
    U: np.ndarray = None
    V: np.ndarray = None
