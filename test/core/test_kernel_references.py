"""The G2 kernels against plain numpy references of the paper's formulas (kernel_references)."""

from core_checks import g2_parameters
import kernel_references as ref
import numpy as np
from ratmotion_ros.core import paper_example
from ratmotion_ros.core.estimation.choice import _far_kernel
from ratmotion_ros.core.knot_data import LocalData
from ratmotion_ros.core.maths.bezier import quintic_hermite_ctrl
from ratmotion_ros.core.maths.quaternion import unit_curve_derivatives, xyzw_to_wxyz
from ratmotion_ros.core.schemes.c2_quintic import UNIT_PHI
from ratmotion_ros.core.schemes.g2.cubic import g2_cubic_ctrl, solvable
from ratmotion_ros.core.schemes.g2.scheme import solve_segments
from ratmotion_ros.core.schemes.translation import numerator_planes

# The kernel's codes of segments Theorem 5 cannot serve, and of the quintic guard.
UNSERVED = (1, 2)
QUINTIC_GUARD = 5


def _segments(rng, count, spread=1.0):
    """Random segment-local data: unit end quaternions, derivatives, positions; ``LocalData``."""
    q0, q1 = (x / np.linalg.norm(x, axis=1, keepdims=True)
              for x in rng.normal(size=(2, count, 4)))
    dq0, dq1, ddq0, ddq1 = rng.normal(size=(4, count, 4))
    c = np.stack([np.zeros((count, 3)), rng.normal(size=(count, 3))], axis=1)
    dc, ddc = spread * rng.normal(size=(2, count, 2, 3))
    return LocalData(q0=q0, q1=q1, dq0=dq0, dq1=dq1, ddq0=ddq0, ddq1=ddq1, c=c, dc=dc, ddc=ddc)


def _quaternions(local):
    return local.q0, local.q1, local.dq0, local.dq1, local.ddq0, local.ddq1


def _solved(local):
    return solve_segments(local, np.ones(len(local.q0), dtype=bool))


def _close(a, b, rtol):
    """Whether ``a`` and ``b`` agree to ``rtol`` of each row's largest value."""
    scale = np.maximum(1.0, np.abs(b).reshape(len(b), -1).max(axis=1))
    return np.abs(a - b).reshape(len(b), -1).max(axis=1) <= rtol * scale


def test_ratios_and_normals_are_cramers_rule():
    local = _segments(np.random.default_rng(21), 300)
    solved = _solved(local)
    ratios = solved.ratios
    regular = ~ratios.degenerate
    assert regular.sum() > 290
    d = ref.cramer_ratios(*_quaternions(local))
    assert _close(ratios.d[regular], d[regular], 1e-8).all()
    normals = ref.hyperplane_normals(*_quaternions(local))
    assert _close(ratios.normal[regular], normals[regular], 1e-9).all()


def test_solvable_segments_are_theorem_5s():
    local = _segments(np.random.default_rng(22), 300)
    solved = _solved(local)
    holds = ref.theorem5_holds(solved.ratios.degenerate, solved.ratios.d)
    assert 50 < holds.sum() < 250
    assert np.array_equal(~np.isin(solved.code, UNSERVED), holds)
    # The rule on its own, on the values that decide it: signs, zeros and NaN.
    values = np.array([-1.0, -0.0, 0.0, 1.0, np.nan])
    for degenerate in (False, True):
        for d04 in values:
            for d14 in values:
                d = np.array([[[0.0, 0.0, 0.0, d04], [0.0, 0.0, 0.0, d14]]])
                assert solvable(degenerate, d04, d14) == ref.theorem5_holds(
                    np.array([degenerate]), d)[0]


def test_parameters_are_the_printed_closed_form_27():
    local = _segments(np.random.default_rng(23), 400)
    solved = _solved(local)
    holds = ref.theorem5_holds(solved.ratios.degenerate, solved.ratios.d)
    printed = ref.theorem5_parameters(solved.ratios.d[holds])
    for ours, theirs in zip(g2_parameters(solved), printed):
        assert _close(ours[holds], theirs, 1e-9).all()


