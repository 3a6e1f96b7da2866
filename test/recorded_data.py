"""
Realistic recorded motions that the suite makes itself, and held-out errors of interpolants.

A smooth reference motion (sums of sinusoids in position and rotation vector) is sampled at
the rate of motion capture or VIO ground truth with noise like theirs; keyframes are taken
every ``spacing`` seconds, the other samples are held out and compared at their stamps.
Seeded and deterministic.
"""

from dataclasses import dataclass

import numpy as np
from scipy.interpolate import CubicSpline
from scipy.spatial.transform import Rotation, RotationSpline

# Sinusoid terms per axis, and their frequency range (Hz), of the reference motion.
TERMS = 3
POSITION_HZ = (0.05, 0.3)
ROTATION_HZ = (0.05, 0.3)


@dataclass(frozen=True)
class Recording:
    """
    Noisy samples of a reference motion, split into keyframes and held-out samples.

    Attributes
    ----------
    times : ndarray, shape (M,)
        Sample stamps (s).
    positions, quat_xyzw : ndarray, shape (M, 3), (M, 4)
        Noisy samples.
    true_positions, true_quat_xyzw : ndarray, shape (M, 3), (M, 4)
        The reference motion at the stamps, without noise.
    key : ndarray of int, shape (K,)
        Samples used as keyframes (the first and the last among them).
    held : ndarray of int, shape (M - K,)
        All other samples.

    """

    times: np.ndarray
    positions: np.ndarray
    quat_xyzw: np.ndarray
    true_positions: np.ndarray
    true_quat_xyzw: np.ndarray
    key: np.ndarray
    held: np.ndarray

    def keyframes(self):
        """Return ``(times (K,), positions (K, 3), quat_xyzw (K, 4))`` of the keyframes."""
        return self.times[self.key], self.positions[self.key], self.quat_xyzw[self.key]


@dataclass(frozen=True)
class HeldOutErrors:
    """Position (m) and rotation (rad) errors at the held-out samples: RMS and largest."""

    position_rmse: float
    position_max: float
    rotation_rmse: float
    rotation_max: float


def _sinusoids(rng, n_axes, hz, rms_rate, times):
    """Sum of ``TERMS`` sinusoids per axis whose rate has RMS ``rms_rate``; value and rate."""
    omega = 2.0 * np.pi * rng.uniform(*hz, (TERMS, n_axes))
    phase = rng.uniform(0.0, 2.0 * np.pi, (TERMS, n_axes))
    amplitude = rng.uniform(0.5, 1.0, (TERMS, n_axes)) / omega
    # The rate of a sum of sinusoids of distinct frequencies has mean square sum(A^2 w^2) / 2.
    amplitude *= rms_rate / np.sqrt(np.sum((amplitude * omega) ** 2) / 2.0)
    arg = omega[None] * times[:, None, None] + phase[None]
    return np.sum(amplitude * np.sin(arg), axis=1)


def record(seed=0, *, duration=20.0, rate=100.0, spacing=(0.1, 1.0), speed=0.5,
           angular_speed=1.5, position_noise=5e-4, rotation_noise_deg=0.05,
           offset=(0.0, 0.0, 0.0), planar=False):
    """
    Sample a smooth reference motion with motion-capture noise; choose keyframes.

    Parameters
    ----------
    seed : int
        Seed of the motion, the noise and the keyframe spacing.
    duration : float
        Length of the recording (s).
    rate : float
        Sample rate (Hz).
    spacing : tuple of float
        ``(shortest, longest)`` time between keyframes (s), drawn uniformly per step
        (equal bounds give regular keyframes), then rounded to samples.
    speed, angular_speed : float
        RMS speed (m/s) of the origin and RMS rate (rad/s) of the rotation vector.
    position_noise : float
        Standard deviation (m) of the noise on each position coordinate.
    rotation_noise_deg : float
        Standard deviation (degrees) of each component of a small noise rotation vector.
    offset : array_like, shape (3,)
        Added to every position (far from the origin like odometry, e.g. (1e3, -2e3, 5e2)).
    planar : bool
        Motion in a horizontal plane with rotation about z only (ground robots).

    Returns
    -------
    Recording

    """
    rng = np.random.default_rng(seed)
    times = np.arange(int(round(duration * rate)) + 1) / rate
    n_pos = 2 if planar else 3
    positions = np.zeros((len(times), 3))
    positions[:, :n_pos] = _sinusoids(rng, n_pos, POSITION_HZ, speed, times)
    positions += np.asarray(offset, dtype=float)
    rotvec = np.zeros((len(times), 3))
    if planar:
        rotvec[:, 2:] = _sinusoids(rng, 1, ROTATION_HZ, angular_speed, times)
    else:
        rotvec += _sinusoids(rng, 3, ROTATION_HZ, angular_speed, times)
    truth = Rotation.from_rotvec(rotvec)
    noisy_positions = positions + rng.normal(0.0, position_noise, positions.shape)
    noise = rng.normal(0.0, np.deg2rad(rotation_noise_deg), (len(times), 3))
    if planar:
        noisy_positions[:, 2] = positions[:, 2]
        noise[:, :2] = 0.0
    noisy = Rotation.from_rotvec(noise) * truth
    steps = rng.uniform(*spacing, int(duration / spacing[0]) + 2)
    stamps = np.cumsum(np.concatenate([[0.0], steps]))
    key = np.unique(np.round(stamps[stamps < duration] * rate).astype(int))
    # The last sample ends the last keyframe interval; no interval shorter than half the
    # shortest spacing next to it.
    last = len(times) - 1
    key = np.append(key[key < last - spacing[0] * rate / 2.0], last)
    held = np.setdiff1d(np.arange(len(times)), key)
    return Recording(times=times, positions=noisy_positions, quat_xyzw=noisy.as_quat(),
                     true_positions=positions, true_quat_xyzw=truth.as_quat(), key=key,
                     held=held)


def held_out_errors(recording, evaluate):
    """
    Errors of an interpolant at the held-out samples, against the noisy samples.

    Parameters
    ----------
    recording : Recording
        Its held-out samples are compared.
    evaluate : callable
        ``evaluate(t (M,)) -> (positions (M, 3), quat_xyzw (M, 4))``, e.g.
        ``SplineMotion.evaluate``.

    Returns
    -------
    HeldOutErrors

    """
    t = recording.times[recording.held]
    positions, quat_xyzw = evaluate(t)
    distance = np.linalg.norm(positions - recording.positions[recording.held], axis=1)
    angle = (Rotation.from_quat(quat_xyzw)
             * Rotation.from_quat(recording.quat_xyzw[recording.held]).inv()).magnitude()
    return HeldOutErrors(position_rmse=float(np.sqrt(np.mean(distance ** 2))),
                         position_max=float(np.max(distance)),
                         rotation_rmse=float(np.sqrt(np.mean(angle ** 2))),
                         rotation_max=float(np.max(angle)))


def scipy_errors(recording):
    """``held_out_errors`` of scipy's RotationSpline + CubicSpline through the keyframes."""
    times, positions, quat_xyzw = recording.keyframes()
    rotation = RotationSpline(times, Rotation.from_quat(quat_xyzw))
    position = CubicSpline(times, positions)
    return held_out_errors(recording, lambda t: (position(t), rotation(t).as_quat()))
