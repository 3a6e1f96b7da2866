"""
Quaternion conventions: storage order, hemisphere alignment and the kinematic mapping.

Internally the core uses the paper's order ``quat_wxyz`` (scalar first); ROS messages and
scipy use ``quat_xyzw``. Every array is named by its order.
"""

from __future__ import annotations

from typing import Any, Tuple

import numpy as np
from numpy.typing import ArrayLike

from ..kernels import dot4, kernel

_XYZW_TO_WXYZ = [3, 0, 1, 2]
_WXYZ_TO_XYZW = [1, 2, 3, 0]


def xyzw_to_wxyz(quat_xyzw: ArrayLike) -> np.ndarray:
    """Reorder ``(..., 4)`` quaternions from (x, y, z, w) to (w, x, y, z)."""
    return np.asarray(quat_xyzw)[..., _XYZW_TO_WXYZ]


def wxyz_to_xyzw(quat_wxyz: ArrayLike) -> np.ndarray:
    """Reorder ``(..., 4)`` quaternions from (w, x, y, z) to (x, y, z, w)."""
    return np.asarray(quat_wxyz)[..., _WXYZ_TO_XYZW]


def _rotation_tensor() -> np.ndarray:
    """Symmetric ``G (3, 3, 4, 4)`` with ``M(q)[r, c] = q^T G[r, c] q`` (paper Section 2)."""
    g = np.zeros((3, 3, 4, 4))

    def cross(r, c, a, b, value):
        g[r, c, a, b] += value / 2.0
        g[r, c, b, a] += value / 2.0

    for r, signs in enumerate(((1, 1, -1, -1), (1, -1, 1, -1), (1, -1, -1, 1))):
        for a in range(4):
            g[r, r, a, a] = signs[a]
    cross(0, 1, 1, 2, 2.0)
    cross(0, 1, 0, 3, -2.0)
    cross(0, 2, 1, 3, 2.0)
    cross(0, 2, 0, 2, 2.0)
    cross(1, 0, 1, 2, 2.0)
    cross(1, 0, 0, 3, 2.0)
    cross(1, 2, 2, 3, 2.0)
    cross(1, 2, 0, 1, -2.0)
    cross(2, 0, 1, 3, 2.0)
    cross(2, 0, 0, 2, -2.0)
    cross(2, 1, 2, 3, 2.0)
    cross(2, 1, 0, 1, 2.0)
    return g


ROTATION_TENSOR = _rotation_tensor()


def kinematic_bilinear(a_wxyz: np.ndarray, b_wxyz: np.ndarray) -> np.ndarray:
    """
    Symmetric bilinear form of the kinematic mapping, ``M(a, b)`` with ``M(q, q) = M(q)``.

    Parameters
    ----------
    a_wxyz, b_wxyz : ndarray, shape (..., 4)
        Quaternions (not necessarily unit), broadcast against each other.

    Returns
    -------
    ndarray, shape (..., 3, 3)
        ``M(a, b)``; for a unit quaternion ``M(q, q)`` is its rotation matrix.

    """
    return np.einsum('rcab,...a,...b->...rc', ROTATION_TENSOR, a_wxyz, b_wxyz)


def unit_curve_derivatives(q: ArrayLike, dq: ArrayLike, ddq: ArrayLike) -> np.ndarray:
    """
    Differentiate ``q / |q|`` given the derivatives of a quaternion curve ``q``.

    Parameters
    ----------
    q, dq, ddq : ndarray, shape (N, 4)
        A curve and its first and second derivatives, in either storage order.

    Returns
    -------
    ndarray, shape (3, N, 4)
        ``q / |q|`` and its first and second derivatives (by order), in the same storage
        order.

    """
    out = np.empty((3,) + np.shape(q))
    _unit_kernel(np.asarray(q, dtype=float), np.asarray(dq, dtype=float),
                 np.asarray(ddq, dtype=float), out)
    return out


@kernel
def _unit_kernel(q, dq, ddq, out):
    """``unit_curve_derivatives`` into ``out (3, N, 4)``."""
    for i in range(q.shape[0]):
        norm = np.sqrt(dot4(q[i], q[i]))
        # a = |q|' / |q| and b = (|q|^2)'' / (2 |q|^2), from |q|^2 = <q, q>.
        a = dot4(q[i], dq[i]) / norm / norm
        b = (dot4(dq[i], dq[i]) + dot4(q[i], ddq[i])) / norm ** 2
        for k in range(4):
            unit = q[i, k] / norm
            out[0, i, k] = unit
            out[1, i, k] = dq[i, k] / norm - a * unit
            out[2, i, k] = (ddq[i, k] / norm - 2.0 * a * dq[i, k] / norm
                            - (b - 3.0 * a ** 2) * unit)


Components = Tuple[np.ndarray, ...]


def product_components(a: Any, b: Any) -> Components:
    """Hamilton product of quaternions given as 4 components ``(x, y, z, w)``, broadcast."""
    ax, ay, az, aw = a
    bx, by, bz, bw = b
    return (aw * bx + ax * bw + ay * bz - az * by,
            aw * by - ax * bz + ay * bw + az * bx,
            aw * bz + ax * by - ay * bx + az * bw,
            aw * bw - ax * bx - ay * by - az * bz)


def rotate_components(quat: Any, vector: Any) -> Components:
    """Rotate ``vector (x, y, z)`` by the unit quaternion ``quat (x, y, z, w)``, components."""
    x, y, z, w = quat
    vx, vy, vz = vector
    # v + w t + u x t with t = 2 u x v, u the vector part.
    tx, ty, tz = 2.0 * (y * vz - z * vy), 2.0 * (z * vx - x * vz), 2.0 * (x * vy - y * vx)
    return (vx + w * tx + y * tz - z * ty, vy + w * ty + z * tx - x * tz,
            vz + w * tz + x * ty - y * tx)


def quat_product(a_xyzw: ArrayLike, b_xyzw: ArrayLike) -> np.ndarray:
    """
    Return the Hamilton products ``a b``: the rotation ``b``, then ``a`` in the outer frame.

    Parameters
    ----------
    a_xyzw, b_xyzw : array_like, shape (..., 4)
        Quaternions, broadcast against each other.

    Returns
    -------
    ndarray, shape (..., 4)

    """
    return np.stack(product_components(np.moveaxis(np.asarray(a_xyzw, dtype=float), -1, 0),
                                       np.moveaxis(np.asarray(b_xyzw, dtype=float), -1, 0)),
                    axis=-1)


def inverse_rotated(quat_xyzw: np.ndarray, vectors: np.ndarray) -> np.ndarray:
    """
    Return ``R^T x`` for every row: world-frame vectors expressed in the rotated frame.

    Parameters
    ----------
    quat_xyzw : ndarray, shape (n, 4)
        Unit quaternions of the rotations ``R``.
    vectors : ndarray, shape (n, 3)
        The vectors ``x``.

    Returns
    -------
    ndarray, shape (n, 3)

    """
    x, y, z, w = components(quat_xyzw)
    return np.stack(rotate_components((-x, -y, -z, w), components(vectors)), axis=1)


def components(array: np.ndarray) -> Components:
    """Rows ``(n, k)`` as k contiguous arrays ``(n,)``: elementwise arithmetic runs fastest."""
    return tuple(np.ascontiguousarray(array.T))
