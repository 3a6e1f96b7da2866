"""
Where a G2 fit from given Hermite data spends its time, against RotationSpline's construction.

Run by hand: ``PYTHONPATH=. .venv/bin/python benchmarks/bench_fit_phases.py [--sizes ...]``.
Same keyframes as ``bench_core.py``. Each phase is one internal step of
``interpolate_motion(..., hermite=...)``, timed on its own (best of ``--repeats``); a phase's
share is its time over RotationSpline's construction time in the same run, so the shares of
all phases must add up to at most 1/3 for the fit to be 3x faster than RotationSpline.
"""

from pathlib import Path
import sys

sys.path.insert(0, str(Path(__file__).resolve().parent))

from bench_core import best, size_arguments, smooth_keyframes  # noqa: E402
import numpy as np  # noqa: E402
from ratmotion_ros.core import interpolate_motion  # noqa: E402
from ratmotion_ros.core.estimation.stage import estimate_knot_data  # noqa: E402
from ratmotion_ros.core.schemes.g2.scheme import build_g2, solve_segments  # noqa: E402
from ratmotion_ros.core.validation import validate_motion  # noqa: E402
from scipy.spatial.transform import Rotation, RotationSpline  # noqa: E402


def phases(n, repeats, rng):
    """Return ``(RotationSpline s, whole fit s, [(phase, s)])`` for ``n`` keyframes."""
    u, pos, quat, herm = smooth_keyframes(n, rng)
    valid = validate_motion(pos, quat, None, 'g2', herm)
    knot_data = estimate_knot_data(valid.keyframes, valid.given)
    local = knot_data.local()
    rot = Rotation.from_quat(quat)
    baseline = best(lambda: RotationSpline(u, rot), repeats)
    whole = best(lambda: interpolate_motion(pos, quat, hermite=herm), repeats)
    build = best(lambda: build_g2(knot_data), repeats)
    parts = [
        ('validation', best(lambda: validate_motion(pos, quat, None, 'g2', herm), repeats)),
        ('knot data', best(lambda: estimate_knot_data(valid.keyframes, valid.given), repeats)),
        ('segment-local data', best(knot_data.local, repeats)),
        ('Cramer ratios, cubic, guards, time law',
         best(lambda: solve_segments(local, knot_data.active), repeats)),
    ]
    inside = sum(t for name, t in parts[2:4])
    parts.insert(4, ('rest of build_g2 (perturbation, fallbacks, group, table)', build - inside))
    return baseline, whole, parts


def main(argv=None):
    """Print one table per size."""
    args = size_arguments(argv, __doc__, 9)
    rng = np.random.default_rng(0)
    for n in args.sizes:
        baseline, whole, parts = phases(n, args.repeats, rng)
        print(f'N = {n}: RotationSpline {baseline * 1e3:.2f} ms, fit {whole * 1e3:.2f} ms '
              f'(ratio {baseline / whole:.2f}x; 3x needs <= {baseline / 3 * 1e3:.2f} ms)')
        print('| phase | ms | share of RotationSpline |')
        print('|---|---|---|')
        for name, seconds in parts:
            print(f'| {name} | {seconds * 1e3:.2f} | {seconds / baseline:.3f} |')
        print()
    return 0


if __name__ == '__main__':
    raise SystemExit(main())
