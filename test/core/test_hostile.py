"""
Adversarial input through the core: a ``MotionInputError``, or finite unit output.

Seeded random keyframes with huge and tiny magnitudes, near-duplicate keyframes, antipodal
and near-zero quaternions, extreme time spacings, mixed dtypes, non-finite values and
malformed entries go through ``interpolate_motion`` (then ``sample``, ``evaluate`` and
``point``) and ``sample_motions``. Every accepted motion must be finite, pass through its
keyframes and have unit quaternions.
"""

import re

import numpy as np
import pytest
from ratmotion_ros.core import HermiteData, interpolate_motion, MotionInputError
from ratmotion_ros.core import sample_motions, SCHEMES
from ratmotion_ros.core.constants import GAP_NEIGHBOURS, MAX_POSITION, MAX_QUAT_RATE
from ratmotion_ros.core.constants import MAX_TIME_SPAN, MIN_GAP_RATIO, MIN_TIME_GAP
from scipy.spatial.transform import Rotation

CASES = 4500
BATCHES = 300
SAMPLES = 3
# Interpolation of the keyframes, relative to the largest position; unit quaternions.
POSITION_TOL = 1e-9
UNIT_TOL = 1e-12
P_HAT = np.array([0.3, -0.2, 0.5])
# No warning either (e.g. numpy's overflow or complex-cast warnings).
pytestmark = pytest.mark.filterwarnings('error')


def _magnitude(rng, lo, hi):
    """Return a power of ten, log-uniform in ``[10^lo, 10^hi]``."""
    return 10.0 ** rng.uniform(lo, hi)


def _positions(rng, n):
    kind = rng.integers(12)
    pos = np.cumsum(rng.normal(size=(n, 3)), axis=0)
    if kind == 0:
        pos *= _magnitude(rng, -300, 308)
    elif kind == 1:
        pos *= _magnitude(rng, 140, 160)
    elif kind == 2:
        pos = pos * 1e-12 + rng.choice([0.0, 1e150, -1e12])
    elif kind == 3:
        pos[rng.integers(n)] = rng.choice([np.nan, np.inf, -np.inf, 1e308, -1e308, 5e-324])
    elif kind == 4:
        # At the limit, in magnitude or in relative spread.
        pos = pos / np.max(np.abs(pos)) * MAX_POSITION * rng.choice([1.0, -1.0])
        pos[rng.integers(n)] *= rng.choice([1e-300, 1e-20, 1.0])
    return pos


def _quaternions(rng, n):
    kind = rng.integers(12)
    quat = Rotation.from_rotvec(np.cumsum(rng.normal(0.0, 0.6, (n, 3)), axis=0)).as_quat()
    i = rng.integers(n)
    if kind == 0:
        quat *= _magnitude(rng, -320, 308) * rng.choice([-1.0, 1.0], (n, 1))
    elif kind == 1 and n > 1:
        # Antipodal or half a turn apart, exactly or nearly.
        j = min(i + 1, n - 1) if i < n - 1 else i - 1
        quat[j] = -quat[i] + rng.choice([0.0, 1e-16, 1e-9]) * rng.normal(size=4)
    elif kind == 2 and n > 1:
        j = i + 1 if i < n - 1 else i - 1
        w, x, y, z = quat[i, 3], quat[i, 0], quat[i, 1], quat[i, 2]
        quat[j] = np.array([w, -z, y, -x]) + rng.choice([0.0, 1e-12]) * rng.normal(size=4)
    elif kind == 3:
        quat[i] = rng.choice([0.0, 1e-13, 1e-11, 1e-300]) * rng.normal(size=4)
    elif kind == 4:
        quat[i] = rng.choice([[1e200, 0, 0, 1e200], [0, 0, 0, 1e308], [1e308] * 4,
                              [np.nan, 0, 0, 1], [0, 0, np.inf, 1]])
    elif kind == 5:
        # Constant orientation, or rotation about one axis: degenerate G2 data.
        quat[:] = quat[0] if rng.integers(2) else Rotation.from_rotvec(
            np.outer(np.cumsum(rng.uniform(0.1, 1.0, n)), [0.0, 0.0, 1.0])).as_quat()
    return quat


