"""
The motion on realistic recorded data: scipy's accuracy, translation-equivariant, C2 in time.

Recordings are the suite's own (``recorded_data``): noisy samples at 100-200 Hz, keyframes
every 0.1-1 s, the other samples held out.
"""

from core_checks import BODY_POINTS
import numpy as np
import pytest
from ratmotion_ros.core import HermiteData, interpolate_motion, paper_example
from ratmotion_ros.core.maths.bezier import bezier_on_grid
from ratmotion_ros.core.schemes.g2 import quintic_guard
from ratmotion_ros.core.schemes.g2.time_law import time_law_coefficients, time_law_values
from ratmotion_ros.tools.analysis import continuity_report
from recorded_data import held_out_errors, record, scipy_errors

SHIFT = np.array([1e3, -2e3, 5e2])
CASES = {'100 Hz': {}, '200 Hz': {'rate': 200.0}, 'dense': {'spacing': (0.1, 0.3)},
         'sparse': {'spacing': (0.5, 1.0)}, 'regular': {'spacing': (0.4, 0.4)},
         'planar': {'planar': True}, 'far': {'offset': SHIFT}}


@pytest.mark.parametrize('case', sorted(CASES))
def test_default_is_as_accurate_as_scipy_splines(case):
    for seed in (0, 1):
        r = record(seed, **CASES[case])
        times, positions, quat_xyzw = r.keyframes()
        motion = interpolate_motion(positions, quat_xyzw, times=times)
        ours, theirs = held_out_errors(r, motion.evaluate), scipy_errors(r)
        for field in ('position_rmse', 'rotation_rmse'):
            assert getattr(ours, field) <= 1.15 * getattr(theirs, field), (ours, theirs)
        for field in ('position_max', 'rotation_max'):
            assert getattr(ours, field) <= 1.5 * getattr(theirs, field), (ours, theirs)
        # Noisy keyframes: auto took the spline data for the whole motion.
        assert set(motion.report.estimation) == {'spline'}


@pytest.mark.parametrize('case', ['100 Hz', '200 Hz', 'dense', 'sparse'])
def test_quartic_estimation_stays_near_the_c2_scheme(case):
    for seed in (0, 1, 2):
        r = record(seed, **CASES[case])
        times, positions, quat_xyzw = r.keyframes()
        g2, c2 = (held_out_errors(r, interpolate_motion(
            positions, quat_xyzw, times=times, scheme=scheme, estimation='quartic').evaluate)
            for scheme in ('g2', 'c2'))
        assert g2.position_max <= 5.0 * c2.position_max, (g2, c2)
        assert g2.rotation_max <= 5.0 * c2.rotation_max, (g2, c2)


def _outputs(motion, u):
    """Every output of a motion that a shift of the keyframes must move by the shift."""
    p_hat = BODY_POINTS[1]
    s = np.linspace(0.0, 1.0, 9)
    homogeneous = np.concatenate([bezier_on_grid(ctrl[None], s)[0]
                                  for ctrl in motion.point_bezier(p_hat)])
    positions, quat_xyzw = motion.evaluate(u)
    moved = [positions, motion.sample(5)[1], motion.point(p_hat, u),
             homogeneous[:, :3] / homogeneous[:, 3:]]
    fixed = [quat_xyzw] + [motion.point(p_hat, u, order) for order in (1, 2, 3)]
    fixed += list(motion.velocity(u)) + list(motion.acceleration(u))
    return moved, fixed


def _assert_shifted(motion, shifted, u):
    (moved, fixed), (moved_s, fixed_s) = _outputs(motion, u), _outputs(shifted, u)
    for a, b in zip(moved, moved_s):
        assert np.max(np.abs(b - a - SHIFT)) < 1e-6
    for a, b in zip(fixed, fixed_s):
        assert np.max(np.abs(b - a)) < 1e-6 * max(1.0, np.max(np.abs(a)))


@pytest.mark.parametrize('estimation', ['quartic', 'spline'])
@pytest.mark.parametrize('scheme', ['g2', 'c2', 'g1'])
def test_translation_equivariance(scheme, estimation):
    r = record(0, spacing=(0.1, 0.5))
    times, positions, quat_xyzw = r.keyframes()
    motion, shifted = (interpolate_motion(c, quat_xyzw, times=times, scheme=scheme,
                                          estimation=estimation)
                       for c in (positions, positions + SHIFT))
    assert np.array_equal(motion.segments.fallback_reason, shifted.segments.fallback_reason)
    _assert_shifted(motion, shifted, r.times)


@pytest.mark.parametrize('scheme', ['g2', 'c2', 'g1'])
def test_translation_equivariance_with_exact_data(scheme):
    times, c, q, herm = paper_example.keyframes(0.5)
    motion, shifted = (interpolate_motion(x, q, times=times, hermite=herm, scheme=scheme)
                       for x in (c, c + SHIFT))
    _assert_shifted(motion, shifted, np.linspace(0.0, 8.0, 301))
    degrees = [len(ctrl) - 1 for ctrl in shifted.point_bezier(BODY_POINTS[1])]
    assert degrees == list(shifted.segments.degree)


