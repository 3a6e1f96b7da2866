"""
Pauses: consecutive keyframes of one pose are a robot standing still, not an error.

The motion holds the pose, is C2 in time around it (zero velocity and acceleration at the knots
bounding it), does not overshoot near it, and is the same in the batched entry points.
"""

from core_checks import BODY_POINTS
import numpy as np
import pytest
from ratmotion_ros.core import HermiteData, interpolate_motion, interpolate_motions
from ratmotion_ros.core import sample_motions
from ratmotion_ros.core.constants import PAUSE_DOT
from ratmotion_ros.core.estimation.pauses import H1, MAX_ACROSS, without_overshoot
from ratmotion_ros.core.estimation.spline import rotation_spline_derivatives
from ratmotion_ros.core.estimation.spline import spline_derivatives
from ratmotion_ros.core.validation import validate_entries, validate_motion
from recorded_data import held_out_errors, Recording, scipy_errors
from scipy.interpolate import CubicSpline
from scipy.spatial.transform import Rotation

ESTIMATIONS = ('auto', 'quartic', 'spline')


def _walk(n, seed=0, step=0.4):
    """Return ``n`` keyframes of a random walk in position and rotation vector, and times."""
    rng = np.random.default_rng(seed)
    positions = np.cumsum(rng.normal(0.0, step, (n, 3)), axis=0)
    rotations = Rotation.from_rotvec(np.cumsum(rng.normal(0.0, step, (n, 3)), axis=0))
    return positions, rotations.as_quat(), np.cumsum(rng.uniform(0.5, 1.5, n))


def _paused(positions, quat_xyzw, times, at, extra=1):
    """Repeat keyframe ``at`` ``extra`` more times (``-q`` every second time), 1 s apart."""
    rows = np.r_[np.arange(at + 1), np.full(extra, at), np.arange(at + 1, len(positions))]
    quat = quat_xyzw[rows] * np.where(np.arange(len(rows)) % 2, -1.0, 1.0)[:, None]
    gaps = np.diff(times)
    times = np.concatenate([[times[0]], times[0] + np.cumsum(
        np.r_[gaps[:at], np.ones(extra), gaps[at:]])])
    return positions[rows], quat, times


def _still(motion, lo, hi, count=101, atol=0.0):
    """
    Check that the poses over ``[lo, hi]`` all equal the first; return their parameters.

    Positions exactly or to ``atol``, rotations to rounding and sign.
    """
    u = np.linspace(lo, hi, count)
    positions, quat = motion.evaluate(u)
    assert np.max(np.abs(positions - positions[0])) <= atol
    assert np.min(np.abs(quat @ quat[0])) >= 1.0 - 1e-15
    return u


def test_identical_keyframes_are_pauses_q_and_minus_q_alike():
    positions, quat, times = _walk(6)
    positions[3], quat[3] = positions[2], -3.0 * quat[2]
    positions[5], quat[5] = positions[4], quat[4]
    valid = validate_motion(positions, quat, times, 'g2')
    assert valid.keyframes.pause.tolist() == [False, False, True, False, True]
    (keyframes,) = validate_entries([(positions, quat, times)], 'g2')
    assert np.array_equal(keyframes.pause, valid.keyframes.pause)


def test_nearly_identical_keyframes_are_no_pause():
    positions, quat, times = _walk(4)
    # One ulp apart in position, or rotations at the pause tolerance.
    positions[2], quat[2] = np.nextafter(positions[1], np.inf), quat[1]
    assert not validate_motion(positions, quat, times, 'g2').keyframes.pause.any()
    angle = 2.0 * np.arccos(PAUSE_DOT) * 1.5
    positions[2] = positions[1]
    quat[2] = (Rotation.from_quat(quat[1]) * Rotation.from_rotvec([0.0, 0.0, angle])).as_quat()
    assert not validate_motion(positions, quat, times, 'g2').keyframes.pause.any()
    motion = interpolate_motion(positions, quat, times=times)
    assert np.all(np.isfinite(motion.sample(8)[1]))


