"""
Bernstein-Bézier polynomials: stacks of control points, one polynomial per segment.

Control points are stored as ``(S, n + 1, dim)``: S segments, degree n, local parameter
``t in [0, 1]``. A segment is evaluated in one of two ways: from its control points and the
Bernstein basis at the parameters (``bezier_point``: sampling, where many segments share the
parameters, and the schemes' own evaluations), or from its monomial coefficients by Horner's
rule (``horner``: any parameters, with derivatives, once the coefficients are built).
"""

from __future__ import annotations

import functools
from math import comb

import numpy as np
from numpy.typing import ArrayLike

from ..kernels import inline, kernel


def bernstein_basis(degree: int, t: ArrayLike) -> np.ndarray:
    """Bernstein basis ``(M, degree + 1)`` of the given degree at parameters ``t (M,)``."""
    t = np.asarray(t, dtype=float)[:, None]
    j = np.arange(degree + 1)
    binom = np.array([comb(degree, k) for k in j], dtype=float)
    return binom * t ** j * (1.0 - t) ** (degree - j)


@inline
def bezier_point(ctrl: np.ndarray, weights: np.ndarray, out: np.ndarray) -> None:
    """
    Write ``sum_j weights[j] ctrl[j]`` of control points ``ctrl (n + 1, dim)`` to ``out``.

    ``dim`` is 1 to 4 (quaternions, positions, scalars): one accumulator per component, so
    that the compiled loop keeps them in registers.
    """
    dim = ctrl.shape[1]
    a0 = a1 = a2 = a3 = 0.0
    for j in range(ctrl.shape[0]):
        weight = weights[j]
        a0 += weight * ctrl[j, 0]
        if dim > 1:
            a1 += weight * ctrl[j, 1]
        if dim > 2:
            a2 += weight * ctrl[j, 2]
        if dim > 3:
            a3 += weight * ctrl[j, 3]
    out[0] = a0
    if dim > 1:
        out[1] = a1
    if dim > 2:
        out[2] = a2
    if dim > 3:
        out[3] = a3


def bezier_at(ctrl: np.ndarray, t: np.ndarray) -> np.ndarray:
    """
    Evaluate every curve of a stack at its own parameter.

    Parameters
    ----------
    ctrl : ndarray, shape (S, n + 1, dim)
        Control points.
    t : ndarray, shape (S,)
        Parameter of each curve.

    Returns
    -------
    ndarray, shape (S, dim)

    """
    ctrl = np.ascontiguousarray(ctrl, dtype=float)
    out = np.empty((len(ctrl), ctrl.shape[2]))
    _at_kernel(ctrl, bernstein_basis(ctrl.shape[1] - 1, t), out)
    return out


@kernel
def _at_kernel(ctrl, basis, out):
    """``bezier_at`` with the Bernstein basis ``(S, n + 1)`` at each curve's parameter."""
    for s in range(ctrl.shape[0]):
        bezier_point(ctrl[s], basis[s], out[s])


def bezier_on_grid(ctrl: np.ndarray, t: np.ndarray) -> np.ndarray:
    """Evaluate every curve of ``ctrl (S, n + 1, dim)`` at shared ``t (M,)``: ``(S, M, dim)``."""
    ctrl = np.ascontiguousarray(ctrl, dtype=float)
    out = np.empty((len(ctrl), len(t), ctrl.shape[2]))
    _grid_kernel(ctrl, bernstein_basis(ctrl.shape[1] - 1, t), out)
    return out


@kernel
def _grid_kernel(ctrl, basis, out):
    """``bezier_on_grid`` with the Bernstein basis ``(M, n + 1)`` at the shared parameters."""
    for s in range(ctrl.shape[0]):
        for m in range(basis.shape[0]):
            bezier_point(ctrl[s], basis[m], out[s, m])


@inline
def bernstein_at(t: float, out: np.ndarray) -> None:
    """Bernstein basis of degree ``len(out) - 1`` at ``t`` into ``out``, in numba code."""
    n = out.shape[0] - 1
    out[0] = 1.0
    for d in range(1, n + 1):
        # Raise the degree in place, from the top down: b_j <- (1 - t) b_j + t b_{j - 1}.
        out[d] = t * out[d - 1]
        for j in range(d - 1, 0, -1):
            out[j] = (1.0 - t) * out[j] + t * out[j - 1]
        out[0] = (1.0 - t) * out[0]