def _times(rng, n):
    kind = rng.integers(12)
    if kind == 0:
        return None
    gaps = rng.uniform(0.5, 1.5, n - 1)
    if kind == 1:
        gaps *= _magnitude(rng, -40, 40)
    elif kind == 2:
        gaps[rng.integers(n - 1)] *= rng.choice([5e-324, 1e-15, 1e-10, 1e-8, 1e9, 1e300])
    elif kind == 3:
        gaps = 10.0 ** rng.uniform(-12, 12, n - 1)
    elif kind == 4:
        gaps[rng.integers(n - 1)] = rng.choice([0.0, -1.0, np.nan])
    elif kind == 6:
        # At the limits: the gaps near MIN_TIME_GAP or the span near MAX_TIME_SPAN.
        gaps *= rng.choice([MIN_TIME_GAP / gaps.min(), MAX_TIME_SPAN / gaps.sum()])
        gaps *= rng.choice([1.01, 0.99])
    elif kind in (7, 8):
        # One gap short, or one long, near MIN_GAP_RATIO of the gaps around it.
        i = rng.integers(n - 1)
        around = np.sum(gaps[max(i - GAP_NEIGHBOURS, 0):i + GAP_NEIGHBOURS + 1]) - gaps[i]
        if kind == 7 or n == 2:
            gaps[i] = around * MIN_GAP_RATIO * rng.choice([1.01, 0.99])
        else:
            gaps[i] = np.min(gaps[max(i - GAP_NEIGHBOURS, 0):i + GAP_NEIGHBOURS + 1]) / \
                MIN_GAP_RATIO * rng.choice([0.98, 1.02])
    elif kind == 9:
        # Gaps growing geometrically: each window is fine, the motion spans decades.
        gaps = 10.0 ** (np.arange(n - 1) * rng.uniform(0.0, 1.5))
    times = np.concatenate([[0.0], np.cumsum(gaps)])
    if kind == 5:
        times += rng.choice([1.7e9, -1e6, 1e12, 1e300])
    return times


def _near_duplicate(rng, pos, quat):
    """Make two neighbouring keyframes equal, or nearly so."""
    i = rng.integers(len(pos) - 1)
    pos[i + 1] = pos[i] * (1.0 + rng.choice([0.0, 1e-16, 1e-13]))
    quat[i + 1] = quat[i] * rng.choice([1.0, -1.0, 2.0])
    return pos, quat


def _dtype(rng, array):
    """Return the array as given, or in another dtype or container (some invalid)."""
    if array is None:
        return None
    kind = rng.integers(40)
    conversions = {
        0: lambda a: a.tolist(),
        1: lambda a: a.astype(np.float32),
        2: lambda a: np.round(a).astype(np.int64) if np.all(np.abs(a) < 1e15) else a,
        3: lambda a: a.astype(complex),
        4: lambda a: a.astype(object),
        5: lambda a: a != 0.0,
        6: lambda a: a.astype(str),
        # Another memory layout: Fortran order, or every second element of a copy.
        7: lambda a: np.asfortranarray(a) if a.ndim == 2 else np.repeat(a, 2)[::2],
        8: lambda a: np.array(a, dtype='datetime64[ns]') if np.all(np.isfinite(a))
        and np.all(np.abs(a) < 1e15) else a,
    }
    return conversions.get(kind, lambda a: a)(array)


def _motion_input(rng):
    n = int(rng.choice([2, 2, 3, 4, 5, 7, 12, 20]))
    # The generator overflows on purpose (e.g. 1e308 * 10); the core must not warn.
    with np.errstate(over='ignore', invalid='ignore'):
        pos, quat, times = _positions(rng, n), _quaternions(rng, n), _times(rng, n)
        if rng.integers(8) == 0:
            pos, quat = _near_duplicate(rng, pos, quat)
    return pos, quat, times


def _hermite(rng, pos, quat, times):
    """Given derivatives: moderate, huge, or near the limits of ``constants``."""
    with np.errstate(all='ignore'):
        span = np.ptp(_keyframe_times(pos, times))
        norms = np.linalg.norm(quat, axis=1, keepdims=True)
    fields = {}
    for name, width, order, limit in (('T', 3, 1, MAX_POSITION), ('F', 3, 2, MAX_POSITION),
                                      ('U', 4, 1, MAX_QUAT_RATE), ('V', 4, 2, MAX_QUAT_RATE)):
        if rng.integers(2):
            continue
        field = rng.normal(size=(len(pos), width))
        if rng.integers(2):
            field *= _magnitude(rng, -10, 40)
        else:
            with np.errstate(all='ignore'):
                field *= limit / np.max(np.abs(field)) / span ** order * rng.choice([0.99, 1.01])
                if width == 4:
                    field *= norms
        fields[name] = field
    return HermiteData(**fields)


def _check_motion(motion, positions, quat_xyzw, times):
    """Check an accepted motion: finite, through its keyframes, with unit quaternions."""
    keys = _keyframe_times(positions, times)
    # The G1 scheme with inserted keyframes may miss their rotations, and says so.
    missed = [int(k) for w in motion.report.warnings
              for k in re.findall(r'^keyframe (\d+): the G1 motion misses its rotation', w)]
    u, pos, quat = motion.sample(SAMPLES)
    _check_poses(u, pos, quat, keys, positions, quat_xyzw, missed)
    pos_k, quat_k = motion.evaluate(keys)
    _check_poses(keys, pos_k, quat_k, keys, positions, quat_xyzw, missed)
    mid = (motion.knots[:-1] + motion.knots[1:]) / 2.0
    # Each segment's end as well as its start: the monomial form rounds most at t = 1.
    segments = np.arange(len(motion.segments))
    for order in range(4):
        assert np.all(np.isfinite(motion.point(P_HAT, mid, order))), order
        assert np.all(np.isfinite(motion.point_on_segment(P_HAT, segments,
                                                          np.ones(len(segments)), order)))
    assert np.all(np.isfinite(motion.point(np.zeros(3), motion.knots)))


