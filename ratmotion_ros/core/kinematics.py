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
"""

from dataclasses import dataclass

import numpy as np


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


def origin_derivatives(w, dw, ddw, q, dq, ddq):
    """
    ``c, c', c''`` of the origin ``c = w / |q|^2`` from those of ``w`` and ``q``.

    Parameters
    ----------
    w, dw, ddw : ndarray, shape (M, 3)
        Numerator of the origin and its derivatives.
    q, dq, ddq : ndarray, shape (M, 4)
        Quaternion curve (``quat_wxyz``, any norm) and its derivatives, same parameter.

    Returns
    -------
    c, dc, ddc : ndarray, shape (M, 3)

    """
    r, dr, ddr = _weight(q, dq, ddq)
    c = w / r
    dc = (dw - dr * c) / r
    ddc = (ddw - 2.0 * dr * dc - ddr * c) / r
    return c, dc, ddc


def motion_kinematics(q, dq, ddq, dc, ddc, d_psi, dd_psi, h):
    """
    Linear and angular velocity and acceleration in the knot parameter.

    Parameters
    ----------
    q, dq, ddq : ndarray, shape (M, 4)
        Segment quaternion curve (``quat_wxyz``, any norm) and its derivatives in the
        segment parameter ``t``, at ``t = psi(s)``.
    dc, ddc : ndarray, shape (M, 3)
        First and second derivatives of the origin in ``t`` (``origin_derivatives``).
    d_psi, dd_psi : ndarray, shape (M,)
        ``psi'(s)`` and ``psi''(s)`` of the time law (1 and 0 for the raw parameter).
    h : ndarray, shape (M,)
        Length of each sample's knot interval.

    Returns
    -------
    Kinematics

    """
    r, dr, _ = _weight(q, dq, ddq)
    omega = 2.0 * _vector_times_conjugate(dq, q) / r
    alpha = 2.0 * _vector_times_conjugate(ddq, q) / r - omega * dr / r
    p1 = (np.asarray(d_psi, dtype=float) / h)[:, None]
    p2 = (np.asarray(dd_psi, dtype=float) / h ** 2)[:, None]
    return Kinematics(velocity=dc * p1, angular_velocity=omega * p1,
                      acceleration=ddc * p1 ** 2 + dc * p2,
                      angular_acceleration=alpha * p1 ** 2 + omega * p2)


def _weight(q, dq, ddq):
    """``r = |q|^2`` and its first two derivatives, each ``(M, 1)``."""
    r = np.einsum('md,md->m', q, q)[:, None]
    dr = 2.0 * np.einsum('md,md->m', q, dq)[:, None]
    ddr = 2.0 * (np.einsum('md,md->m', dq, dq) + np.einsum('md,md->m', q, ddq))[:, None]
    return r, dr, ddr


def _vector_times_conjugate(a, b):
    """Vector part ``(M, 3)`` of ``a conj(b)`` for ``quat_wxyz`` stacks ``(M, 4)``."""
    return b[:, :1] * a[:, 1:] - a[:, :1] * b[:, 1:] - np.cross(a[:, 1:], b[:, 1:])