def test_cubic_and_numerator_are_22_and_section_7():
    local = _segments(np.random.default_rng(24), 300)
    solved = _solved(local)
    index = np.flatnonzero(ref.theorem5_holds(solved.ratios.degenerate, solved.ratios.d))
    phi1, lam1, phi2, _ = (x[index] for x in g2_parameters(solved))
    quaternions = [x[index] for x in _quaternions(local)]
    cubic = g2_cubic_ctrl(*quaternions[:4], phi1, lam1)
    expected = ref.g2_cubic(*quaternions[:4], phi1, lam1)
    assert _close(cubic, expected, 1e-12).all()
    w_ctrl = numerator_planes(index, solved.phi, solved.lam, local).transpose(2, 1, 0)
    positions = (local.c[index], local.dc[index], local.ddc[index])
    assert _close(w_ctrl, ref.numerator(expected, *positions, phi1, phi2), 1e-8).all()


def test_quintic_and_its_numerator_are_the_c2_hermite_conditions():
    local = _segments(np.random.default_rng(25), 100)
    index = np.arange(100)
    quintic = quintic_hermite_ctrl(*_quaternions(local), index)
    expected = ref.hermite_quintic(*_quaternions(local))
    assert _close(quintic, expected, 1e-12).all()
    w_ctrl = numerator_planes(index, UNIT_PHI[None], np.zeros((1, 4)), local).transpose(2, 1, 0)
    unit = np.ones((100, 2))
    assert _close(w_ctrl, ref.numerator(expected, local.c, local.dc, local.ddc, unit,
                                        0.0 * unit), 1e-9).all()


def _paper_segments(rng, h, noise, position_noise):
    """Return the paper's example as segment-local data, derivatives moved by relative noise."""
    times = np.arange(0.0, 8.0 + h / 2, h)
    q, dq, ddq = (xyzw_to_wxyz(x) for x in paper_example.quaternion(times))
    quaternions = unit_curve_derivatives(q, dq, ddq) * np.array([1.0, h, h * h])[:, None, None]
    positions = np.array(paper_example.position(times)) * np.array([1.0, h, h * h])[:, None, None]

    def moved(x, level=noise):
        return x * (1.0 + level * rng.normal(size=x.shape))

    (qk, dqk, ddqk), (c, dc, ddc) = quaternions, positions
    ends = [np.stack([x[:-1], x[1:]], axis=1)
            for x in (c, moved(dc, position_noise), moved(ddc, position_noise))]
    return LocalData(q0=qk[:-1], q1=qk[1:], dq0=moved(dqk[:-1]), dq1=moved(dqk[1:]),
                     ddq0=moved(ddqk[:-1]), ddq1=moved(ddqk[1:]), c=ends[0], dc=ends[1],
                     ddc=ends[2])


def test_quintic_guard_rejects_what_strays_beyond_its_bounds():
    rng = np.random.default_rng(26)
    checked = {False: 0, True: 0}
    # Rotations near consistent data, positions from exact to far off: the translation strays.
    for noise in np.repeat(np.linspace(0.0, 1.0, 11), 4):
        local = _paper_segments(rng, 0.5, 0.02, noise)
        solved = _solved(local)
        # The segments the other tests passed: the quintic guard decides them.
        index = np.flatnonzero(np.isin(solved.code, (0, QUINTIC_GUARD)))
        phi1, lam1, phi2, _ = (x[index] for x in g2_parameters(solved))
        data = [x[index] for x in _quaternions(local)]
        data += [local.c[index], local.dc[index], local.ddc[index]]
        excess = ref.quintic_guard_excess(*data, phi1, lam1, phi2)
        clear = np.abs(excess - 1.0) > 1e-6
        rejected = solved.code[index] == QUINTIC_GUARD
        assert np.array_equal(rejected[clear], excess[clear] > 1.0)
        for outcome in (False, True):
            checked[outcome] += np.sum(rejected[clear] == outcome)
    assert min(checked.values()) > 50, checked


def test_far_from_the_identity_is_autos_rule():
    rng = np.random.default_rng(27)
    # Around the limits, exactly at them, and NaN.
    phi = np.concatenate([rng.uniform(-1.5, 3.0, size=(400, 4)),
                          [[1.25, 1.0, 0.0, 0.0], [0.75, 1.0, 1.0, -1.0], [np.nan] * 4]])
    far = np.empty(len(phi), dtype=bool)
    _far_kernel(phi, far)
    expected = ref.far_from_identity(phi)
    assert np.array_equal(far, expected)
    assert 0 < expected.sum() < len(phi) and not far[-1]
