"""The suite's own recorded motions: realistic, deterministic, and usable against scipy."""

from dataclasses import astuple

from core_checks import hemisphere_signs
import numpy as np
import pytest
from ratmotion_ros.core import HermiteData, interpolate_motion
from ratmotion_ros.core.estimation.spline import rotation_spline_derivatives, spline_derivatives
from ratmotion_ros.core.maths.quaternion import wxyz_to_xyzw, xyzw_to_wxyz
from recorded_data import held_out_errors, record, scipy_errors
from scipy.spatial.transform import Rotation


def test_same_seed_same_recording_other_seed_other_recording():
    a, b, c = record(3), record(3), record(4)
    for x, y in zip(astuple(a), astuple(b)):
        assert np.array_equal(x, y)
    assert not np.allclose(a.true_positions, c.true_positions)


@pytest.mark.parametrize('rate', [100.0, 200.0])
def test_speeds_and_noise_are_those_asked_for(rate):
    r = record(5, rate=rate, duration=60.0, speed=0.5, angular_speed=1.5)
    dt = 1.0 / rate
    speed = np.linalg.norm(np.diff(r.true_positions, axis=0), axis=1) / dt
    truth = Rotation.from_quat(r.true_quat_xyzw)
    angular = (truth[1:] * truth[:-1].inv()).magnitude() / dt
    assert 0.4 < np.sqrt(np.mean(speed ** 2)) < 0.6
    assert 1.0 < np.sqrt(np.mean(angular ** 2)) < 2.0
    position_noise = r.positions - r.true_positions
    rotation_noise = (Rotation.from_quat(r.quat_xyzw) * truth.inv()).as_rotvec()
    assert np.std(position_noise) == pytest.approx(5e-4, rel=0.05)
    assert np.degrees(np.std(rotation_noise)) == pytest.approx(0.05, rel=0.05)


@pytest.mark.parametrize('spacing', [(0.1, 1.0), (0.2, 0.2)])
def test_keyframes_span_the_recording_at_the_spacing_asked_for(spacing):
    rate = 100.0
    r = record(6, rate=rate, spacing=spacing)
    assert r.key[0] == 0 and r.key[-1] == len(r.times) - 1
    assert np.array_equal(np.union1d(r.key, r.held), np.arange(len(r.times)))
    assert len(np.intersect1d(r.key, r.held)) == 0
    steps = np.diff(r.times[r.key])
    assert np.all(steps[:-1] >= spacing[0] - 1.0 / rate)
    assert np.all(steps[:-1] <= spacing[1] + 1.0 / rate)
    assert steps[-1] >= spacing[0] / 2.0 and steps[-1] <= spacing[1] + spacing[0]
    irregular = np.std(steps[:-1]) > 0.01
    assert irregular == (spacing[0] != spacing[1])


def test_offset_and_planar_variants():
    base = record(7)
    far = record(7, offset=(1e3, -2e3, 5e2))
    assert np.allclose(far.true_positions - base.true_positions, [1e3, -2e3, 5e2], atol=1e-9)
    planar = record(7, planar=True, offset=(0.0, 0.0, 1.5))
    assert np.all(planar.positions[:, 2] == 1.5)
    for quat in (planar.quat_xyzw, planar.true_quat_xyzw):
        assert np.allclose(quat[:, :2], 0.0, atol=1e-15)


def test_held_out_errors_of_the_reference_motion_are_the_noise():
    r = record(8, duration=60.0)
    lookup = {t: i for i, t in enumerate(r.times)}

    def truth(t):
        index = [lookup[x] for x in t]
        return r.true_positions[index], r.true_quat_xyzw[index]

    errors = held_out_errors(r, truth)
    # Distances of isotropic noise: RMS sqrt(3) sigma per point.
    assert errors.position_rmse == pytest.approx(np.sqrt(3.0) * 5e-4, rel=0.05)
    assert errors.rotation_rmse == pytest.approx(np.sqrt(3.0) * np.deg2rad(0.05), rel=0.05)
    assert errors.position_max > errors.position_rmse
    assert errors.rotation_max > errors.rotation_rmse


@pytest.mark.parametrize('seed, rate', [(0, 100.0), (1, 100.0), (2, 200.0)])
def test_c2_scheme_is_close_to_scipy_on_dense_keyframes(seed, rate):
    r = record(seed, rate=rate, spacing=(0.1, 0.3))
    times, positions, quat_xyzw = r.keyframes()
    motion = interpolate_motion(positions, quat_xyzw, times=times, scheme='c2')
    ours, theirs = held_out_errors(r, motion.evaluate), scipy_errors(r)
    assert ours.position_rmse < 1.3 * theirs.position_rmse, (ours, theirs)
    assert ours.rotation_rmse < 1.3 * theirs.rotation_rmse, (ours, theirs)
    # Interpolation, not noise, dominates: both are well above the noise floor.
    assert theirs.position_rmse > np.sqrt(3.0) * 5e-4


def _aligned_wxyz(quat_xyzw):
    quat = xyzw_to_wxyz(quat_xyzw)
    return quat * hemisphere_signs(quat)[:, None]


@pytest.mark.parametrize('seed', [0, 1])
def test_spline_data_are_consistent_for_the_g2_solve_and_quartic_fits_are_not(seed):
    r = record(seed)
    times, positions, quat_xyzw = r.keyframes()
    quat = _aligned_wxyz(quat_xyzw)
    t, f = spline_derivatives(times, positions)
    u, v = rotation_spline_derivatives(times, quat)
    spline = interpolate_motion(positions, wxyz_to_xyzw(quat), times=times,
                                hermite=HermiteData(T=t, F=f, U=wxyz_to_xyzw(u),
                                                    V=wxyz_to_xyzw(v)))
    assert len(spline.report.perturbed_knots) == 0
    phi = spline.segments.phi[spline.segments.fallback_reason == '']
    assert len(phi) > 0.8 * (len(times) - 1)
    assert np.all(np.abs(phi[:, :2] - 1.0) < 0.1) and np.all(np.abs(phi[:, 2:]) < 0.5)
    quartic = interpolate_motion(positions, quat_xyzw, times=times, estimation='quartic')
    assert len(quartic.report.perturbed_knots) > 0.2 * len(times)
    assert np.max(np.abs(quartic.segments.phi[:, 2:])) > 5.0