@pytest.mark.parametrize('estimation', ESTIMATIONS)
@pytest.mark.parametrize('scheme', ['g2', 'c2', 'g1'])
def test_a_pause_holds_the_pose_with_zero_data_at_its_knots(scheme, estimation):
    positions, quat, times = _paused(*_walk(9, seed=1), at=4, extra=2)
    motion = interpolate_motion(positions, quat, times=times, scheme=scheme,
                                estimation=estimation)
    # The G1 scheme's inserted points hold the pose to rounding only.
    atol = 1e-15 * np.max(np.abs(positions)) if scheme == 'g1' else 0.0
    assert np.max(np.abs(motion.evaluate(times[4:7])[0] - positions[4:7])) <= atol
    _still(motion, times[4], times[6], atol=atol)
    _, sampled, sampled_quat = motion.sample(7)
    pieces = len(motion.segments) // (len(times) - 1)
    held = slice(4 * 7 * pieces, 6 * 7 * pieces + 1)
    assert np.max(np.abs(sampled[held] - positions[4])) <= atol
    assert np.min(np.abs(sampled_quat[held] @ sampled_quat[held][0])) >= 1.0 - 1e-15
    if scheme == 'g1':
        return
    data = motion.knot_data
    for field in (data.dc, data.ddc, data.dq, data.ddq):
        assert np.all(field[4:7] == 0.0)
        # Away from the pause, the estimates of the moving runs.
        assert np.all(np.any(field[[0, 1, 2, 8]] != 0.0, axis=1))
    reason = motion.segments.fallback_reason
    if scheme == 'g2':
        # The pauses and the segments coming to rest or starting from it.
        assert list(np.flatnonzero(reason == 'pause')) == [3, 4, 5, 6]
        assert set(motion.segments.scheme[3:7]) == {'c2_fallback'}
        assert set(np.flatnonzero(reason == 'pause')) <= set(motion.report.fallback_segments)
    else:
        assert set(reason) == {''}


@pytest.mark.parametrize('scheme', ['g2', 'c2', 'g1'])
def test_approach_at_constant_speed_then_stop_is_monotone(scheme):
    # Straight line at 1 m/s and 0.3 rad/s about a fixed axis, stopping at keyframe 5 for
    # three keyframes, then on again.
    x = np.array([0.0, 1.0, 2.0, 3.0, 4.0, 5.0, 5.0, 5.0, 5.0, 6.0, 7.0, 8.0])
    direction = np.array([1.0, 0.3, -0.2])
    axis = np.array([0.2, -0.4, 1.0]) / np.linalg.norm([0.2, -0.4, 1.0])
    positions = x[:, None] * direction
    quat = Rotation.from_rotvec(0.3 * x[:, None] * axis).as_quat()
    for estimation in ESTIMATIONS:
        motion = interpolate_motion(positions, quat, scheme=scheme, estimation=estimation)
        u, sampled, sampled_quat = motion.sample(64)
        along = sampled @ direction / (direction @ direction)
        # Monotone to rounding, on the line.
        assert np.all(np.diff(along) >= -1e-14)
        assert np.max(np.abs(sampled - along[:, None] * direction)) < 1e-12
        angle = np.abs(Rotation.from_quat(sampled_quat).as_rotvec() @ axis)
        assert np.all(np.diff(angle) >= -1e-14)
        atol = 1e-14 if scheme == 'g1' else 0.0
        assert np.max(np.abs(sampled[(u >= 5.0) & (u <= 8.0)] - positions[5])) <= atol