def _keyframe_times(positions, times):
    return np.arange(len(positions), dtype=float) if times is None else \
        np.asarray(times, dtype=float)


def _check_poses(u, pos, quat, keys, positions, quat_xyzw, missed=()):
    """Finite poses at increasing ``u``, unit quaternions, the keyframes at ``keys``."""
    positions = np.asarray(positions, dtype=float)
    quat_xyzw = np.asarray(quat_xyzw, dtype=float)
    assert np.all(np.isfinite(u)) and np.all(np.diff(u) > 0.0)
    assert np.all(np.isfinite(pos)) and np.all(np.isfinite(quat))
    assert np.max(np.abs(np.linalg.norm(quat, axis=1) - 1.0)) <= UNIT_TOL
    rows = np.searchsorted(u, keys)
    assert np.array_equal(u[rows], keys)
    scale = np.max(np.abs(positions))
    assert np.max(np.abs(pos[rows] - positions)) <= POSITION_TOL * scale
    # The keyframe rotations, up to sign: q / |q| without overflow.
    big = np.max(np.abs(quat_xyzw), axis=1, keepdims=True)
    unit = (quat_xyzw / big) / np.linalg.norm(quat_xyzw / big, axis=1, keepdims=True)
    met = np.delete(np.abs(np.sum(quat[rows] * unit, axis=1)), missed)
    assert np.min(met) >= 1.0 - UNIT_TOL


@pytest.mark.parametrize('scheme', SCHEMES)
def test_one_motion_is_rejected_or_finite_and_unit(scheme):
    rng = np.random.default_rng(SCHEMES.index(scheme) + 16)
    accepted = 0
    for case in range(CASES // len(SCHEMES)):
        pos, quat, times = _motion_input(rng)
        options = {}
        if scheme == 'g1' and rng.integers(3) == 0:
            options = {'g1_phi': rng.uniform(0.1, 10.0, 2) * _magnitude(rng, -3, 8),
                       'g1_inserted': rng.choice(['auto', 'keyframes'])}
        if rng.integers(5) == 0:
            options['hermite'] = _hermite(rng, pos, quat, times)
        with np.errstate(over='ignore', invalid='ignore'):
            pos_in, quat_in, times_in = _dtype(rng, pos), _dtype(rng, quat), _dtype(rng, times)
        try:
            motion = interpolate_motion(pos_in, quat_in, times=times_in, scheme=scheme,
                                        **options)
        except MotionInputError:
            continue
        accepted += 1
        try:
            _check_motion(motion, pos_in, quat_in, times_in)
        except AssertionError as exc:
            raise AssertionError(f'case {case}: {exc} {pos_in!r} {quat_in!r} {times_in!r} '
                                 f'{options!r}') from exc
    # The generator reaches both outcomes.
    assert 0.1 * CASES / len(SCHEMES) < accepted < 0.9 * CASES / len(SCHEMES)


def _malformed(rng):
    quat = np.tile([0.0, 0.0, 0.0, 1.0], (2, 1))
    return [None, (), (np.zeros((2, 3)),), 'motion', 3.0, (np.zeros((2, 3)), quat, None, None),
            (np.array(1.0), quat, None), (np.zeros((2, 3)), quat, np.array(0.0))][
        rng.integers(8)]


@pytest.mark.parametrize('scheme', SCHEMES)
def test_many_motions_are_rejected_or_finite_and_unit_entry_by_entry(scheme):
    rng = np.random.default_rng(SCHEMES.index(scheme) + 32)
    for _ in range(BATCHES // len(SCHEMES)):
        entries = []
        for _ in range(int(rng.integers(1, 12))):
            if rng.integers(10) == 0:
                entries.append(_malformed(rng))
                continue
            pos, quat, times = _motion_input(rng)
            with np.errstate(over='ignore', invalid='ignore'):
                entries.append((_dtype(rng, pos), _dtype(rng, quat), _dtype(rng, times)))
        for entry, result in zip(entries, sample_motions(entries, SAMPLES, scheme=scheme)):
            if not (isinstance(entry, tuple) and len(entry) == 3):
                assert isinstance(result, MotionInputError)
                assert str(result).startswith('each entry must be a tuple')
                continue
            if isinstance(result, MotionInputError):
                # The error of the same entry alone.
                with pytest.raises(MotionInputError, match=f'^{re.escape(str(result))}$'):
                    interpolate_motion(entry[0], entry[1], times=entry[2], scheme=scheme)
                continue
            _check_poses(result.u, result.positions, result.quat_xyzw,
                         _keyframe_times(entry[0], entry[2]), entry[0], entry[1])