@inline
def horner(mono: np.ndarray, component: int, seg: int, t: float, order: int) -> float:
    """
    Value or derivative at ``t`` of one component of one segment's monomial coefficients.

    ``mono (dim, n + 1, S)`` as ``monomial_planes_into`` writes it; ``order >= 0``.
    """
    n = mono.shape[1] - 1
    if order > n:
        return 0.0
    acc = mono[component, n, seg]
    # Values, the hot path of evaluation, need no factors.
    if order == 0:
        for k in range(n - 1, -1, -1):
            acc = acc * t + mono[component, k, seg]
        return acc
    acc *= _falling_factorial(n, order)
    for k in range(n - 1, order - 1, -1):
        acc = acc * t + _falling_factorial(k, order) * mono[component, k, seg]
    return acc


@inline
def _falling_factorial(k, order):
    """``k (k - 1) ... (k - order + 1)``: the factor of ``t^(k - order)`` in ``(t^k)^(order)``."""
    factor = 1.0
    for j in range(order):
        factor *= k - j
    return factor


def derivative_ctrl(ctrl: np.ndarray, order: int) -> np.ndarray:
    """Control points ``(S, n + 1 - order, dim)`` of the ``order``-th derivative."""
    degree = ctrl.shape[-2] - 1
    if order > degree:
        return np.zeros(ctrl.shape[:-2] + (1, ctrl.shape[-1]))
    factor = float(np.prod(np.arange(degree - order + 1, degree + 1)))
    return factor * np.diff(ctrl, n=order, axis=-2)


def end_derivatives(ctrl: np.ndarray) -> np.ndarray:
    """
    Values, first and second derivatives at ``t = 0`` and ``t = 1``.

    Parameters
    ----------
    ctrl : ndarray, shape (S, n + 1, dim)
        Control points, ``n >= 2``.

    Returns
    -------
    ndarray, shape (S, 2, 3, dim)
        ``[:, end, order]`` with ``end`` 0 for ``t = 0`` and 1 for ``t = 1``.

    """
    n = ctrl.shape[-2] - 1
    start = np.stack([ctrl[:, 0],
                      n * (ctrl[:, 1] - ctrl[:, 0]),
                      n * (n - 1) * (ctrl[:, 2] - 2.0 * ctrl[:, 1] + ctrl[:, 0])], axis=1)
    end = np.stack([ctrl[:, -1],
                    n * (ctrl[:, -1] - ctrl[:, -2]),
                    n * (n - 1) * (ctrl[:, -1] - 2.0 * ctrl[:, -2] + ctrl[:, -3])], axis=1)
    return np.stack([start, end], axis=1)


def quintic_hermite_ctrl(p0: np.ndarray, p1: np.ndarray, d0: np.ndarray, d1: np.ndarray,
                         dd0: np.ndarray, dd1: np.ndarray, index: np.ndarray) -> np.ndarray:
    """
    Quintic control points ``(K, 6, dim)``, component-major, matching end data to order 2.

    At both ends of the segments ``index``: value, first and second derivative.

    Parameters
    ----------
    p0, p1, d0, d1, dd0, dd1 : ndarray, shape (S, dim)
        Value, first and second derivative at ``t = 0`` and ``t = 1`` of every segment.
    index : ndarray of int, shape (K,)
        The segments to build.

    """
    out = np.empty((p0.shape[1], 6, len(index)))
    _quintic_kernel(p0, p1, d0, d1, dd0, dd1, np.ascontiguousarray(index, dtype=np.int64), out)
    return out.transpose(2, 1, 0)


@kernel
def _quintic_kernel(p0, p1, d0, d1, dd0, dd1, index, out):
    """``quintic_hermite_ctrl`` into the planes ``out (dim, 6, K)``."""
    points = np.empty((6, out.shape[0]))
    for k in range(index.shape[0]):
        s = index[k]
        quintic_into(p0[s], p1[s], d0[s], d1[s], dd0[s], dd1[s], points)
        for j in range(6):
            for c in range(out.shape[0]):
                out[c, j, k] = points[j, c]


