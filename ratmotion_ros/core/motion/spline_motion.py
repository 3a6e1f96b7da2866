"""The result of an interpolation: a piecewise rational motion and what was done to get it."""

from dataclasses import dataclass
import functools
from math import comb

import numpy as np

from .kinematics import Kinematics, kinematics_into
from ..constants import SHAPE_FALLBACK
from ..kernels import inline, kernel
from ..maths.bezier import bernstein_at, bernstein_basis, bezier_point, elevate, horner
from ..maths.bezier import monomial_planes_into, planes, product_weights
from ..maths.quaternion import ROTATION_TENSOR, wxyz_to_xyzw
from ..schemes.g2.time_law import IDENTITY, law_at, segment_laws, time_law_values
from ..validation import body_point_checked, order_checked, parameters_checked
from ..validation import samples_allocated, samples_per_segment_checked, segments_checked


@dataclass(frozen=True)
class MotionReport:
    """
    What the interpolation changed or noticed.

    Attributes
    ----------
    perturbed_knots : ndarray of int
        Knots whose curvature data were changed (Remark 6; doc/theory.md, section 4).
    fallback_segments : ndarray of int
        Segments that do not use the requested scheme's own construction.
    fallback_reasons : ndarray of str
        The reason of each of ``fallback_segments`` (``constants``: ``'degenerate'`` and
        ``'pause'`` are expected paths, the others say the scheme could not serve the data).
    shape_guard_segments : ndarray of int
        Fallback segments whose G2 cubic the shape guard rejected.
    warnings : tuple of str
        Notes on the input, e.g. neighbouring rotations close to 180 degrees apart.
    estimation : ndarray of str, shape (N + 1,)
        Per keyframe, where its derivatives came from: ``'given'`` (all four given), else
        the estimation of those not given, ``'quartic'`` or ``'spline'``.

    """

    perturbed_knots: np.ndarray
    fallback_segments: np.ndarray
    fallback_reasons: np.ndarray
    shape_guard_segments: np.ndarray
    warnings: tuple
    estimation: np.ndarray

    @classmethod
    def of(cls, build, estimation, warnings=()):
        """
        Report a scheme build.

        Parameters
        ----------
        build : SchemeBuild
            The motion's segments and knot data.
        estimation : ndarray of str, shape (N + 1,)
            Per keyframe, the estimation of its data (``estimation.choice``).
        warnings : tuple of str
            Notes on the input, before the build's own.

        Returns
        -------
        MotionReport

        """
        reason = build.table.fallback_reason
        fallback = np.flatnonzero(reason != '')
        return cls(perturbed_knots=build.perturbations.knots, fallback_segments=fallback,
                   fallback_reasons=reason[fallback],
                   shape_guard_segments=np.flatnonzero(reason == SHAPE_FALLBACK),
                   warnings=tuple(warnings) + build.warnings, estimation=estimation)

    def split(self, first_knots, last_knots, warnings, pieces=1):
        """
        Split the report of a joint build into those of its motions.

        Parameters
        ----------
        first_knots, last_knots : ndarray of int, shape (E,)
            First and last knot of every motion in the joint knot sequence.
        warnings : sequence of tuple of str
            Each motion's own notes.
        pieces : int
            Segments per keyframe interval (``SchemeBuild.pieces``): ``estimation`` is per
            keyframe.

        Returns
        -------
        list of MotionReport

        """
        knots = _by_motion(self.perturbed_knots, first_knots, last_knots + 1)
        fallback = _by_motion(self.fallback_segments, first_knots, last_knots)
        reasons = [self.fallback_reasons[part]
                   for part in _slices(self.fallback_segments, first_knots, last_knots)]
        shape = _by_motion(self.shape_guard_segments, first_knots, last_knots)
        return [MotionReport(perturbed_knots=k, fallback_segments=f, fallback_reasons=r,
                             shape_guard_segments=g, warnings=tuple(w),
                             estimation=self.estimation[lo:hi + 1])
                for k, f, r, g, w, lo, hi in zip(knots, fallback, reasons, shape, warnings,
                                                 (first_knots // pieces).tolist(),
                                                 (last_knots // pieces).tolist())]


def _slices(sorted_index, lo, hi):
    """Per motion ``e``, the slice of ``sorted_index`` holding its values in ``[lo[e], hi[e])``."""
    a, b = np.searchsorted(sorted_index, lo), np.searchsorted(sorted_index, hi)
    return [slice(x, y) for x, y in zip(a.tolist(), b.tolist())]


def _by_motion(sorted_index, lo, hi):
    """Per motion ``e``, the values of ``sorted_index`` in ``[lo[e], hi[e])`` minus ``lo[e]``."""
    # Most motions have none: their empty slices need no arithmetic.
    return [sorted_index[part] - low if part.stop > part.start else sorted_index[part]
            for part, low in zip(_slices(sorted_index, lo, hi), lo.tolist())]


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

    def __init__(self, build, report, time_law=True):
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
    def _laws(self):
        """Time law of every segment ``(S, 6)`` (first use; ``point_bezier`` needs none)."""
        return segment_laws(self._build.table, self.time_law)

    @functools.cached_property
    def _monomials(self):
        """Monomial planes ``(q_mono, w_mono)`` for ``evaluate`` and ``point`` (first use)."""
        # Not built with the motion: sample() and point_bezier() use the control points.
        return segment_monomials(self._build.groups, len(self._h))

    @property
    def perturbed_knots(self):
        """Return the knots whose curvature data were changed, ``(K,)`` int."""
        return self.perturbations.knots

    def _locate(self, u):
        """Segment index and local parameter of each ``u (M,)``, validated."""
        u = parameters_checked(u, self.knots[0], self.knots[-1])
        seg = np.clip(np.searchsorted(self.knots, u, side='right') - 1, 0, len(self._h) - 1)
        return seg, (u - self.knots[seg]) / self._h[seg]

    def evaluate(self, u):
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

    def velocity(self, u):
        """
        Linear velocity of the body origin and angular velocity of the body at ``u``.

        Exact, from the segments' derivatives (time law included), with respect to the knot
        parameter, in the world frame; a knot belongs to the segment it starts.

        Parameters
        ----------
        u : array_like, shape (M,)
            Parameters within the knot range.

        Returns
        -------
        v : ndarray, shape (M, 3)
        omega : ndarray, shape (M, 3)

        """
        k = self.kinematics(u)
        return k.velocity, k.angular_velocity

    def acceleration(self, u):
        """
        Linear acceleration of the body origin and angular acceleration of the body at ``u``.

        As ``velocity``: exact, with respect to the knot parameter, world frame.

        Parameters
        ----------
        u : array_like, shape (M,)
            Parameters within the knot range.

        Returns
        -------
        a : ndarray, shape (M, 3)
        alpha : ndarray, shape (M, 3)

        """
        k = self.kinematics(u)
        return k.acceleration, k.angular_acceleration

    def kinematics(self, u):
        """
        Velocities and accelerations at ``u`` at once, as ``velocity`` and ``acceleration``.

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

    def _curve_derivatives(self, seg, t, order):
        """Return derivatives ``0 .. order`` of ``q (.., M, 4)`` and ``w (.., M, 3)`` in ``t``."""
        seg = np.ascontiguousarray(seg, dtype=np.int64)
        t = np.ascontiguousarray(t, dtype=float)
        q_mono, w_mono = self._monomials
        q = np.empty((order + 1, len(t), 4))
        w = np.empty((order + 1, len(t), 3))
        _derivatives_kernel(q_mono, seg, t, q)
        _derivatives_kernel(w_mono, seg, t, w)
        return q, w

    def sample(self, samples_per_segment):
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

    def point(self, p_hat, u, order=0):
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

    def point_on_segment(self, p_hat, segment, t, order=0):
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

    def _point(self, p_hat, seg, s, order):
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
        r, p = [], []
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

    def point_bezier(self, p_hat):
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
        out = [None] * len(self._h)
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


def segment_origins(build):
    """Origin ``c0 (S, 3)`` of every segment's numerator: its first knot's position."""
    return np.ascontiguousarray(build.knot_data.c[:-1])


@kernel
def _evaluate_kernel(knots, q_mono, w_mono, origin, laws, u, out):
    """Poses at ``u (M,)`` into the rows of ``out (M, 7)`` (as ``_write_pose``)."""
    seg = 0
    for m in range(len(u)):
        at = u[m]
        seg = _segment_at(knots, seg, at)
        t = law_at(laws, seg, (at - knots[seg]) / (knots[seg + 1] - knots[seg]))
        _write_pose(out, m, horner(q_mono, 0, seg, t, 0), horner(q_mono, 1, seg, t, 0),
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


def sample_parameters(knots, samples_per_segment):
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


def sample_poses(build, samples_per_segment, last_knots, time_law=True):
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
            _write_pose(out, seg * k + j, qv[0], qv[1], qv[2], qv[3], wv[0], wv[1], wv[2],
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
            _write_pose(out, seg * s.shape[0] + j, qv[0], qv[1], qv[2], qv[3], wv[0], wv[1],
                        wv[2], origin[seg])


@inline
def _write_pose(out, m, w, x, y, z, wx, wy, wz, origin):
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


def segment_monomials(groups, n_seg):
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
