"""Hermite data at the knots, in one parameter, and its segment-local form (SPEC section 2)."""

from dataclasses import dataclass, replace

import numpy as np


@dataclass(frozen=True)
class KnotData:
    """
    Positions, unit quaternions and their derivatives with respect to the knot parameter.

    Attributes
    ----------
    knots : ndarray, shape (N + 1,)
        Strictly increasing knot parameters ``u_i``.
    c, t, f : ndarray, shape (N + 1, 3)
        Positions and their first and second derivatives.
    q, u, v : ndarray, shape (N + 1, 4)
        Hemisphere-aligned unit quaternions (``quat_wxyz``) and their derivatives.

    """

    knots: np.ndarray
    c: np.ndarray
    t: np.ndarray
    f: np.ndarray
    q: np.ndarray
    u: np.ndarray
    v: np.ndarray

    @property
    def h(self):
        """Segment lengths ``(N,)``."""
        return np.diff(self.knots)

    def with_curvature(self, v):
        """Copy with the quaternion second derivatives replaced."""
        return replace(self, v=v)

    def local(self):
        """
        Segment-local data, ``t in [0, 1]``: ``h U``, ``h^2 V``, ``h T``, ``h^2 F``.

        Returns
        -------
        LocalData

        """
        h = self.h[:, None]
        return LocalData(q0=self.q[:-1], q1=self.q[1:],
                         u0=h * self.u[:-1], u1=h * self.u[1:],
                         v0=h ** 2 * self.v[:-1], v1=h ** 2 * self.v[1:],
                         c=np.stack([self.c[:-1], self.c[1:]], axis=1),
                         t=h[:, None] * np.stack([self.t[:-1], self.t[1:]], axis=1),
                         f=h[:, None] ** 2 * np.stack([self.f[:-1], self.f[1:]], axis=1))


@dataclass(frozen=True)
class LocalData:
    """
    Hermite data of every segment in its local parameter ``t in [0, 1]``.

    Attributes
    ----------
    q0, q1, u0, u1, v0, v1 : ndarray, shape (S, 4)
        Quaternion data at the start (``0``) and end (``1``) of each segment.
    c, t, f : ndarray, shape (S, 2, 3)
        Position data at both ends.

    """

    q0: np.ndarray
    q1: np.ndarray
    u0: np.ndarray
    u1: np.ndarray
    v0: np.ndarray
    v1: np.ndarray
    c: np.ndarray
    t: np.ndarray
    f: np.ndarray

    def quaternion_dots(self):
        """``<Q, U>``, ``<U, U>``, ``<Q, V>`` at both ends, each ``(S, 2)``."""
        def dots(a0, a1, b0, b1):
            return np.stack([np.einsum('sd,sd->s', a0, b0), np.einsum('sd,sd->s', a1, b1)], 1)

        return (dots(self.q0, self.q1, self.u0, self.u1), dots(self.u0, self.u1, self.u0, self.u1),
                dots(self.q0, self.q1, self.v0, self.v1))

    def quaternion_ends(self, index):
        """``(K, 3, 4)`` stacks ``[q, q', q'']`` at the start and end of segments ``index``."""
        return (np.stack([self.q0[index], self.u0[index], self.v0[index]], axis=1),
                np.stack([self.q1[index], self.u1[index], self.v1[index]], axis=1))