@inline
def quintic_into(p0: np.ndarray, p1: np.ndarray, d0: np.ndarray, d1: np.ndarray,
                 dd0: np.ndarray, dd1: np.ndarray, ctrl: np.ndarray) -> None:
    """One segment's quintic Hermite control points into ``ctrl (6, dim)``, point by row."""
    for k in range(ctrl.shape[1]):
        b1 = p0[k] + d0[k] / 5.0
        b4 = p1[k] - d1[k] / 5.0
        ctrl[0, k] = p0[k]
        ctrl[1, k] = b1
        ctrl[2, k] = dd0[k] / 20.0 + 2.0 * b1 - p0[k]
        ctrl[3, k] = dd1[k] / 20.0 + 2.0 * b4 - p1[k]
        ctrl[4, k] = b4
        ctrl[5, k] = p1[k]


def elevation_matrix(degree: int, target: int) -> np.ndarray:
    """Matrix ``(target + 1, degree + 1)`` raising Bernstein coefficients to ``target``."""
    e = np.zeros((target + 1, degree + 1))
    for i in range(target + 1):
        for j in range(max(0, i - target + degree), min(degree, i) + 1):
            e[i, j] = comb(degree, j) * comb(target - degree, i - j) / comb(target, i)
    return e


def elevate(ctrl: np.ndarray, target: int) -> np.ndarray:
    """Control points ``(S, target + 1, dim)`` of the same polynomials at a higher degree."""
    degree = ctrl.shape[-2] - 1
    if degree == target:
        return ctrl
    return np.einsum('ij,sjd->sid', elevation_matrix(degree, target), ctrl)


@functools.lru_cache(maxsize=None)
def product_weights(degree: int) -> np.ndarray:
    """
    Tensor ``(n + 1, n + 1, 2n + 1)`` mapping pairs of degree-n coefficients to products.

    ``B^n_i B^n_j = C(n, i) C(n, j) / C(2n, i + j) B^{2n}_{i + j}``.
    """
    w = np.zeros((degree + 1, degree + 1, 2 * degree + 1))
    for i in range(degree + 1):
        for j in range(degree + 1):
            w[i, j, i + j] = comb(degree, i) * comb(degree, j) / comb(2 * degree, i + j)
    # Cached and shared: read-only, so that no caller can change it for the others.
    w.flags.writeable = False
    return w


@functools.lru_cache(maxsize=None)
def _monomial_matrix(n):
    m = np.zeros((n + 1, n + 1))
    for k in range(n + 1):
        for j in range(k + 1):
            m[k, j] = comb(n, k) * comb(k, j) * (-1.0) ** (k - j)
    m.flags.writeable = False
    return m


def monomial_planes_into(ctrl: np.ndarray, index: np.ndarray, out: np.ndarray) -> None:
    """
    Write monomial coefficients, component-major: ``p_d(t) = sum_k out[d, k, s] t^k``.

    Parameters
    ----------
    ctrl : ndarray, shape (K, n + 1, dim)
        Control points.
    index : ndarray of int, shape (K,)
        Column of ``out`` for each polynomial.
    out : ndarray, shape (dim, m + 1, S), m >= n
        Receives contiguous rows of one coefficient of one component over all segments, so
        that evaluation works on long rows instead of a short trailing axis; coefficients
        above degree n are left as they are.

    """
    _monomial_kernel(planes(ctrl), index, _monomial_matrix(ctrl.shape[1] - 1), out)


@kernel
def _monomial_kernel(ctrl_planes, index, matrix, out):
    """``monomial_planes_into`` with the change of basis ``matrix (n + 1, n + 1)``."""
    # Row by row: each pass reads and writes one long row per coefficient.
    for d in range(ctrl_planes.shape[0]):
        for k in range(matrix.shape[0]):
            for s in range(ctrl_planes.shape[2]):
                acc = 0.0
                for j in range(k + 1):
                    acc += matrix[k, j] * ctrl_planes[d, j, s]
                out[d, k, index[s]] = acc


def planes(ctrl: np.ndarray) -> np.ndarray:
    """
    Control points ``(S, n + 1, dim)`` as planes ``(dim, n + 1, S)``.

    The core stores control points component-major: their planes are C-contiguous, and
    kernels that read them get the arrays themselves, not a copy.
    """
    return ctrl.transpose(2, 1, 0)