@pytest.mark.parametrize('scheme', ['g2', 'c2'])
def test_pauses_at_both_ends_and_runs_of_pauses_are_c2_in_time(scheme):
    positions, quat, times = _walk(7, seed=2)
    positions, quat, times = _paused(positions, quat, times, at=0, extra=2)
    positions, quat, times = _paused(positions, quat, times, at=5, extra=3)
    positions, quat, times = _paused(positions, quat, times, at=len(times) - 1)
    pause = validate_motion(positions, quat, times, scheme).keyframes.pause
    assert np.flatnonzero(pause).tolist() == [0, 1, 5, 6, 7, 11]
    motion = interpolate_motion(positions, quat, times=times, scheme=scheme)
    for seg in np.flatnonzero(pause):
        u = _still(motion, times[seg], times[seg + 1])
        kinematics = motion.kinematics(u)
        for name in ('velocity', 'angular_velocity', 'acceleration', 'angular_acceleration'):
            assert np.max(np.abs(getattr(kinematics, name))) <= 1e-13, name
    _assert_c2_in_time(motion)


def _assert_c2_in_time(motion, tolerance=1e-9):
    """One-sided velocity and acceleration of body points agree at every interior knot."""
    seg = np.arange(1, len(motion.segments))
    for p_hat in BODY_POINTS:
        for order in (1, 2):
            left = motion.point_on_segment(p_hat, seg - 1, np.ones(len(seg)), order)
            right = motion.point_on_segment(p_hat, seg, np.zeros(len(seg)), order)
            scale = max(np.max(np.abs(right)), 1.0)
            assert np.max(np.abs(left - right)) <= tolerance * scale, (p_hat, order)


def test_a_motion_of_one_pose_is_constant():
    quat = np.tile([0.1, -0.2, 0.3, 0.9], (4, 1))
    quat[2] *= -1.0
    positions = np.tile([1.0, 2.0, 3.0], (4, 1))
    for scheme in ('g2', 'c2', 'g1'):
        for estimation in ESTIMATIONS:
            motion = interpolate_motion(positions, quat, times=[0.0, 1.0, 2.5, 3.0],
                                        scheme=scheme, estimation=estimation)
            atol = 1e-15 * np.max(np.abs(positions)) if scheme == 'g1' else 0.0
            u = _still(motion, 0.0, 3.0, atol=atol)
            assert np.max(np.abs(motion.evaluate(u)[0] - positions[0])) <= atol
            v, omega = motion.velocity(u)
            assert np.max(np.abs(v)) <= atol and np.max(np.abs(omega)) <= 1e-13
    (sampled,) = sample_motions([(positions, quat, None)], 3)
    assert np.array_equal(sampled.positions, np.tile(positions[0], (10, 1)))


def test_given_hermite_data_override_the_zero_data():
    positions, quat, times = _paused(*_walk(6, seed=3), at=2)
    given = np.zeros((len(times), 3))
    given[2:4] = [0.5, 0.0, 0.0]
    motion = interpolate_motion(positions, quat, times=times, hermite=HermiteData(T=given))
    assert np.array_equal(motion.knot_data.dc, given)
    assert np.all(motion.knot_data.dq[2:4] == 0.0)
    # The given velocities move the body off the pose and back.
    moved, _ = motion.evaluate([(times[2] + times[3]) / 2.0])
    assert moved[0, 0] != positions[2, 0]


@pytest.mark.parametrize('scheme', ['g2', 'c2', 'g1'])
def test_batched_motions_with_pauses_equal_each_motion(scheme):
    plain = _walk(8, seed=4)
    entries = [plain, _paused(*_walk(8, seed=5), at=3, extra=2),
               _paused(*_walk(5, seed=6), at=0), _paused(*_walk(5, seed=7), at=4),
               (np.zeros((3, 3)), np.tile([0.0, 0.0, 0.0, 1.0], (3, 1)), None), plain]
    for estimation in ESTIMATIONS:
        motions = interpolate_motions(entries, scheme=scheme, estimation=estimation)
        sampled = sample_motions(entries, 5, scheme=scheme, estimation=estimation)
        for (positions, quat, times), motion, samples in zip(entries, motions, sampled):
            single = interpolate_motion(positions, quat, times=times, scheme=scheme,
                                        estimation=estimation)
            for name in ('knots', 'c', 'dc', 'ddc', 'q', 'dq', 'ddq'):
                assert np.array_equal(getattr(motion.knot_data, name),
                                      getattr(single.knot_data, name), equal_nan=True), name
            assert np.array_equal(motion.segments.fallback_reason,
                                  single.segments.fallback_reason)
            assert np.array_equal(samples.report.fallback_segments,
                                  single.report.fallback_segments)
            assert np.array_equal(samples.report.estimation, single.report.estimation)
            u, single_positions, single_quat = single.sample(5)
            for batch in (motion.sample(5), (samples.u, samples.positions, samples.quat_xyzw)):
                assert np.array_equal(batch[0], u)
                assert np.allclose(batch[1], single_positions, rtol=0.0, atol=1e-11)
                assert np.allclose(batch[2], single_quat, rtol=0.0, atol=1e-12)


