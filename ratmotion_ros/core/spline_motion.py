"""The result of an interpolation: a piecewise rational motion and what was done to get it."""

from dataclasses import dataclass, fields
import functools
from math import comb

import numpy as np

from .bezier import bernstein_basis, elevate, horner, monomial_planes_into, product_weights
from .errors import MotionInputError
from .kernels import inline, kernel
from .quaternion import ROTATION_TENSOR, wxyz_to_xyzw
from .segments import SegmentGroup


@dataclass(frozen=True)
class MotionReport:
    """
    What the interpolation changed or noticed.

    Attributes
    ----------
    perturbed_knots : ndarray of int
        Knots whose curvature data were changed (SPEC section 4).
    fallback_segments : ndarray of int
        Segments that do not use the requested scheme's own construction.
    shape_guard_segments : ndarray of int
        Fallback segments whose G2 cubic the shape guard rejected.
    warnings : tuple of str
        Notes on the input, e.g. neighbouring rotations close to 180 degrees apart.

    """

    perturbed_knots: np.ndarray
    fallback_segments: np.ndarray
    shape_guard_segments: np.ndarray
    warnings: tuple


class SplineMotion:
    """
    A rational spline motion: quaternion Bézier segments and the origin's ``w / r``.

    Built by ``interpolate_motion``; the knot parameter ``u`` runs over ``knots``.

    Attributes
    ----------
    knots : ndarray, shape (N + 1,)
    segments : SegmentTable
        One record per segment (``len``, indexing, iteration, or whole columns).
    perturbations : Perturbations
        Knot, rule, old and new curvature quaternion of every perturbed knot.
    perturbed_knots : ndarray of int
    report : MotionReport

    """

    def __init__(self, knot_data, groups, segments, perturbations, warnings):
        self.knots = knot_data.knots
        self.knot_data = knot_data
        self.segments = segments
        self.perturbations = perturbations
        self._groups = groups
        self._h = knot_data.h
        fallback = np.flatnonzero(segments.fallback_reason != '')
        self.report = MotionReport(
            perturbed_knots=perturbations.knots,
            fallback_segments=fallback,
            shape_guard_segments=np.flatnonzero(segments.fallback_reason == 'shape'),
            warnings=tuple(warnings))

    @classmethod
    def from_part(cls, knot_data, groups, segments, perturbations, start, size, knots,
                  warnings):
        """
        Cut one motion out of several solved together (``interpolate_motions``).

        Parameters
        ----------
        knot_data, groups, segments, perturbations
            The joint solution.
        start, size : int
            First knot and number of knots of this motion in the joint knot sequence.
        knots : ndarray, shape (size,)
            This motion's own knots.
        warnings : list of str
            Its input warnings.

        Returns
        -------
        SplineMotion

        """
        seg = slice(start, start + size - 1)
        part = {f.name: getattr(knot_data, f.name)[start:start + size]
                for f in fields(knot_data)}
        part['knots'] = knots
        own = []
        for g in groups:
            lo, hi = np.searchsorted(g.index, [start, start + size - 1])
            if hi > lo:
                own.append(SegmentGroup(index=g.index[lo:hi] - start,
                                        q_ctrl=np.ascontiguousarray(g.q_ctrl[lo:hi]),
                                        w_ctrl=np.ascontiguousarray(g.w_ctrl[lo:hi])))
        lo, hi = np.searchsorted(perturbations.knots, [start, start + size])
        mine = type(perturbations)(knots=perturbations.knots[lo:hi] - start,
                                   rules=perturbations.rules[lo:hi],
                                   v_old_wxyz=perturbations.v_old_wxyz[lo:hi],
                                   v_new_wxyz=perturbations.v_new_wxyz[lo:hi])
        return cls(type(knot_data)(**part), tuple(own), segments.take(seg), mine, warnings)

    @functools.cached_property
    def _monomials(self):
        """Monomial planes ``(q_mono, w_mono)`` for ``evaluate`` and ``point`` (first use)."""
        # Not built with the motion: sample() and point_bezier() use the control points.
        return segment_monomials(self._groups, len(self._h))

    @property
    def perturbed_knots(self):
        """Return the knots whose curvature data were changed, ``(K,)`` int."""
        return self.perturbations.knots

    def _locate(self, u):
        """Segment index and local parameter of each ``u (M,)``, validated."""
        u = self._checked(u)
        seg = np.clip(np.searchsorted(self.knots, u, side='right') - 1, 0, len(self._h) - 1)
        return seg, (u - self.knots[seg]) / self._h[seg]

    def _checked(self, u):
        """``u`` as a float array ``(M,)`` within the knot range, or MotionInputError."""
        u = np.asarray(u, dtype=float)
        if u.ndim != 1:
            raise MotionInputError(f'u must be a 1-D array, got shape {u.shape}')
        if not np.all(np.isfinite(u)):
            raise MotionInputError('u contains NaN or inf')
        if len(u) and (u.min() < self.knots[0] or u.max() > self.knots[-1]):
            raise MotionInputError(
                f'u must lie in [{self.knots[0]}, {self.knots[-1]}], the knot range; got '
                f'values in [{u.min()}, {u.max()}]')
        return np.ascontiguousarray(u)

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
        u = self._checked(u)
        poses = np.empty((len(u), 7))
        _evaluate_kernel(self.knots, *self._monomials, u, poses)
        return poses[:, :3], poses[:, 3:]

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
        k = samples_per_segment_checked(samples_per_segment)
        poses = sample_poses(self._groups, len(self._h), k)
        # The motion interpolates its last keyframe: the pose at the last knot is that
        # keyframe (hemisphere-aligned), exactly.
        poses[-1, :3] = self.knot_data.c[-1]
        poses[-1, 3:] = wxyz_to_xyzw(self.knot_data.q[-1])
        return sample_parameters(self.knots, k), poses[:, :3], poses[:, 3:]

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
        seg, t = self._locate(u)
        return self._point(p_hat, seg, t, order)

    def point_on_segment(self, p_hat, segment, t, order=0):
        """
        Like ``point`` at local parameters ``t`` of chosen segments (ends included).

        Lets a knot be approached from either side: segment ``i - 1`` at ``t = 1`` or
        segment ``i`` at ``t = 0``.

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
        segment = np.asarray(segment)
        if not np.all((segment >= 0) & (segment < len(self._h))):
            raise MotionInputError(f'segment indices must lie in [0, {len(self._h) - 1}]')
        t = np.asarray(t, dtype=float)
        if not np.all((t >= 0.0) & (t <= 1.0)):
            raise MotionInputError('t must lie in [0, 1]')
        return self._point(p_hat, segment, t, order)

    def _point(self, p_hat, seg, t, order):
        p_hat = np.asarray(p_hat, dtype=float)
        if p_hat.shape != (3,) or not np.all(np.isfinite(p_hat)):
            raise MotionInputError(f'p_hat must be a finite (3,) vector, got {p_hat!r}')
        if order not in (0, 1, 2, 3):
            raise MotionInputError(f'order must be 0, 1, 2 or 3, got {order!r}')
        g = np.einsum('rcab,c->rab', ROTATION_TENSOR, p_hat)
        qm, wm = (mono[:, :, seg] for mono in self._monomials)
        q = [horner(qm, t, k).T for k in range(order + 1)]
        w = [horner(wm, t, k).T for k in range(order + 1)]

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
        return p[order] / self._h[seg][:, None] ** order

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
            parameter ``t in [0, 1]``; ``d`` is ``segments[i].degree`` (6 for G2 segments).

        """
        p_hat = np.asarray(p_hat, dtype=float)
        if p_hat.shape != (3,) or not np.all(np.isfinite(p_hat)):
            raise MotionInputError(f'p_hat must be a finite (3,) vector, got {p_hat!r}')
        g = np.einsum('rcab,c->rab', ROTATION_TENSOR, p_hat)
        out = [None] * len(self._h)
        for group in self._groups:
            q = group.q_ctrl
            n = q.shape[1] - 1
            weights = product_weights(n)
            rot = np.einsum('ijm,rab,kia,kjb->kmr', weights, g, q, q)
            r = np.einsum('ijm,kia,kja->km', weights, q, q)
            num = elevate(group.w_ctrl, 2 * n) + rot
            homogeneous = np.concatenate([num, r[..., None]], axis=-1)
            for i, ctrl in zip(group.index, homogeneous):
                out[i] = ctrl
        return out


