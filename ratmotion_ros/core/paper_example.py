"""
The paper's example motion (paper, Section 8), with exact derivatives.

``q(t) = (t, t + cos(pi t / 4), sin(pi t / 4), cos(pi t / 10))`` (scalar first, not unit) and
``c(t) = (3 log(t + 1) cos t, 3 log(t + 1) sin t, 3 (t + 1))`` for ``t in [0, 8]``.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike

from .hermite_data import HermiteData
from .maths.quaternion import wxyz_to_xyzw

T_END = 8.0
# Table 1 of the paper: h and the parametric distance of the G2 sextic motion.
TABLE1 = ((1.0, 4.19949e-3), (1 / 2, 1.41924e-4), (1 / 4, 3.51037e-6), (1 / 8, 7.09768e-8),
          (1 / 16, 1.27319e-9), (1 / 32, 2.1373e-11))


def quaternion(t: ArrayLike) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """``q, q', q''`` of the (non-unit) example quaternion curve, each ``(M, 4)`` xyzw."""
    t = np.asarray(t, dtype=float)
    a, b = np.pi / 4.0, np.pi / 10.0
    one, zero = np.ones_like(t), np.zeros_like(t)
    q = np.stack([t, t + np.cos(a * t), np.sin(a * t), np.cos(b * t)], axis=-1)
    dq = np.stack([one, one - a * np.sin(a * t), a * np.cos(a * t), -b * np.sin(b * t)], axis=-1)
    ddq = np.stack([zero, -a * a * np.cos(a * t), -a * a * np.sin(a * t),
                    -b * b * np.cos(b * t)], axis=-1)
    return wxyz_to_xyzw(q), wxyz_to_xyzw(dq), wxyz_to_xyzw(ddq)


def position(t: ArrayLike) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """``c, c', c''`` of the example's origin trajectory, each ``(M, 3)``."""
    t = np.asarray(t, dtype=float)
    log, inv = np.log(t + 1.0), 1.0 / (t + 1.0)
    cos, sin = np.cos(t), np.sin(t)
    c = np.stack([3 * log * cos, 3 * log * sin, 3 * (t + 1.0)], axis=-1)
    dc = np.stack([3 * inv * cos - 3 * log * sin, 3 * inv * sin + 3 * log * cos,
                   np.full_like(t, 3.0)], axis=-1)
    ddc = np.stack([-3 * inv ** 2 * cos - 6 * inv * sin - 3 * log * cos,
                    -3 * inv ** 2 * sin + 6 * inv * cos - 3 * log * sin,
                    np.zeros_like(t)], axis=-1)
    return c, dc, ddc


def pose(t: ArrayLike) -> tuple[np.ndarray, np.ndarray]:
    """Exact poses ``(positions (M, 3), unit quat_xyzw (M, 4))`` of the example at ``t``."""
    q = quaternion(t)[0]
    return position(t)[0], q / np.linalg.norm(q, axis=-1, keepdims=True)


def keyframes(h: float,
              t_end: float = T_END) -> tuple[np.ndarray, np.ndarray, np.ndarray, HermiteData]:
    """
    Knots ``t_i = i h`` on ``[0, t_end]`` with poses and exact Hermite data.

    Returns
    -------
    times : ndarray, shape (N + 1,)
    positions : ndarray, shape (N + 1, 3)
    quat_xyzw : ndarray, shape (N + 1, 4)
        Not normalised: the core normalises and scales ``U, V`` alike.
    hermite : HermiteData
        Raw derivatives with respect to ``t`` (consistent data: doc/theory.md, section 2).

    """
    times = np.arange(0.0, t_end + h / 2.0, h)
    q, dq, ddq = quaternion(times)
    c, dc, ddc = position(times)
    return times, c, q, HermiteData(T=dc, F=ddc, U=dq, V=ddq)
