"""Hermite data at the knots in one parameter, and its segment-local form (doc/theory.md, 2)."""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass
import functools

import numpy as np

from .kernels import inline, kernel


@dataclass(frozen=True)
class KnotData:
    """
    Positions, unit quaternions and their derivatives with respect to the knot parameter.

    Attributes
    ----------
    knots : ndarray, shape (N + 1,)
        Strictly increasing knot parameters ``u_i``.
    c, dc, ddc : ndarray, shape (N + 1, 3)
        Positions and their first and second derivatives (the paper's ``C, T, F``).
    q, dq, ddq : ndarray, shape (N + 1, 4)
        Hemisphere-aligned unit quaternions (``quat_wxyz``) and their first and second
        derivatives (the paper's ``Q, U, V``).
    active : ndarray of bool, shape (N,)
        Segments of the motion. An inactive segment joins two independent motions stored
        one after the other (its knots need not increase): no scheme lets it constrain the
        data of its knots, and nothing reads its curve.

    """

    knots: np.ndarray
    c: np.ndarray
    dc: np.ndarray
    ddc: np.ndarray
    q: np.ndarray
    dq: np.ndarray
    ddq: np.ndarray
    active: np.ndarray

    @functools.cached_property
    def h(self) -> np.ndarray:
        """Segment lengths ``(N,)``; 1 for inactive segments, so that their data stay finite."""
        # Cached: a G2 build reads them a dozen times.
        return np.where(self.active, np.diff(self.knots), 1.0)

    def with_curvature(self, ddq: np.ndarray) -> KnotData:
        """Copy with the quaternion second derivatives replaced."""
        return dataclasses.replace(self, ddq=ddq)

    def part(self, lo: int, hi: int) -> KnotData:
        """Return the data of knots ``lo .. hi - 1``."""
        return KnotData(knots=self.knots[lo:hi], c=self.c[lo:hi], dc=self.dc[lo:hi],
                        ddc=self.ddc[lo:hi], q=self.q[lo:hi], dq=self.dq[lo:hi],
                        ddq=self.ddq[lo:hi], active=self.active[lo:hi - 1])

    def local(self) -> LocalData:
        """
        Segment-local data, ``t in [0, 1]``: ``h U``, ``h^2 V``, ``h T``, ``h^2 F``.

        Returns
        -------
        LocalData

        """
        n_seg = len(self.knots) - 1
        quaternions = np.empty((4, n_seg, 4))
        positions = np.empty((3, n_seg, 2, 3))
        _local_kernel(self.h, self.c, self.dc, self.ddc, self.dq, self.ddq, quaternions,
                      positions)
        dq0, dq1, ddq0, ddq1 = quaternions
        c, dc, ddc = positions
        return LocalData(q0=self.q[:-1], q1=self.q[1:], dq0=dq0, dq1=dq1, ddq0=ddq0,
                         ddq1=ddq1, c=c, dc=dc, ddc=ddc)


@dataclass
class LocalData:
    """
    Hermite data of every segment in its local parameter ``t in [0, 1]``.

    Build-local: each ``KnotData.local`` call makes new arrays for its caller, and a build
    that changes curvature data updates its own copy (``set_curvature``).

    Attributes
    ----------
    q0, q1, dq0, dq1, ddq0, ddq1 : ndarray, shape (S, 4)
        Quaternion data at the start (``0``) and end (``1``) of each segment: ``Q``,
        ``h U``, ``h^2 V``.
    c, dc, ddc : ndarray, shape (S, 2, 3)
        Position data at both ends: ``C``, ``h T``, ``h^2 F``.

    """

    q0: np.ndarray
    q1: np.ndarray
    dq0: np.ndarray
    dq1: np.ndarray
    ddq0: np.ndarray
    ddq1: np.ndarray
    c: np.ndarray
    dc: np.ndarray
    ddc: np.ndarray

    @property
    def stacks(self) -> tuple[tuple[np.ndarray, ...], tuple[np.ndarray, ...]]:
        """
        Return the arrays as the kernels take them: ``(quaternions, positions)``.

        ``quaternions``: ``(q0, q1, dq0, dq1, ddq0, ddq1)``; ``positions``: ``(c, dc, ddc)``.
        """
        return ((self.q0, self.q1, self.dq0, self.dq1, self.ddq0, self.ddq1),
                (self.c, self.dc, self.ddc))

    def set_curvature(self, seg: np.ndarray, h: np.ndarray, ddq: np.ndarray) -> None:
        """Take the curvature data ``ddq (N + 1, 4)`` (knot parameter) on segments ``seg``."""
        h2 = h[seg, None] ** 2
        self.ddq0[seg] = h2 * ddq[seg]
        self.ddq1[seg] = h2 * ddq[seg + 1]


@inline
def local_quaternions_into(h: float, dq: np.ndarray, ddq: np.ndarray, s: int,
                           out: np.ndarray) -> None:
    """
    Segment ``s``'s local quaternion derivatives into the rows of ``out (4, 4)``.

    ``h U_s``, ``h U_{s+1}``, ``h^2 V_s``, ``h^2 V_{s+1}`` from the knot parameter's ``dq``,
    ``ddq (N + 1, 4)``: the rows of ``LocalData`` ``dq0, dq1, ddq0, ddq1``.
    """
    h2 = h ** 2
    for k in range(4):
        out[0, k] = h * dq[s, k]
        out[1, k] = h * dq[s + 1, k]
        out[2, k] = h2 * ddq[s, k]
        out[3, k] = h2 * ddq[s + 1, k]


@kernel
def _local_kernel(h, c, dc, ddc, dq, ddq, quaternions, positions):
    """``KnotData.local`` into ``quaternions (4, S, 4)`` and ``positions (3, S, 2, 3)``."""
    for s in range(h.shape[0]):
        h1, h2 = h[s], h[s] ** 2
        local_quaternions_into(h1, dq, ddq, s, quaternions[:, s])
        for e in range(2):
            for k in range(3):
                positions[0, s, e, k] = c[s + e, k]
                positions[1, s, e, k] = h1 * dc[s + e, k]
                positions[2, s, e, k] = h2 * ddc[s + e, k]