@kernel
def _evaluate_kernel(knots, q_mono, w_mono, u, out):
    """Poses at ``u (M,)`` into the rows of ``out (M, 7)`` (as ``_write_pose``)."""
    n_seg = len(knots) - 1
    seg = 0
    for m in range(len(u)):
        at = u[m]
        # Sorted parameters (the common case) mostly stay in a segment or step to the next.
        if not knots[seg] <= at < knots[seg + 1]:
            if seg + 2 <= n_seg and knots[seg + 1] <= at < knots[seg + 2]:
                seg += 1
            else:
                # A knot belongs to the segment it starts; the last knot to the last segment.
                seg = min(max(np.searchsorted(knots, at, side='right') - 1, 0), n_seg - 1)
        t = (at - knots[seg]) / (knots[seg + 1] - knots[seg])
        _write_pose(out, m, _horner(q_mono, 0, seg, t), _horner(q_mono, 1, seg, t),
                    _horner(q_mono, 2, seg, t), _horner(q_mono, 3, seg, t),
                    _horner(w_mono, 0, seg, t), _horner(w_mono, 1, seg, t),
                    _horner(w_mono, 2, seg, t))


@inline
def _horner(mono, component, seg, t):
    """Value at ``t`` of one component of one segment's monomial planes."""
    acc = mono[component, mono.shape[1] - 1, seg]
    for k in range(mono.shape[1] - 2, -1, -1):
        acc = acc * t + mono[component, k, seg]
    return acc


