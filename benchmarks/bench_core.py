"""
Benchmark of the numpy core against scipy's splines, same keyframes, same run.

Run by hand: ``.venv/bin/python benchmarks/bench_core.py``. For 1e3, 1e4 and 1e5 keyframes
it times

- fitting from given Hermite data (of a smooth motion, as planners and animation keyframes
  give) (``interpolate_motion(..., hermite=...)``) and from keyframes alone (estimation plus
  fitting), against the construction of ``scipy.spatial.transform.RotationSpline`` (the
  floor's baseline; with ``scipy.interpolate.CubicSpline`` for the positions alongside);
- evaluation throughput (poses/s) at 100 sorted parameters per segment, by ``evaluate(u)`` and
  by ``sample(100)``, against evaluating the RotationSpline at the same parameters;
- the peak memory of a fit (tracemalloc), per keyframe, to show it is linear in N;
- then each ``estimation`` plus the fit, from keyframes alone, on the smooth keyframes and on
  the same keyframes with noise (``'auto'`` takes the spline data for both: their quartic
  data fail its screen, benchmarks/README.md), against the construction of RotationSpline
  and CubicSpline together.

Each timing is the best of several repeats. Ratios are RotationSpline's time / ours.
"""

import argparse
import time
import tracemalloc

import numpy as np
from ratmotion_ros.core import HermiteData, interpolate_motion
from ratmotion_ros.core.estimation.quartic import local_polynomial_derivatives
from scipy.interpolate import CubicSpline
from scipy.spatial.transform import Rotation, RotationSpline


def best(func, repeats):
    """Return the shortest of ``repeats`` timings (s) of ``func()``."""
    shortest = np.inf
    for _ in range(repeats):
        start = time.perf_counter()
        func()
        shortest = min(shortest, time.perf_counter() - start)
    return shortest


def _hemisphere_signs(quat):
    """Signs ``(N,)``, the first +1, that put consecutive quaternions on one hemisphere."""
    flips = np.where(np.einsum('ij,ij->i', quat[:-1], quat[1:]) < 0.0, -1.0, 1.0)
    return np.concatenate(([1.0], np.cumprod(flips)))


def smooth_keyframes(n, rng):
    """Keyframes of a smooth motion (sums of sinusoids) and consistent Hermite data."""
    u = np.arange(n, dtype=float)
    freq = rng.uniform(0.01, 0.1, (2, 3, 3))
    phase = rng.uniform(0.0, 2.0 * np.pi, (2, 3, 3))
    waves = np.sin(u[:, None, None, None] * freq + phase).sum(axis=-1)
    quat = Rotation.from_rotvec(0.8 * waves[:, 0]).as_quat()
    pos = 2.0 * waves[:, 1] + 0.1 * u[:, None]
    t, f = local_polynomial_derivatives(u, pos)
    quat *= _hemisphere_signs(quat)[:, None]
    dq, ddq = local_polynomial_derivatives(u, quat)
    return u, pos, quat, HermiteData(T=t, F=f, U=dq, V=ddq)


def size_arguments(argv, doc, repeats):
    """Parse ``--sizes`` (keyframe counts), ``--repeats`` and ``--smoke`` for ``doc``."""
    parser = argparse.ArgumentParser(description=doc.split('\n\n')[0])
    parser.add_argument('--sizes', type=int, nargs='+', default=[1000, 10000, 100000])
    parser.add_argument('--repeats', type=int, default=repeats)
    parser.add_argument('--smoke', action='store_true',
                        help='200 keyframes, once: checks that the script runs')
    args = parser.parse_args(argv)
    if args.smoke:
        args.sizes, args.repeats = [200], 1
    return args