def _relative_jumps(motion):
    """Largest relative jump of the body points' first and second derivatives at the knots."""
    report = continuity_report(motion, BODY_POINTS)
    out = []
    for order, jump in ((1, report.velocity_jump), (2, report.acceleration_jump)):
        knots = report.knots
        size = np.stack([np.linalg.norm(motion.point_on_segment(p, knots, np.zeros(len(knots)),
                                                                order), axis=1)
                         for p in BODY_POINTS])
        out.append(np.max(jump / np.maximum(size, 1e-3 * np.median(size))))
    return out


@pytest.mark.parametrize('estimation', ['auto', 'quartic'])
def test_c2_in_time_at_interior_knots(estimation):
    for case in ('100 Hz', 'dense'):
        r = record(1, **CASES[case])
        times, positions, quat_xyzw = r.keyframes()
        motion = interpolate_motion(positions, quat_xyzw, times=times, estimation=estimation)
        assert max(_relative_jumps(motion)) < 1e-6
        if estimation == 'quartic':
            # Without the time law, the solved reparameterizations make the velocity jump.
            raw = interpolate_motion(positions, quat_xyzw, times=times, estimation=estimation,
                                     time_law=False)
            assert min(_relative_jumps(raw)) > 1e-2


def test_quartic_data_fall_back_where_the_time_law_is_not_monotone():
    r = record(0, spacing=(0.1, 0.3))
    times, positions, quat_xyzw = r.keyframes()
    motion = interpolate_motion(positions, quat_xyzw, times=times, estimation='quartic')
    reason = motion.segments.fallback_reason
    assert {'time_law', 'shape'} <= set(reason)
    assert set(motion.segments.scheme[reason != '']) == {'c2_fallback'}
    assert set(motion.segments.degree[reason != '']) == {10}
    assert np.array_equal(motion.report.fallback_segments, np.flatnonzero(reason != ''))


def test_time_law_keeps_the_geometry():
    r = record(2)
    times, positions, quat_xyzw = r.keyframes()
    timed, raw = (interpolate_motion(positions, quat_xyzw, times=times, estimation='quartic',
                                     time_law=law) for law in (True, False))
    assert timed.time_law and not raw.time_law
    for a, b in zip(timed.point_bezier(BODY_POINTS[2]), raw.point_bezier(BODY_POINTS[2])):
        assert np.array_equal(a, b)
    # The same poses at every knot; in between, the same curve at other parameters.
    for a, b in zip(timed.evaluate(times), raw.evaluate(times)):
        assert np.allclose(a, b, rtol=0.0, atol=1e-12)
    g2 = np.flatnonzero(timed.segments.scheme == 'g2')
    assert np.max(np.abs(timed.segments.phi[g2, :2] - 1.0)) > 0.1
    s = np.linspace(0.0, 1.0, 11)
    seg = np.repeat(g2, len(s))
    psi = np.array([_psi(timed.segments.phi[i], s) for i in g2]).ravel()
    assert np.allclose(timed.point_on_segment(BODY_POINTS[2], seg, np.tile(s, len(g2))),
                       raw.point_on_segment(BODY_POINTS[2], seg, np.clip(psi, 0.0, 1.0)),
                       rtol=0.0, atol=1e-12)


def _psi(phi, s):
    """Return the time law of a segment, ``phi = (phi_0', phi_1', phi_0'', phi_1'')``, at ``s``."""
    coeffs = time_law_coefficients(phi[None, :2], phi[None, 2:])
    return time_law_values(coeffs, np.zeros(len(s), dtype=int), s)[0]


def test_given_data_are_reported_as_given():
    times, c, q, herm = paper_example.keyframes(0.5)
    motion = interpolate_motion(c, q, times=times, hermite=herm, estimation='spline')
    assert set(motion.report.estimation) == {'given'}
    partial = interpolate_motion(c, q, times=times, hermite=HermiteData(T=herm.T, F=herm.F),
                                 estimation='spline')
    assert set(partial.report.estimation) == {'spline'}
    assert len(partial.report.estimation) == len(times)


def test_quintic_guard_catches_what_the_rotation_guard_does_not(monkeypatch):
    r = record(0)
    times, positions, quat_xyzw = r.keyframes()

    def shape_segments():
        motion = interpolate_motion(positions, quat_xyzw, times=times, estimation='quartic')
        return set(motion.report.shape_guard_segments.tolist())

    guarded = shape_segments()
    monkeypatch.setattr(quintic_guard, 'TRANSLATION_BOUND', np.inf)
    monkeypatch.setattr(quintic_guard, 'ROTATION_BOUND', np.inf)
    rotation_only = shape_segments()
    assert rotation_only < guarded