@pytest.mark.parametrize('clamped', [(True, False), (False, True), (True, True)])
def test_spline_ends_at_rest_are_clamped_as_scipy_does(clamped):
    rng = np.random.default_rng(10)
    knots = np.cumsum(rng.uniform(0.1, 1.0, 7))
    values = rng.normal(size=(7, 3))
    first, second = spline_derivatives(knots, values, np.array([0]), np.array([clamped]))
    zero = (1, np.zeros(3))
    spline = CubicSpline(knots, values, bc_type=tuple(zero if c else 'not-a-knot'
                                                      for c in clamped))
    assert np.allclose(first, spline(knots, 1), rtol=0.0, atol=1e-12)
    assert np.allclose(second, spline(knots, 2), rtol=0.0, atol=1e-11)
    quat = Rotation.from_rotvec(rng.normal(0.0, 0.3, (7, 3))).as_quat()[:, [3, 0, 1, 2]]
    quat *= np.sign(quat[:, :1])
    u, _ = rotation_spline_derivatives(knots, quat, np.array([0]), clamped=np.array([clamped]))
    assert np.all(u[[0, -1]][np.array(clamped)] == 0.0)


def _quintic_towards_rest(m, a):
    """Sample the quintic from 0 (slope m, second derivative a) to 1 at rest, on a grid."""
    rhs = np.array([1.0 - m - a / 2.0, -m - a, -a])
    c3, c4, c5 = np.linalg.solve([[1.0, 1.0, 1.0], [3.0, 4.0, 5.0], [6.0, 12.0, 20.0]], rhs)
    t = np.linspace(0.0, 1.0, 2001)
    return m * t + a * t ** 2 / 2.0 + c3 * t ** 3 + c4 * t ** 4 + c5 * t ** 5


def test_the_limit_keeps_quintics_towards_rest_monotone_and_is_the_largest():
    rng = np.random.default_rng(9)
    scaled = 0
    for m, a in rng.normal(0.0, 4.0, (400, 2)):
        first, second = np.array([[m], [0.0]]), np.array([[a], [0.0]])
        without_overshoot(np.array([0.0, 1.0]), np.array([[0.0], [1.0]]), first, second,
                          np.array([False, True]), np.array([True]))
        scale = first[0, 0] / m
        assert 0.0 <= scale <= 1.0 and second[0, 0] == pytest.approx(scale * a, rel=1e-12)
        assert np.all(np.diff(_quintic_towards_rest(scale * m, scale * a)) >= -1e-15)
        if 0.0 < scale < 1.0:
            scaled += 1
            larger = _quintic_towards_rest(1.01 * scale * m, 1.01 * scale * a)
            assert np.min(np.diff(larger)) < 0.0
    assert scaled > 50


def test_a_knot_brought_to_rest_limits_its_other_segment():
    # Knot 1 moves away from the pause before it: brought to rest, then knot 2 is limited
    # against it.
    knots = np.array([0.0, 1.0, 2.0])
    values = np.array([[0.0], [1.0], [1.1]])
    first, second = np.array([[0.0], [-1.0], [5.0]]), np.array([[0.0], [0.0], [0.0]])
    without_overshoot(knots, values, first, second, np.array([True, False, False]),
                      np.array([True, True]))
    assert first[1, 0] == 0.0
    # From rest at knot 1 to knot 2 over a chord of 0.1, slope 5 is m = 50; with a = 0 the
    # largest monotone m is 2.5 (g(1) = 30 - 12 m), slope 0.25.
    assert first[2, 0] == pytest.approx(0.25, rel=1e-12)


