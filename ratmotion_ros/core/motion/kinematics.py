"""
Velocities and accelerations of a rational motion, exact from the segment derivatives.

A segment is ``(q(t), c(t))``, ``t in [0, 1]``, with ``q`` a (non-unit) quaternion curve and
``c = w / r`` the origin, ``r = |q|^2``. It is traversed as ``t = psi(s)``,
``s = (u - u_i) / h_i``, so derivatives with respect to the knot parameter ``u`` follow from
those in ``t`` by the chain rule: ``d/du = psi'(s) / h d/dt`` on first derivatives and
``d^2/du^2 = (psi'^2 d^2/dt^2 + psi'' d/dt) / h^2`` on second ones.

The body rotates by ``R(q) p = q p conj(q) / |q|^2``; its angular velocity in the world frame
is ``omega = 2 vec(q' conj(q)) / r`` (the scalar part of ``q' conj(q)`` only changes ``|q|``),
and, since ``q' conj(q')`` is real, ``alpha = omega' = 2 vec(q'' conj(q)) / r - omega r' / r``.

:func:`kinematics_into` takes one sample's derivatives, for the kernel that evaluates them
(``SplineMotion.kinematics``): the formulas in registers, no ``(M, 3)`` temporaries.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..kernels import inline


@dataclass(frozen=True)
class Kinematics:
    """
    Velocities and accelerations with respect to the knot parameter, world frame.

    Attributes
    ----------
    velocity, acceleration : ndarray, shape (M, 3)
        Of the body origin.
    angular_velocity, angular_acceleration : ndarray, shape (M, 3)
        Of the body.

    """

    velocity: np.ndarray
    angular_velocity: np.ndarray
    acceleration: np.ndarray
    angular_acceleration: np.ndarray


@inline
def kinematics_into(q: np.ndarray, w: np.ndarray, d_psi: float, dd_psi: float, h: float,
                    out: np.ndarray, m: int) -> None:
    """
    One sample's velocities and accelerations in the knot parameter, into ``out[:, m]``.

    Parameters
    ----------
    q : ndarray, shape (3, 4)
        Segment quaternion curve (``quat_wxyz``, any norm) and its first two derivatives in
        the segment parameter ``t``, at ``t = psi(s)``.
    w : ndarray, shape (3, 3)
        Numerator ``w`` of the origin ``c = w / |q|^2`` and its first two derivatives, same
        parameter.
    d_psi, dd_psi : float
        ``psi'(s)`` and ``psi''(s)`` of the time law (1 and 0 for the raw parameter).
    h : float
        Length of the sample's knot interval.
    out : ndarray, shape (4, M, 3)
        Velocity, angular velocity, acceleration and angular acceleration of the ``M``
        samples (the order of ``Kinematics``).
    m : int
        The sample's row of ``out``.

    """
    q0, q1, q2 = q[0], q[1], q[2]
    # r = |q|^2 and its derivatives in t.
    r = q0[0] * q0[0] + q0[1] * q0[1] + q0[2] * q0[2] + q0[3] * q0[3]
    dr = 2.0 * (q0[0] * q1[0] + q0[1] * q1[1] + q0[2] * q1[2] + q0[3] * q1[3])
    ddr = 2.0 * ((q1[0] * q1[0] + q1[1] * q1[1] + q1[2] * q1[2] + q1[3] * q1[3])
                 + (q0[0] * q2[0] + q0[1] * q2[1] + q0[2] * q2[2] + q0[3] * q2[3]))
    p1 = d_psi / h
    p2 = dd_psi / (h * h)
    for i in range(3):
        # The origin c = w / r: c' = (w' - r' c) / r, c'' = (w'' - 2 r' c' - r'' c) / r.
        c = w[0, i] / r
        dc = (w[1, i] - dr * c) / r
        ddc = (w[2, i] - 2.0 * dr * dc - ddr * c) / r
        # Vector parts of q' conj(q) and q'' conj(q): b0 a_v - a0 b_v - a_v x b_v.
        j, k = (i + 1) % 3 + 1, (i + 2) % 3 + 1
        v1 = q0[0] * q1[i + 1] - q1[0] * q0[i + 1] - (q1[j] * q0[k] - q1[k] * q0[j])
        v2 = q0[0] * q2[i + 1] - q2[0] * q0[i + 1] - (q2[j] * q0[k] - q2[k] * q0[j])
        omega = 2.0 * v1 / r
        alpha = 2.0 * v2 / r - omega * dr / r
        out[0, m, i] = dc * p1
        out[1, m, i] = omega * p1
        out[2, m, i] = ddc * (p1 * p1) + dc * p2
        out[3, m, i] = alpha * (p1 * p1) + omega * p2
