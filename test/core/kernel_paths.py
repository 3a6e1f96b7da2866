# Copyright 2026 ratmotion_ros developers
#
# Licensed under the Apache License, Version 2.0 (the "License").

"""
Run every public path of the core on data unlike the warm-up's; print numba's cache record.

``python test/core/kernel_paths.py`` prints one JSON object: per kernel of ``ratmotion_ros.core``,
the signatures this process loaded from numba's cache (``hits``) and those it had to compile
(``misses``). After ``compile_kernels()``, ``misses`` must be empty (test_warm_up.py).
"""

import json
import sys

from msg_adapters import cdr
from msg_adapters import stream_decoders
from msg_adapters import stream_encoders
from msg_adapters.stamps import relative_seconds
import numpy as np
from ratmotion_ros.core import ESTIMATIONS, HermiteData, interpolate_motion
from ratmotion_ros.core import interpolate_motions, MotionInputError, sample_motions, SCHEMES
from ratmotion_ros.core.paper_example import keyframes
from ratmotion_ros.core.pieces import fit_pieces
from ratmotion_ros.core.validation import pose_faults
from ratmotion_ros.core.warm_up import kernel_dispatchers
from scipy.spatial.transform import Rotation

POINT = (0.1, -0.2, 0.3)


def _rotation_walk(rng, n, step):
    """Return the unit ``quat_xyzw (n, 4)`` of a walk of ``step`` rad per axis and keyframe."""
    return Rotation.from_rotvec(np.cumsum(rng.uniform(-step, step, size=(n, 3)), axis=0)).as_quat()


