"""
Dense samples of built motions: ``k`` uniform local parameters per segment, every knot once.

The Bernstein basis at the shared parameters is computed once per degree, and each segment's
control points are read once (``_sample_kernel``); segments traversed through a time law are
sampled at their own ``psi(s)``. One build of many motions stored one after the other is
sampled in one pass (``batch.sample_motions``), one motion by ``SplineMotion.sample``.
"""

from __future__ import annotations

import numpy as np

from ..kernels import inline, kernel
from ..maths.bezier import bernstein_at, bernstein_basis, bezier_point, planes
from ..maths.quaternion import wxyz_to_xyzw
from ..schemes.build import SchemeBuild
from ..schemes.g2.time_law import IDENTITY, law_at, segment_laws


def segment_origins(build: SchemeBuild) -> np.ndarray:
    """Origin ``c0 (S, 3)`` of every segment's numerator: its first knot's position."""
    return np.ascontiguousarray(build.knot_data.c[:-1])


def sample_parameters(knots: np.ndarray, samples_per_segment: int) -> np.ndarray:
    """
    Knot parameters of ``sample``: ``k`` uniform local parameters per segment, then the last knot.

    Parameters
    ----------
    knots : ndarray, shape (N + 1,)
        Increasing knots.
    samples_per_segment : int
        ``k >= 1``.

    Returns
    -------
    ndarray, shape (N * samples_per_segment + 1,)

    """
    k = samples_per_segment
    u = np.empty((len(knots) - 1) * k + 1)
    _parameters_kernel(knots, np.arange(k) / k, u)
    return u


@kernel
def _parameters_kernel(knots, t, u):
    """``sample_parameters`` into ``u``: ``knots[s] + h_s t_j``, then the last knot."""
    k = t.shape[0]
    for s in range(knots.shape[0] - 1):
        h = knots[s + 1] - knots[s]
        for j in range(k):
            u[s * k + j] = h * t[j] + knots[s]
    u[u.shape[0] - 1] = knots[knots.shape[0] - 1]


def sample_poses(build: SchemeBuild, samples_per_segment: int, last_knots: np.ndarray,
                 time_law: bool = True) -> np.ndarray:
    """
    Poses at ``k`` uniform local parameters of every segment, as ``sample`` returns them.

    Parameters
    ----------
    build : SchemeBuild
        One motion, or several stored one after the other.
    samples_per_segment : int
        ``k >= 1``.
    last_knots : ndarray of int, shape (E,)
        Last knot of every motion.
    time_law : bool
        Through each segment's time law (``SplineMotion``).

    Returns
    -------
    ndarray, shape (S * samples_per_segment + 1, 7)
        Rows laid out as geometry_msgs/Pose (x y z, qx qy qz qw). Row ``k * last_knots[e]``
        is motion ``e``'s last keyframe (hemisphere-aligned), exactly: the motion
        interpolates it.

    """
    k = samples_per_segment
    s = np.arange(k) / k
    n_seg = len(build.knot_data.knots) - 1
    poses = np.empty((n_seg * k + 1, 7))
    origin = segment_origins(build)
    laws = segment_laws(build.table, time_law)
    identity = np.all(laws == IDENTITY, axis=1)
    for g in build.groups:
        # Segments in their own parameter share the local parameters, so the Bernstein basis
        # at them is computed once per degree; the others are sampled at their psi(s).
        own = identity[g.index]
        q_basis = bernstein_basis(g.q_ctrl.shape[1] - 1, s)
        w_basis = bernstein_basis(g.w_ctrl.shape[1] - 1, s)
        q_planes, w_planes = planes(g.q_ctrl), planes(g.w_ctrl)
        rows = np.arange(len(g.index)) if own.all() else np.flatnonzero(own)
        _sample_kernel(q_planes, w_planes, rows, g.index, origin, q_basis, w_basis, poses)
        rows = np.flatnonzero(~own)
        if len(rows):
            _sample_law_kernel(q_planes, w_planes, rows, g.index, origin, laws, s, poses)
    rows = last_knots * k
    poses[rows, :3] = build.knot_data.c[last_knots]
    poses[rows, 3:] = wxyz_to_xyzw(build.knot_data.q[last_knots])
    return poses


@kernel
def _sample_kernel(q_planes, w_planes, rows, index, origin, q_basis, w_basis, out):
    """
    Poses of a group's ``rows`` at the parameters of the bases into rows of ``out``.

    ``q_planes (4, n + 1, K)``, ``w_planes (3, m + 1, K)``: the group's control points as
    planes (``bezier.planes``); ``index (K,)``: its segments.
    """
    k = q_basis.shape[0]
    # One segment's control points, copied once into contiguous scratch arrays.
    q = np.empty((q_planes.shape[1], 4))
    w = np.empty((w_planes.shape[1], 3))
    qv, wv = np.empty(4), np.empty(3)
    for i in range(rows.shape[0]):
        _gather(q_planes, rows[i], q)
        _gather(w_planes, rows[i], w)
        seg = index[rows[i]]
        for j in range(k):
            bezier_point(q, q_basis[j], qv)
            bezier_point(w, w_basis[j], wv)
            write_pose(out, seg * k + j, qv[0], qv[1], qv[2], qv[3], wv[0], wv[1], wv[2],
                       origin[seg])


@inline
def _gather(ctrl_planes, row, out):
    """Control points ``out (n + 1, dim)`` of column ``row`` of ``ctrl_planes (dim, n + 1, K)``."""
    for j in range(ctrl_planes.shape[1]):
        for d in range(ctrl_planes.shape[0]):
            out[j, d] = ctrl_planes[d, j, row]


@kernel
def _sample_law_kernel(q_planes, w_planes, rows, index, origin, laws, s, out):
    """Poses of a group's ``rows`` at ``psi(s)`` of their ``laws`` (as ``_sample_kernel``)."""
    q = np.empty((q_planes.shape[1], 4))
    w = np.empty((w_planes.shape[1], 3))
    q_basis, w_basis = np.empty(q_planes.shape[1]), np.empty(w_planes.shape[1])
    qv, wv = np.empty(4), np.empty(3)
    for i in range(rows.shape[0]):
        _gather(q_planes, rows[i], q)
        _gather(w_planes, rows[i], w)
        seg = index[rows[i]]
        for j in range(s.shape[0]):
            t = law_at(laws, seg, s[j])
            bernstein_at(t, q_basis)
            bernstein_at(t, w_basis)
            bezier_point(q, q_basis, qv)
            bezier_point(w, w_basis, wv)
            write_pose(out, seg * s.shape[0] + j, qv[0], qv[1], qv[2], qv[3], wv[0], wv[1],
                       wv[2], origin[seg])


@inline
def write_pose(out: np.ndarray, m: int, w: float, x: float, y: float, z: float, wx: float,
               wy: float, wz: float, origin: np.ndarray) -> None:
    """
    Write the pose of ``q = (w, x, y, z)`` and ``(wx, wy, wz)`` into row ``m`` of ``out``.

    The origin is at ``origin + (wx, wy, wz) / |q|^2``, the rotation is ``q / |q|`` (as
    ``quat_xyzw``).
    """
    inv_r = 1.0 / (w * w + x * x + y * y + z * z)
    out[m, 0] = origin[0] + wx * inv_r
    out[m, 1] = origin[1] + wy * inv_r
    out[m, 2] = origin[2] + wz * inv_r
    inv_norm = np.sqrt(inv_r)
    out[m, 3], out[m, 4], out[m, 5], out[m, 6] = (x * inv_norm, y * inv_norm, z * inv_norm,
                                                  w * inv_norm)