def samples_per_segment_checked(samples_per_segment):
    """Return ``samples_per_segment`` as an int ``>= 1``, or raise MotionInputError."""
    if isinstance(samples_per_segment, bool) or int(samples_per_segment) != \
            samples_per_segment or samples_per_segment < 1:
        raise MotionInputError(
            f'samples_per_segment must be an integer >= 1, got {samples_per_segment!r}')
    return int(samples_per_segment)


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


def sample_poses(groups, n_seg, samples_per_segment):
    """
    Poses at ``k`` uniform local parameters of every segment, as ``sample`` returns them.

    Parameters
    ----------
    groups : tuple of SegmentGroup
        Partition of the ``n_seg`` segments.
    n_seg : int
        Number of segments.
    samples_per_segment : int
        ``k >= 1``.

    Returns
    -------
    ndarray, shape (n_seg * samples_per_segment + 1, 7)
        Rows laid out as geometry_msgs/Pose (x y z, qx qy qz qw); the last row, the pose at
        the last knot, is left for the caller to fill.

    """
    k = samples_per_segment
    t = np.arange(k) / k
    poses = np.empty((n_seg * k + 1, 7))
    # Every segment shares the local parameters, so the Bernstein basis at them is computed
    # once per degree and the control points are used as they are.
    for g in groups:
        _sample_kernel(g.q_ctrl, g.w_ctrl, g.index, bernstein_basis(g.q_ctrl.shape[1] - 1, t),
                       bernstein_basis(g.w_ctrl.shape[1] - 1, t), poses)
    return poses


@kernel
def _sample_kernel(q_ctrl, w_ctrl, index, q_basis, w_basis, out):
    """Poses of the segments ``index`` at the parameters of the bases into rows of ``out``."""
    k = q_basis.shape[0]
    # One segment's control points, copied once into contiguous scratch arrays.
    q = np.empty((q_ctrl.shape[1], 4))
    w = np.empty((w_ctrl.shape[1], 3))
    for s in range(index.shape[0]):
        q[:, :] = q_ctrl[s]
        w[:, :] = w_ctrl[s]
        for j in range(k):
            qw = qx = qy = qz = 0.0
            for i in range(q.shape[0]):
                b = q_basis[j, i]
                qw, qx, qy, qz = (qw + b * q[i, 0], qx + b * q[i, 1], qy + b * q[i, 2],
                                  qz + b * q[i, 3])
            px = py = pz = 0.0
            for i in range(w.shape[0]):
                b = w_basis[j, i]
                px, py, pz = px + b * w[i, 0], py + b * w[i, 1], pz + b * w[i, 2]
            _write_pose(out, index[s] * k + j, qw, qx, qy, qz, px, py, pz)


@inline
def _write_pose(out, m, w, x, y, z, wx, wy, wz):
    """
    Write the pose of ``q = (w, x, y, z)`` and ``(wx, wy, wz)`` into row ``m`` of ``out``.

    The origin is at ``(wx, wy, wz) / |q|^2``, the rotation is ``q / |q|`` (as ``quat_xyzw``).
    """
    inv_r = 1.0 / (w * w + x * x + y * y + z * z)
    out[m, 0], out[m, 1], out[m, 2] = wx * inv_r, wy * inv_r, wz * inv_r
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