def test_the_limit_bounds_the_distance_from_the_chord():
    # Towards rest along x over 0.1, with a velocity across it: scaled to the bound.
    values = np.array([[0.0, 0.0], [0.1, 0.0]])
    first, second = np.array([[0.1, 2.0], [0.0, 0.0]]), np.zeros((2, 2))
    without_overshoot(np.array([0.0, 1.0]), values, first, second, np.array([False, True]),
                      np.array([True]))
    scale = MAX_ACROSS * 0.1 / (H1 * 2.0)
    assert first[0] == pytest.approx([0.1 * scale, 2.0 * scale], rel=1e-12)
    # Equal keyframes next to a knot at rest: the moving knot comes to rest too.
    first, second = np.array([[0.1, 2.0], [0.0, 0.0]]), np.ones((2, 2))
    without_overshoot(np.array([0.0, 1.0]), np.zeros((2, 2)), first, second,
                      np.array([False, True]), np.array([True]))
    assert np.all(first == 0.0) and np.all(second[0] == 0.0)


def test_a_keyframe_moving_away_from_a_pause_comes_to_rest_and_is_reported():
    # Forward at 1 m/s, then 5 cm back to the pose where the robot stands still.
    x = np.array([0.0, 1.0, 2.0, 3.0, 2.95, 2.95, 2.95])
    positions = x[:, None] * np.array([1.0, 0.0, 0.0])
    quat = np.tile([0.0, 0.0, 0.0, 1.0], (len(x), 1))
    motion = interpolate_motion(positions, quat, estimation='spline')
    assert np.all(motion.knot_data.dc[3:] == 0.0) and np.any(motion.knot_data.dc[2] != 0.0)
    assert list(motion.segments.fallback_reason[2:]) == ['pause'] * 4
    _, sampled, _ = motion.sample(64)
    # Between consecutive keyframes, the body moves one way only.
    for i in range(len(x) - 1):
        piece = sampled[64 * i:64 * (i + 1) + 1, 0]
        assert np.all(np.diff(piece) * np.sign(x[i + 1] - x[i]) >= -1e-15), i


def _standstill_recording(seed, rate=100.0, duration=12.0, spacing=(0.1, 0.5)):
    """
    Record a smooth motion that slows down, stands still for 2 s and moves on, with noise.

    The reference is a sum of sinusoids in position and rotation vector, taken at a time
    ``tau(t)`` whose rate falls smoothly from 1 to 0 over 0.6 s and back after the
    standstill. Samples while moving get 0.5 mm and 0.05 degree noise; the held samples are
    the same pose exactly. Keyframes every ``spacing`` seconds, first and last included.
    """
    rng = np.random.default_rng(seed)
    times = np.arange(int(duration * rate) + 1) / rate
    stop, hold, ramp = duration / 2.0 - 1.0, 2.0, 0.6

    def slowing(x):
        # Integral of the rate 1 - S(x), S the quintic smoothstep, over [0, x].
        x = np.clip(x, 0.0, 1.0)
        return x - (2.5 * x ** 4 - 3.0 * x ** 5 + x ** 6)

    start, end = stop - ramp, stop + hold
    tau = np.where(times < start, times, start + ramp * slowing((times - start) / ramp))
    # After the standstill the rate rises again as 1 - (1 - S) = S, then stays 1.
    rising = np.clip((times - end) / ramp, 0.0, 1.0)
    after = (start + ramp * slowing(1.0) + ramp * (rising - slowing(rising))
             + np.maximum(times - end - ramp, 0.0))
    tau = np.where(times <= end, tau, after)

    def sinusoids(scale):
        omega = 2.0 * np.pi * rng.uniform(0.05, 0.3, (3, 3))
        phase = rng.uniform(0.0, 2.0 * np.pi, (3, 3))
        amplitude = rng.uniform(0.5, 1.0, (3, 3)) / omega * scale
        return np.sum(amplitude * np.sin(omega * tau[:, None, None] + phase), axis=1)

    held = (times >= stop) & (times <= end)
    positions = sinusoids(0.5) + np.where(held[:, None], 0.0,
                                          rng.normal(0.0, 5e-4, (len(times), 3)))
    noise = np.where(held[:, None], 0.0, rng.normal(0.0, np.deg2rad(0.05), (len(times), 3)))
    quat = (Rotation.from_rotvec(noise) * Rotation.from_rotvec(sinusoids(1.5))).as_quat()
    positions[held], quat[held] = positions[held][0], quat[held][0]
    stamps = np.cumsum(np.r_[0.0, rng.uniform(*spacing, int(duration / spacing[0]) + 2)])
    key = np.unique(np.round(stamps[stamps < duration] * rate).astype(int))
    key = np.append(key[key < len(times) - 1 - spacing[0] * rate / 2.0], len(times) - 1)
    # Held out: the samples within 1.5 s of the standstill, where it makes a difference.
    near = np.abs(np.clip(times, stop, end) - times) < 1.5
    return Recording(times=times, positions=positions, quat_xyzw=quat, true_positions=None,
                     true_quat_xyzw=None, key=key,
                     held=np.setdiff1d(np.flatnonzero(near & ~held), key)), (stop, end)