def main(argv=None):
    """Print the benchmark table."""
    args = size_arguments(argv, __doc__, 5)
    rng = np.random.default_rng(0)
    print('| N | RotationSpline fit | + CubicSpline | g2 fit (ratio) | estimate + fit (ratio) '
          '| RotationSpline eval | evaluate(u) (ratio) | sample(100) (ratio) | peak memory |')
    print('|---|---|---|---|---|---|---|---|---|')
    for n in args.sizes:
        u, pos, quat, herm = smooth_keyframes(n, rng)
        rot = Rotation.from_quat(quat)
        repeats = args.repeats if n < 100000 else max(2, args.repeats // 2)
        t_rs = best(lambda: RotationSpline(u, rot), repeats)
        t_both = best(lambda: (RotationSpline(u, rot), CubicSpline(u, pos)), repeats)
        t_fit = best(lambda: interpolate_motion(pos, quat, hermite=herm), repeats)
        t_est = best(lambda: interpolate_motion(pos, quat), repeats)
        motion = interpolate_motion(pos, quat, hermite=herm)
        spline = RotationSpline(u, rot)
        samples = np.linspace(0.0, n - 1.0, (n - 1) * 100 + 1)
        e_rs = best(lambda: spline(samples).as_quat(), repeats)
        e_ours = best(lambda: motion.evaluate(samples), repeats)
        e_sample = best(lambda: motion.sample(100), repeats)
        tracemalloc.start()
        interpolate_motion(pos, quat, hermite=herm)
        peak = tracemalloc.get_traced_memory()[1]
        tracemalloc.stop()
        m = len(samples)
        print(f'| {n} | {t_rs / n * 1e6:.2f} us/kf | {t_both / n * 1e6:.2f} us/kf '
              f'| {t_fit / n * 1e6:.2f} us/kf ({t_rs / t_fit:.2f}x) '
              f'| {t_est / n * 1e6:.2f} us/kf ({t_rs / t_est:.2f}x) '
              f'| {m / e_rs:.3g} poses/s | {m / e_ours:.3g} ({e_rs / e_ours:.2f}x) '
              f'| {m / e_sample:.3g} ({e_rs / e_sample:.2f}x) | {peak / n:.0f} B/kf |')
    print('ratios: RotationSpline time / ours (construction; evaluation at the same parameters)')
    print()
    estimation_table(args, rng)
    return 0


def noisy(pos, quat, rng, noise=1e-3):
    """Return the keyframes with noise on positions and rotations (rad), like recordings."""
    turn = Rotation.from_rotvec(rng.normal(0.0, noise, (len(quat), 3)))
    return pos + rng.normal(0.0, noise, pos.shape), (turn * Rotation.from_quat(quat)).as_quat()


def estimation_table(args, rng):
    """Print estimation plus fit against RotationSpline + CubicSpline construction."""
    print('| N | keyframes | RotationSpline + CubicSpline | quartic + fit (ratio) '
          '| spline + fit (ratio) | auto + fit (ratio) | auto chose |')
    print('|---|---|---|---|---|---|---|')
    for n in args.sizes:
        u, smooth_pos, smooth_quat, _ = smooth_keyframes(n, rng)
        repeats = args.repeats if n < 100000 else max(2, args.repeats // 2)
        for name, (pos, quat) in (('smooth', (smooth_pos, smooth_quat)),
                                  ('noisy', noisy(smooth_pos, smooth_quat, rng))):
            rot = Rotation.from_quat(quat)
            t_scipy = best(lambda: (RotationSpline(u, rot), CubicSpline(u, pos)), repeats)
            cells = []
            for estimation in ('quartic', 'spline', 'auto'):
                t = best(lambda: interpolate_motion(pos, quat, estimation=estimation), repeats)
                cells.append(f'{t / n * 1e6:.2f} us/kf ({t_scipy / t:.2f}x)')
            chose = set(interpolate_motion(pos, quat).report.estimation)
            print(f'| {n} | {name} | {t_scipy / n * 1e6:.2f} us/kf | {" | ".join(cells)} '
                  f'| {", ".join(sorted(chose))} |')
    print('ratios: RotationSpline + CubicSpline construction time / ours')


if __name__ == '__main__':
    raise SystemExit(main())
