"""
The result of an interpolation: a piecewise rational motion, evaluated at any parameters.

``SplineMotion`` evaluates its segments from their monomial coefficients by Horner's rule
(poses, body points and their derivatives, velocities and accelerations, at any parameters)
and samples them from their control points (``sampling``); ``report`` says what was done.
"""

from __future__ import annotations

import functools
from math import comb
from typing import Sequence

import numpy as np
from numpy.typing import ArrayLike

from .kinematics import Kinematics, kinematics_into
from .report import MotionReport
from .sampling import sample_parameters, sample_poses, segment_origins, write_pose
from ..kernels import inline, kernel
from ..maths.bezier import elevate, horner, monomial_planes_into, product_weights
from ..maths.quaternion import ROTATION_TENSOR, wxyz_to_xyzw
from ..schemes.build import SchemeBuild
from ..schemes.g2.time_law import law_at, segment_laws, time_law_values
from ..schemes.segments import SegmentGroup
from ..validation import body_point_checked, order_checked, parameters_checked
from ..validation import samples_allocated, samples_per_segment_checked, segments_checked


class SplineMotion:
    """
    A rational spline motion: quaternion Bézier segments and the origin's ``c0 + w / r``.

    Built by ``interpolate_motion``; the knot parameter ``u`` runs over ``knots``. Segment
    ``i``'s numerator ``w`` is relative to its first knot's position ``c0``
    (``knot_data.c[i]``), which makes the motion translation-equivariant. With the time
    law, the point at ``u`` of segment ``i`` is its curve at ``t = psi_i(s)``,
    ``s = (u - u_i) / h_i`` (``time_law``): G2 segments then meet the Hermite data's
    derivatives in ``u`` at both ends, and the motion is C2 in ``u``.

    Attributes
    ----------
    knots : ndarray, shape (N + 1,)
    knot_data : KnotData
        The Hermite data the motion interpolates.
    segments : SegmentTable
        One record per segment (``len``, indexing, iteration, or whole columns).
    perturbations : Perturbations
        Knot, rule, old and new curvature quaternion of every perturbed knot.
    perturbed_knots : ndarray of int
    report : MotionReport
    time_law : bool
        Whether G2 segments are traversed through their time law (else in the raw
        parameter of the paper's construction; the geometry is the same).

    """

    def __init__(self, build: SchemeBuild, report: MotionReport | None,
                 time_law: bool = True) -> None:
        self.knots = build.knot_data.knots
        self.knot_data = build.knot_data
        self.segments = build.table
        self.perturbations = build.perturbations
        self.report = report
        self.time_law = time_law
        self._build = build
        self._h = build.knot_data.h
        self._origin = segment_origins(build)

    @functools.cached_property
    def _laws(self) -> np.ndarray:
        """Time law of every segment ``(S, 6)`` (first use; ``point_bezier`` needs none)."""
        return segment_laws(self._build.table, self.time_law)

    @functools.cached_property
    def _monomials(self) -> tuple[np.ndarray, np.ndarray]:
        """Monomial planes ``(q_mono, w_mono)`` for ``evaluate`` and ``point`` (first use)."""
        # Not built with the motion: sample() and point_bezier() use the control points.
        return segment_monomials(self._build.groups, len(self._h))

    @property
    def perturbed_knots(self) -> np.ndarray:
        """Return the knots whose curvature data were changed, ``(K,)`` int."""
        return self.perturbations.knots

    def _locate(self, u: ArrayLike) -> tuple[np.ndarray, np.ndarray]:
        """Segment index and local parameter of each ``u (M,)``, validated."""
        u = parameters_checked(u, self.knots[0], self.knots[-1])
        seg = np.clip(np.searchsorted(self.knots, u, side='right') - 1, 0, len(self._h) - 1)
        return seg, (u - self.knots[seg]) / self._h[seg]

    def evaluate(self, u: ArrayLike) -> tuple[np.ndarray, np.ndarray]:
        """
        Pose of the body at parameters ``u``.

        Parameters
        ----------
        u : array_like, shape (M,)
            Parameters within the knot range.

        Returns
        -------
        positions : ndarray, shape (M, 3)
            Trajectory of the body origin.
        quat_xyzw : ndarray, shape (M, 4)
            Unit quaternions of the body rotation.

        """
        u = parameters_checked(u, self.knots[0], self.knots[-1])
        poses = np.empty((len(u), 7))
        _evaluate_kernel(self.knots, *self._monomials, self._origin, self._laws, u, poses)
        # The last knot ends the last segment (t = 1), where the monomial form rounds with the
        # size of the coefficients: it is the last keyframe exactly, as in ``sample``.
        last = u == self.knots[-1]
        poses[last, :3] = self.knot_data.c[-1]
        poses[last, 3:] = wxyz_to_xyzw(self.knot_data.q[-1])
        return poses[:, :3], poses[:, 3:]

    def derivative(self, u: ArrayLike, order: int) -> tuple[np.ndarray, np.ndarray]:
        """
        Differentiate the body's motion at ``u``: its velocities (1) or accelerations (2).

        Exact, from the segments' derivatives (time law included), with respect to the knot
        parameter, in the world frame; a knot belongs to the segment it starts.

        Parameters
        ----------
        u : array_like, shape (M,)
            Parameters within the knot range.
        order : int
            1 or 2.

        Returns
        -------
        linear : ndarray, shape (M, 3)
            Of the body origin: velocity ``v`` or acceleration ``a``.
        angular : ndarray, shape (M, 3)
            Of the body: angular velocity ``omega`` or angular acceleration ``alpha``.

        """
        order = order_checked(order, (1, 2))
        k = self.kinematics(u)
        if order == 1:
            return k.velocity, k.angular_velocity
        return k.acceleration, k.angular_acceleration

    def velocity(self, u: ArrayLike) -> tuple[np.ndarray, np.ndarray]:
        """Return ``v, omega (M, 3)`` at ``u``: ``derivative(u, 1)``."""
        return self.derivative(u, 1)

    def acceleration(self, u: ArrayLike) -> tuple[np.ndarray, np.ndarray]:
        """Return ``a, alpha (M, 3)`` at ``u``: ``derivative(u, 2)``."""
        return self.derivative(u, 2)

    def kinematics(self, u: ArrayLike) -> Kinematics:
        """
        Velocities and accelerations at ``u`` at once, as ``derivative`` gives them.

        Parameters
        ----------
        u : array_like, shape (M,)
            Parameters within the knot range.

        Returns
        -------
        Kinematics
            ``velocity``, ``angular_velocity``, ``acceleration``, ``angular_acceleration``,
            each ``(M, 3)``.

        """
        u = parameters_checked(u, self.knots[0], self.knots[-1])
        out = np.empty((4, len(u), 3))
        _kinematics_kernel(self.knots, self._h, *self._monomials, self._laws, u, out)
        return Kinematics(velocity=out[0], angular_velocity=out[1], acceleration=out[2],
                          angular_acceleration=out[3])

    def _curve_derivatives(self, seg: np.ndarray, t: np.ndarray,
                           order: int) -> tuple[np.ndarray, np.ndarray]:
        """Return derivatives ``0 .. order`` of ``q (.., M, 4)`` and ``w (.., M, 3)`` in ``t``."""
        seg = np.ascontiguousarray(seg, dtype=np.int64)
        t = np.ascontiguousarray(t, dtype=float)
        q_mono, w_mono = self._monomials
        q = np.empty((order + 1, len(t), 4))
        w = np.empty((order + 1, len(t), 3))
        _derivatives_kernel(q_mono, seg, t, q)
        _derivatives_kernel(w_mono, seg, t, w)
        return q, w

    def sample(self, samples_per_segment: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """
        Dense samples, ``samples_per_segment`` per segment and every knot exactly once.

        Parameters
        ----------
        samples_per_segment : int
            At least 1; samples are uniform in each segment's local parameter.

        Returns
        -------
        u : ndarray, shape (N * samples_per_segment + 1,)
        positions : ndarray, shape (N * samples_per_segment + 1, 3)
        quat_xyzw : ndarray, shape (N * samples_per_segment + 1, 4)

        """
        k = samples_per_segment_checked(samples_per_segment, len(self._h))
        with samples_allocated(k, len(self._h)):
            poses = sample_poses(self._build, k, np.array([len(self._h)]), self.time_law)
            u = sample_parameters(self.knots, k)
        return u, poses[:, :3], poses[:, 3:]

    def point(self, p_hat: ArrayLike, u: ArrayLike, order: int = 0) -> np.ndarray:
        """
        Trajectory of a body point, or its derivative with respect to ``u``.

        Parameters
        ----------
        p_hat : array_like, shape (3,)
            The point in the body frame.
        u : array_like, shape (M,)
            Parameters within the knot range; a knot belongs to the segment it starts.
        order : int
            0, 1, 2 or 3.

        Returns
        -------
        ndarray, shape (M, 3)

        """
        seg, s = self._locate(u)
        return self._point(p_hat, seg, s, order)

    def point_on_segment(self, p_hat: ArrayLike, segment: ArrayLike, t: ArrayLike,
                         order: int = 0) -> np.ndarray:
        """
        Like ``point`` at local parameters ``t`` of chosen segments (ends included).

        Lets a knot be approached from either side: segment ``i - 1`` at ``t = 1`` or
        segment ``i`` at ``t = 0``. ``t`` is the segment's share ``s`` of its knot interval,
        taken through the time law as in ``point``.

        Parameters
        ----------
        p_hat : array_like, shape (3,)
            The point in the body frame.
        segment : array_like of int, shape (M,)
            Segment of each sample.
        t : array_like, shape (M,)
            Local parameters in [0, 1].
        order : int
            0, 1, 2 or 3; derivatives are taken with respect to the knot parameter ``u``.

        Returns
        -------
        ndarray, shape (M, 3)

        """
        segment, t = segments_checked(segment, t, len(self._h))
        return self._point(p_hat, segment, t, order)

    def _point(self, p_hat: ArrayLike, seg: np.ndarray, s: np.ndarray, order: int) -> np.ndarray:
        p_hat = body_point_checked(p_hat)
        order = order_checked(order)
        g = np.einsum('rcab,c->rab', ROTATION_TENSOR, p_hat)
        t, d1, d2, d3 = (x[:, None] for x in time_law_values(self._laws, seg, s))
        q, w = self._curve_derivatives(seg, t[:, 0], order)

        def rot(a, b):
            return np.einsum('rab,ma,mb->mr', g, a, b)

        def dot(a, b):
            return np.einsum('md,md->m', a, b)[:, None]

        # Leibniz rule on r p = w + M(q) p_hat, r = |q|^2: the k-th derivative of p follows
        # from those of r and the numerator and the lower derivatives of p.
        r: list[np.ndarray] = []
        p: list[np.ndarray] = []
        for k in range(order + 1):
            r.append(sum(comb(k, j) * dot(q[j], q[k - j]) for j in range(k + 1)))
            num = w[k] + sum(comb(k, j) * rot(q[j], q[k - j]) for j in range(k + 1))
            lower = sum(comb(k, j) * p[j] * r[k - j] for j in range(k))
            p.append((num - lower) / r[0])
        # Through the time law t = psi(s) (Faa di Bruno), then to the knot parameter.
        p_s = (self._origin[seg] + p[0], p[1] * d1 if order > 0 else None,
               p[2] * d1 ** 2 + p[1] * d2 if order > 1 else None,
               p[3] * d1 ** 3 + 3.0 * p[2] * d1 * d2 + p[1] * d3 if order > 2 else None)
        return p_s[order] / self._h[seg][:, None] ** order

    def point_bezier(self, p_hat: ArrayLike) -> list[np.ndarray]:
        """
        Exact rational Bézier form of a body point's trajectory, one array per segment.

        Parameters
        ----------
        p_hat : array_like, shape (3,)
            The point in the body frame.

        Returns
        -------
        list of ndarray, shape (d + 1, 4)
            Homogeneous control points ``(w x, w y, w z, w)`` of segment ``i`` in its local
            parameter ``t in [0, 1]`` (the raw parameter: no time law); ``d`` is
            ``segments[i].degree`` (6 for G2 segments).

        """
        p_hat = body_point_checked(p_hat)
        g = np.einsum('rcab,c->rab', ROTATION_TENSOR, p_hat)
        out: list[np.ndarray] = [np.zeros((0, 4))] * len(self._h)
        for group in self._build.groups:
            q = group.q_ctrl
            n = q.shape[1] - 1
            weights = product_weights(n)
            rot = np.einsum('ijm,rab,kia,kjb->kmr', weights, g, q, q)
            r = np.einsum('ijm,kia,kja->km', weights, q, q)
            # The numerator relative to the segment's origin, plus the origin times r.
            num = (elevate(group.w_ctrl, 2 * n) + rot
                   + self._origin[group.index][:, None] * r[..., None])
            homogeneous = np.concatenate([num, r[..., None]], axis=-1)
            for i, ctrl in zip(group.index, homogeneous):
                out[i] = ctrl
        return out


@kernel
def _evaluate_kernel(knots, q_mono, w_mono, origin, laws, u, out):
    """Poses at ``u (M,)`` into the rows of ``out (M, 7)`` (as ``write_pose``)."""
    seg = 0
    for m in range(len(u)):
        at = u[m]
        seg = _segment_at(knots, seg, at)
        t = law_at(laws, seg, (at - knots[seg]) / (knots[seg + 1] - knots[seg]))
        write_pose(out, m, horner(q_mono, 0, seg, t, 0), horner(q_mono, 1, seg, t, 0),
                   horner(q_mono, 2, seg, t, 0), horner(q_mono, 3, seg, t, 0),
                   horner(w_mono, 0, seg, t, 0), horner(w_mono, 1, seg, t, 0),
                   horner(w_mono, 2, seg, t, 0), origin[seg])


@kernel
def _kinematics_kernel(knots, h, q_mono, w_mono, laws, u, out):
    """``kinematics`` at ``u (M,)`` into ``out (4, M, 3)``, in the order of ``Kinematics``."""
    q = np.empty((3, 4))
    w = np.empty((3, 3))
    seg = 0
    for m in range(len(u)):
        at = u[m]
        seg = _segment_at(knots, seg, at)
        s = (at - knots[seg]) / h[seg]
        t = law_at(laws, seg, s, 0)
        for component in range(4):
            q[0, component] = horner(q_mono, component, seg, t, 0)
            q[1, component] = horner(q_mono, component, seg, t, 1)
            q[2, component] = horner(q_mono, component, seg, t, 2)
        for component in range(3):
            w[0, component] = horner(w_mono, component, seg, t, 0)
            w[1, component] = horner(w_mono, component, seg, t, 1)
            w[2, component] = horner(w_mono, component, seg, t, 2)
        kinematics_into(q, w, law_at(laws, seg, s, 1), law_at(laws, seg, s, 2), h[seg], out, m)


@inline
def _segment_at(knots, seg, at):
    """Segment of parameter ``at``, searched from ``seg``, the previous sample's."""
    n_seg = len(knots) - 1
    # Sorted parameters (the common case) mostly stay in a segment or step to the next.
    if knots[seg] <= at < knots[seg + 1]:
        return seg
    if seg + 2 <= n_seg and knots[seg + 1] <= at < knots[seg + 2]:
        return seg + 1
    # A knot belongs to the segment it starts; the last knot to the last segment.
    return min(max(np.searchsorted(knots, at, side='right') - 1, 0), n_seg - 1)


@kernel
def _derivatives_kernel(mono, seg, t, out):
    """Write derivatives ``0 .. K - 1`` at ``t (M,)`` of segments ``seg`` to ``out (K, M, d)``."""
    for order in range(out.shape[0]):
        for m in range(t.shape[0]):
            for component in range(out.shape[2]):
                out[order, m, component] = horner(mono, component, seg[m], t[m], order)


def segment_monomials(groups: Sequence[SegmentGroup],
                      n_seg: int) -> tuple[np.ndarray, np.ndarray]:
    """
    Monomial coefficients of every segment, component-major, zero-padded to one degree.

    One padded layout lets every segment share one evaluation, whatever its native degree.

    Parameters
    ----------
    groups : tuple of SegmentGroup
        Partition of the segments.
    n_seg : int
        Number of segments.

    Returns
    -------
    q_mono : ndarray, shape (4, n + 1, S)
    w_mono : ndarray, shape (3, m + 1, S)
        As ``bezier.monomial_planes_into``.

    """
    # Zeros pad the lower-degree groups' coefficients (np.zeros costs no pass over memory).
    q_mono = np.zeros((4, max(g.q_ctrl.shape[1] for g in groups), n_seg))
    w_mono = np.zeros((3, max(g.w_ctrl.shape[1] for g in groups), n_seg))
    for g in groups:
        monomial_planes_into(g.q_ctrl, g.index, q_mono)
        monomial_planes_into(g.w_ctrl, g.index, w_mono)
    return q_mono, w_mono