@pytest.mark.parametrize('estimation', ESTIMATIONS)
def test_a_recorded_standstill_is_held_without_overshoot_and_c2_in_time(estimation):
    paused = 0
    for seed in range(6):
        recording, (stop, end) = _standstill_recording(seed)
        times, positions, quat = recording.keyframes()
        motion = interpolate_motion(positions, quat, times=times, estimation=estimation)
        pause = validate_motion(positions, quat, times, 'g2').keyframes.pause
        paused += pause.sum()
        assert np.all(pause == ((times[:-1] >= stop) & (times[1:] <= end)))
        for seg in np.flatnonzero(pause):
            u = _still(motion, times[seg], times[seg + 1])
            v, omega = motion.velocity(u)
            # The rotation's rate from the monomial form of a constant: rounding.
            assert np.max(np.abs(v)) == 0.0 and np.max(np.abs(omega)) <= 1e-12
        # Next to the standstill the body moves monotonically along the chord between the
        # keyframes (up to the weight |q|^2 of the rational motion): it neither passes the
        # pose at rest nor backs away from it.
        seg = np.flatnonzero((np.r_[pause[1:], False] | np.r_[False, pause[:-1]]) & ~pause)
        for s in seg:
            sampled, _ = motion.evaluate(np.linspace(times[s], times[s + 1], 401))
            chord = positions[s + 1] - positions[s]
            along = (sampled - positions[s]) @ chord / (chord @ chord)
            assert np.all(np.diff(along) >= -1e-4), (seed, s)
            assert -2e-3 <= np.min(along) and np.max(along) <= 1.0 + 2e-3, (seed, s)
            # Nor does it stray from the chord (by noise at low speed) more than allowed.
            across = np.linalg.norm(sampled - positions[s] - along[:, None] * chord, axis=1)
            assert np.max(across) <= (MAX_ACROSS + 2e-3) * np.linalg.norm(chord), (seed, s)
        _assert_c2_in_time(motion, 1e-6)
        if estimation != 'quartic':
            # Near the standstill, about as accurate as scipy's splines, which overshoot
            # there; the limits next to the pause cost some of the rotation's accuracy.
            ours, theirs = held_out_errors(recording, motion.evaluate), scipy_errors(recording)
            for field, rmse, largest in (('position', 1.15, 1.5), ('rotation', 1.25, 2.0)):
                assert getattr(ours, field + '_rmse') <= rmse * getattr(theirs, field + '_rmse')
                assert getattr(ours, field + '_max') <= largest * getattr(theirs, field + '_max')
    assert paused >= 30
