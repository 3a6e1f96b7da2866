"""
Compile the core's kernels ahead of use, once per install, and tell when that is needed.

numba compiles a kernel once for each combination of argument types it is called with (dtype,
dimensions, memory layout, read-only flag) and caches the machine code (``kernels.py``).
:func:`compile_kernels` drives the public API through every path that reaches a distinct
combination, so that afterwards no public call compiles anything; :func:`warm_up` is what the
node and the bag tool run at start-up.
"""

from __future__ import annotations

import importlib
import pkgutil
from typing import Any, Callable

import numpy as np

from .batch import interpolate_motions, sample_motions
from .constants import ESTIMATIONS, SCHEMES
from .errors import MotionInputError
from .hermite_data import HermiteData
from .interpolate import interpolate_motion
from .kernels import Kernel
from .motion.spline_motion import SplineMotion
from .paper_example import keyframes
from .validation import pose_faults

# Logged once, before a process compiles the kernels.
COMPILE_NOTICE = 'compiling numerical kernels (once per install, 20 to 60 s)'
# A body point for point() and point_bezier().
_POINT = (0.1, -0.2, 0.3)


def kernel_dispatchers() -> dict[str, Any]:
    """
    Return every kernel of the core that Python calls, by qualified name.

    Returns
    -------
    dict of str to numba dispatcher
        ``'ratmotion_ros.core.<module>.<function>'``, the modules of every subpackage
        included (``'ratmotion_ros.core.schemes.g2.scheme._segment_kernel'``); helpers
        inlined into kernels (``kernels.inline``) are not included: they have no machine code
        of their own.

    """
    package = importlib.import_module(__package__)
    found = {}
    for info in pkgutil.walk_packages(package.__path__, prefix=f'{__package__}.'):
        module = importlib.import_module(info.name)
        for name, value in vars(module).items():
            if isinstance(value, Kernel) and value.__module__ == module.__name__:
                found[f'{module.__name__}.{name}'] = value.dispatcher
    return found


def kernels_cached() -> bool:
    """
    Tell whether numba's cache holds machine code of every kernel for this machine.

    A kernel's cached code is void once its source file changes, or on another CPU.

    Returns
    -------
    bool

    """
    return all(_cached(dispatcher) for dispatcher in kernel_dispatchers().values())


def _cached(dispatcher: Any) -> bool:
    index = dispatcher._cache._cache_file._load_index()
    machine = dispatcher.targetctx.codegen().magic_tuple()
    return any(key[1] == machine for key in index)


def warm_up(log: Callable[[str], object], preload: bool = True) -> bool:
    """
    Make the kernels ready to run, saying so through ``log`` first if they must be compiled.

    Parameters
    ----------
    log : callable
        Called with :data:`COMPILE_NOTICE` before compiling, and not otherwise.
    preload : bool
        Also load cached kernels now (a server, before its first request), rather than on
        their first use (a command that runs once).

    Returns
    -------
    bool
        Whether the kernels were compiled.

    """
    compiling = not kernels_cached()
    if compiling:
        log(COMPILE_NOTICE)
    if compiling or preload:
        compile_kernels()
    return compiling


def compile_kernels() -> None:
    """
    Run every public path once, so that numba compiles (or loads) each kernel variant.

    The paths: each scheme; Hermite data given or estimated, by each estimation; times or
    none; keyframes whose segments are all solved by the scheme, some replaced by the C2
    fallback (planar, rough) or all of them (rotation about one axis); with and without the
    time law; ``sample``, ``evaluate``, ``point``, ``point_on_segment``, ``point_bezier``,
    ``velocity`` and ``acceleration``; ``interpolate_motions`` and ``sample_motions``;
    ``validation.pose_faults``. Where
    the kernels are cached, this loads them in a fraction of a second.
    """
    entries = _keyframe_sets()
    times, positions, quat_xyzw, hermite = keyframes(1.0)
    for scheme in SCHEMES:
        _use(interpolate_motion(positions, quat_xyzw, times=times, scheme=scheme,
                                hermite=hermite))
        _use(interpolate_motion(positions, quat_xyzw, scheme=scheme,
                                hermite=HermiteData(U=hermite.U)))
        for estimation in ESTIMATIONS:
            for time_law in (True, False):
                options: dict[str, Any] = {'scheme': scheme, 'estimation': estimation,
                                           'time_law': time_law}
                for entry in entries:
                    _use(interpolate_motion(entry[0], entry[1], times=entry[2], **options))
                # With an invalid entry and a single one: the batch paths that skip or join
                # nothing.
                batch = entries + [(positions[:1], quat_xyzw[:1], None)]
                for motion in interpolate_motions(batch, **options):
                    if not isinstance(motion, MotionInputError):
                        _use(motion)
                sample_motions(batch, 2, **options)
                sample_motions(batch[:1], 2, **options)
    _use(interpolate_motion(positions, quat_xyzw, scheme='g1', g1_inserted='keyframes'))
    # The streams' rules of a single pose.
    pose_faults(positions, quat_xyzw)


def _keyframe_sets() -> list[tuple[np.ndarray, np.ndarray, np.ndarray | None]]:
    """``(positions, quat_xyzw, times or None)`` of motions that reach every branch."""
    rng = np.random.default_rng(0)
    n = 12
    positions = np.cumsum(rng.normal(size=(n, 3)), axis=0)
    # Rough rotation walk: perturbed knots, unsolvable and shape-rejected cubics.
    rough = _quat_from_rotvec(np.cumsum(rng.uniform(-0.5, 0.5, size=(n, 3)), axis=0))
    # Rotation about one axis: every segment degenerate.
    yaw = _quat_from_rotvec(np.cumsum(rng.uniform(-0.3, 0.3, size=(n, 1)), axis=0) * [0, 0, 1])
    mixed = np.concatenate([yaw[:n // 2], rough[n // 2:]])
    times = np.cumsum(rng.uniform(0.1, 0.5, size=n))
    return [(positions, rough, times), (positions, rough, None), (positions, yaw, None),
            (positions, mixed, times), (positions[:2], rough[:2], None)]


def _quat_from_rotvec(rotvec: np.ndarray) -> np.ndarray:
    """Return the unit ``quat_xyzw (N, 4)`` of rotation vectors ``(N, 3)``, none of them zero."""
    angle = np.linalg.norm(rotvec, axis=1, keepdims=True)
    return np.concatenate([rotvec / angle * np.sin(angle / 2), np.cos(angle / 2)], axis=1)


def _use(motion: SplineMotion) -> None:
    """Call every public method of a ``SplineMotion``."""
    u = np.linspace(motion.knots[0], motion.knots[-1], 7)
    motion.sample(2)
    motion.evaluate(u)
    for order in range(4):
        motion.point(_POINT, u, order=order)
    motion.point_on_segment(_POINT, [0], [0.5])
    motion.point_bezier(_POINT)
    motion.velocity(u)
    motion.acceleration(u)