def _datasets(rng):
    """``(positions, quat_xyzw, times)`` of smooth, rough, planar, mixed and two keyframes."""
    times, positions, quat, _ = keyframes(0.5)
    n = 31
    walk = np.cumsum(rng.normal(size=(n, 3)), axis=0)
    yaw = rng.uniform(-0.3, 0.3, size=n).cumsum()
    planar = np.stack([np.zeros(n), np.zeros(n), np.sin(yaw / 2), np.cos(yaw / 2)], axis=1)
    mixed = planar.copy()
    mixed[n // 2:] = _rotation_walk(rng, n - n // 2, 0.2)
    stamps = np.cumsum(rng.uniform(0.05, 0.3, size=n))
    return [(positions, quat, times), (walk, _rotation_walk(rng, n, 0.4), stamps),
            (walk * [1, 1, 0], planar, None), (walk, mixed, stamps),
            (walk[:2], _rotation_walk(rng, 2, 0.4), None)]


def _hermite_variants(rng, n):
    """Return None and every combination of given Hermite fields, ``HermiteData``."""
    full = {'T': rng.normal(size=(n, 3)), 'F': rng.normal(size=(n, 3)),
            'U': 0.1 * rng.normal(size=(n, 4)), 'V': 0.1 * rng.normal(size=(n, 4))}
    return [None] + [HermiteData(**{name: full[name] for bit, name in enumerate('TFUV')
                                    if mask >> bit & 1}) for mask in range(1, 16)]


def _read_only(array):
    """Return a read-only copy of ``array``, as ``np.frombuffer`` on bytes gives."""
    copy = np.array(array)
    copy.flags.writeable = False
    return copy


def _use(motion):
    """Call every public method of a SplineMotion."""
    u = np.linspace(motion.knots[0], motion.knots[-1], 13)
    motion.sample(4)
    motion.evaluate(u)
    motion.evaluate(u[::-1])
    for order in range(4):
        motion.point(POINT, u, order=order)
    motion.point_on_segment(POINT, [0, len(motion.knots) - 2], [0.0, 1.0])
    motion.point_bezier(POINT)
    motion.velocity(u[::-1])
    motion.acceleration(u)


def _core_paths(rng):
    """Run every scheme, input variant and method of the public API."""
    data = _datasets(rng)
    for scheme in SCHEMES:
        for positions, quat, times in data:
            for hermite in _hermite_variants(rng, len(positions)):
                for knots in (None, times):
                    _use(interpolate_motion(positions, quat, times=knots, scheme=scheme,
                                            hermite=hermite))
            # Other input types and layouts of the same keyframes.
            for variant in ((positions.tolist(), quat.tolist()),
                            (np.asfortranarray(positions), np.asfortranarray(quat)),
                            (positions.astype(np.float32), quat.astype(np.float32)),
                            (_read_only(positions), _read_only(quat))):
                _use(interpolate_motion(*variant, times=times, scheme=scheme))
            if times is not None:
                _use(interpolate_motion(positions, quat, times=_read_only(times),
                                        scheme=scheme))
        entries = [(positions, quat, times) for positions, quat, times in data]
        entries += [(positions, quat, None) for positions, quat, _ in data]
        entries.append((data[0][0][:1], data[0][1][:1], None))
        for estimation in ESTIMATIONS:
            for time_law in (True, False):
                options = {'scheme': scheme, 'estimation': estimation, 'time_law': time_law}
                for positions, quat, times in data:
                    _use(interpolate_motion(positions, quat, times=times, **options))
                for result in interpolate_motions(entries, **options):
                    if not isinstance(result, MotionInputError):
                        _use(result)
                sample_motions(entries, 3, **options)
                sample_motions(entries[:1], 1, **options)
                # Long motions a piece at a time: the same kernels on parts of the data.
                timed = [entry for entry in entries if entry[2] is not None]
                pieces = fit_pieces([(p, q, t + 100.0 * i) for i, (p, q, t) in
                                     enumerate(timed)], piece_intervals=3, **options).motion
                u = np.concatenate([np.linspace(t[0], t[-1], 9) + 100.0 * i
                                    for i, (_, _, t) in enumerate(timed)])
                pieces.evaluate(u)
                pieces.kinematics(u)
                pieces.reports()
    positions, quat, _ = data[0]
    _use(interpolate_motion(positions, quat, scheme='g1', g1_inserted='keyframes'))
    _use(interpolate_motion(positions, quat, scheme='g1',
                            g1_phi=rng.uniform(0.5, 2.0, size=(len(positions) - 1, 2))))


def _front_end_paths(rng):
    """Run what the node and the bag tool run: decoded CDR keyframes through the core."""
    for positions, quat, times in _datasets(rng):
        decoded = cdr.pose_array_to_numpy(cdr.numpy_to_pose_array(positions, quat))
        interpolate_motion(decoded.positions, decoded.quat_xyzw).sample(5)
        sample_motions([(decoded.positions, decoded.quat_xyzw, None)] * 3, 5)
        if times is not None:
            stamps = (np.asarray(times) * 1e9).astype(np.int64) + 10 ** 18
            path = cdr.path_to_numpy(cdr.numpy_to_path(positions, quat, stamps))
            knots = relative_seconds(path.stamps_ns)
            interpolate_motion(path.positions, path.quat_xyzw, times=knots).sample(5)
            sample_motions([(path.positions, path.quat_xyzw, knots)] * 2, 5)
        # A stream's rows, as the bag tool decodes them: read-only.
        encoded = stream_encoders.numpy_to_pose_stamped_batch(np.arange(len(positions)),
                                                              positions, quat)
        stream = stream_decoders.pose_stamped_batch_to_numpy(encoded)
        pose_faults(stream.positions, stream.quat_xyzw)


def main():
    """Run every path, print the record as JSON."""
    rng = np.random.default_rng(15)
    _core_paths(rng)
    _front_end_paths(rng)
    json.dump({name: {'hits': sorted(map(str, d.stats.cache_hits)),
                      'misses': sorted(map(str, d.stats.cache_misses))}
               for name, d in kernel_dispatchers().items()}, sys.stdout)
    return 0


if __name__ == '__main__':
    sys.exit(main())
