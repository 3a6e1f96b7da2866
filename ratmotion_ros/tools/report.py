"""
``ratmotion_report OUTDIR``: the paper's Table 1 and Figs. 2-6, regenerated from the core.

Writes into ``OUTDIR`` (created if missing) ``report.md`` (the measured Table 1 beside the
published values, the same measurement for the G1 and C2 schemes, the jumps at the knots of
every scheme, and each figure with its caption) and ``fig2.png`` .. ``fig6.png``. A file
that already exists is never overwritten unless ``--force`` is given; this is checked before
anything is written. ``--quick`` measures Table 1 for ``h = 1, 1/2, 1/4`` only, with fewer
samples, and draws small figures (for tests).

The data are the paper's example (paper, Section 8), exact and consistent: the raw ``q, q',
q''`` and ``c, c', c''``. The core turns the quaternion derivatives into those of the unit
curve ``q / |q|``, which the C2 scheme needs (its segments have no scaling freedom: raw data
measured order 2 instead of 6 on this example) and the G2 scheme does not mind.
"""

from dataclasses import dataclass
from pathlib import Path
import sys

from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.collections import LineCollection
from matplotlib.figure import Figure
from mpl_toolkits.mplot3d.art3d import Line3DCollection
import numpy as np

from .analysis import body_point, continuity_report, curvature_torsion
from .analysis import parametric_distance
from ..cli import ArgumentParser, parse_or_report, print_report
from ..core import HermiteData, interpolate_motion, paper_example

# Table 1's body point: near the body origin, where the paper's values are reproduced
# (doc/theory.md, section 14).
P_HAT = np.array([0.05, -0.05, 0.05])
# The cuboid of Figs. 2, 5 and 6 (half extents) and the corner whose trajectory Figs. 3
# and 4 follow; the example's origin travels about 30 units, so the cuboid stays visible.
CUBOID_HALF = np.array([1.2, 0.7, 0.35])
CORNER = CUBOID_HALF
# Spherical motions (Figs. 5, 6) are drawn as a film strip: a fixed oblique view of the
# rotating cuboid, shifted sideways by this much per unit of u, for display only.
STRIP_SPACING = 3.0
STRIP_VIEW = np.array([[0.82, 0.57, 0.0], [-0.25, 0.36, 0.9]])
FIGURES = ('fig2', 'fig3', 'fig4', 'fig5', 'fig6')
OUTPUTS = ('report.md',) + tuple(f'{name}.png' for name in FIGURES)


@dataclass(frozen=True)
class Table1Row:
    """
    Parametric distances to the example motion at one ``h``, each scheme on exact data.

    Attributes
    ----------
    h : float
        Knot spacing.
    published : float
        The paper's value for the G2 motion.
    g2, g1, c2 : float
        Measured: G2 sextic, G1 quartic (inserted points ``'auto'``), C2 of degree 10.

    """

    h: float
    published: float
    g2: float
    g1: float
    c2: float


def _parser():
    parser = ArgumentParser(prog='ratmotion_report',
                            description="Regenerate the paper's Table 1 and Figs. 2-6 (PNG) "
                                        'with captions in OUTDIR/report.md.')
    parser.add_argument('outdir', type=Path, help='output directory (created if missing)')
    parser.add_argument('--quick', action='store_true',
                        help='Table 1 for h = 1, 1/2, 1/4 only, small figures')
    parser.add_argument('--force', action='store_true', help='overwrite existing files')
    return parser


def table1(rows, samples):
    """
    Measure Table 1 and the same distances for the G1 and C2 schemes.

    Parameters
    ----------
    rows : sequence of (float, float)
        ``(h, published distance)`` pairs.
    samples : int
        Samples per segment of the distance measure.

    Returns
    -------
    list of Table1Row

    """
    out = []
    for h, published in rows:
        times, c, q, herm = paper_example.keyframes(h)
        # The paper's construction in its raw parameter (the time law changes no geometry).
        g2, g1, c2 = (interpolate_motion(c, q, times=times, hermite=herm, scheme=scheme,
                                         time_law=False) for scheme in ('g2', 'g1', 'c2'))
        g2_d, g1_d, c2_d = (parametric_distance(m, paper_example.pose, P_HAT, samples)
                            for m in (g2, g1, c2))
        out.append(Table1Row(h=h, published=published, g2=g2_d, g1=g1_d, c2=c2_d))
    return out


def _exponents(values):
    return [''] + [f'{np.log2(a / b):.2f}' for a, b in zip(values, values[1:])]


def _h_label(h):
    return '1' if h == 1.0 else f'1/{round(1.0 / h)}'


def table1_markdown(rows):
    """Markdown of Table 1 (published against measured) and of the other schemes."""
    pub_exp, g2_exp = _exponents([r.published for r in rows]), _exponents([r.g2 for r in rows])
    lines = ['| h | distance (paper) | distance (measured) | measured / paper | '
             'decay exponent (paper) | decay exponent (measured) |',
             '|---|---|---|---|---|---|']
    lines += [f'| {_h_label(r.h)} | {r.published:.5e} | {r.g2:.5e} | {r.g2 / r.published:.3f} '
              f'| {pe} | {ge} |' for r, pe, ge in zip(rows, pub_exp, g2_exp)]
    g1_exp, c2_exp = _exponents([r.g1 for r in rows]), _exponents([r.c2 for r in rows])
    lines += ['', '| h | G1 quartic | decay exponent | C2 degree 10 | decay exponent |',
              '|---|---|---|---|---|']
    lines += [f'| {_h_label(r.h)} | {r.g1:.5e} | {e1} | {r.c2:.5e} | {e2} |'
              for r, e1, e2 in zip(rows, g1_exp, c2_exp)]
    return '\n'.join(lines)


def continuity_markdown():
    """Markdown of the largest jumps at the knots of each scheme on the example, h = 1."""
    times, c, q, herm = paper_example.keyframes(1.0)
    points = np.vstack([np.zeros(3), np.eye(3), CORNER])
    fields = ('position_jump', 'tangent_jump', 'curvature_jump', 'velocity_jump',
              'acceleration_jump')
    lines = ['| scheme | knots | position | unit tangent | curvature vector | dp/du | '
             'd2p/du2 |', '|---|---|---|---|---|---|---|']
    for scheme in ('g1', 'g2', 'c2'):
        # The paper's construction: geometric continuity, with the u-derivatives' jumps.
        motion = interpolate_motion(c, q, times=times, hermite=herm, scheme=scheme,
                                    time_law=False)
        report = continuity_report(motion, points)
        jumps = ' | '.join(f'{getattr(report, f).max():.1e}' for f in fields)
        lines.append(f'| {scheme} | {len(report.knots)} | {jumps} |')
    return '\n'.join(lines)


def _cuboid_edges(positions, quat_xyzw):
    """Edges ``(M * 12, 2, 3)`` of the cuboid at the given poses."""
    signs = np.array([[x, y, z] for x in (-1, 1) for y in (-1, 1) for z in (-1, 1)], float)
    corners = np.stack([body_point(positions, quat_xyzw, s * CUBOID_HALF) for s in signs], 1)
    pairs = [(i, j) for i in range(8) for j in range(i + 1, 8)
             if np.sum(signs[i] != signs[j]) == 1]
    return np.stack([corners[:, [i, j]] for i, j in pairs], axis=1).reshape(-1, 2, 3)


def _equal_axes(axes, points):
    lo, hi = points.min(axis=0), points.max(axis=0)
    axes.set_xlim(lo[0], hi[0])
    axes.set_ylim(lo[1], hi[1])
    axes.set_zlim(lo[2], hi[2])
    axes.set_box_aspect(np.maximum(hi - lo, 1e-3 * np.max(hi - lo)))


def _between(keyframe_u, count):
    frac = np.arange(1, count + 1) / (count + 1)
    return (keyframe_u[:-1, None] + np.diff(keyframe_u)[:, None] * frac).ravel()


def _draw_motion(axes, motion, keyframe_u, between):
    """Cuboids at the keyframes (bold) and ``between`` per segment (thin), and the origin."""
    drawn = []
    for u, width, colour in ((_between(keyframe_u, between), 0.5, '0.6'),
                             (keyframe_u, 1.4, 'k')):
        edges = _cuboid_edges(*motion.evaluate(u))
        axes.add_collection3d(Line3DCollection(edges, colors=colour, linewidths=width))
        drawn.append(edges.reshape(-1, 3))
    _, positions, _ = motion.sample(16)
    axes.plot(*positions.T, color='tab:blue', linewidth=0.8)
    _equal_axes(axes, np.vstack(drawn + [positions]))


def _strip(points, u):
    """Film-strip coordinates ``(..., 2)`` of world points ``(..., 3)`` seen at ``u``."""
    return points @ STRIP_VIEW.T + np.multiply.outer(u, [STRIP_SPACING, 0.0])


def _draw_strip(axes, motion, keyframe_u, between, reference=None):
    """Draw a spherical motion as a film strip, the corner's path and the reference's."""
    for u, width, colour in ((_between(keyframe_u, between), 0.5, '0.6'),
                             (keyframe_u, 1.4, 'k')):
        edges = _cuboid_edges(np.zeros((len(u), 3)), motion.evaluate(u)[1])
        axes.add_collection(LineCollection(_strip(edges, np.repeat(u, 12)[:, None]),
                                           colors=colour, linewidths=width))
    u = np.linspace(keyframe_u[0], keyframe_u[-1], 801)
    paths = [(motion.evaluate(u)[1], {'color': 'tab:blue', 'linewidth': 0.8})]
    if reference is not None:
        paths.append((reference(u), {'color': 'tab:red', 'linewidth': 0.8, 'linestyle': '--'}))
    for quat, style in paths:
        axes.plot(*_strip(body_point(np.zeros((len(u), 3)), quat, CORNER), u).T, **style)
    axes.set_aspect('equal')
    axes.autoscale_view()
    axes.set_xticks(STRIP_SPACING * keyframe_u, [f'{x:g}' for x in keyframe_u])
    axes.set_yticks([])
    axes.set_xlabel('u (keyframes bold)')


def _vector(values):
    return '(' + ', '.join(f'{x:g}' for x in values) + ')'


def _save(fig, path, dpi):
    FigureCanvasAgg(fig)
    fig.savefig(path, dpi=dpi)


def _example_motions(h=1.0):
    times, c, q, herm = paper_example.keyframes(h)
    g1 = interpolate_motion(c, q, times=times, hermite=herm, scheme='g1',
                            g1_inserted='keyframes')
    g2 = interpolate_motion(c, q, times=times, hermite=herm)
    return times, g1, g2


def fig2(path, dpi, between):
    """Draw the G1 and G2 motions of a cuboid through the example's nine positions."""
    times, g1, g2 = _example_motions()
    fig = Figure(figsize=(9, 7))
    fig.subplots_adjust(left=0.0, right=1.0, bottom=0.02, top=0.95, wspace=0.0)
    for k, (motion, title) in enumerate(((g1, 'G1, degree 4'), (g2, 'G2, degree 6'))):
        axes = fig.add_subplot(1, 2, k + 1, projection='3d')
        _draw_motion(axes, motion, times, between)
        axes.set_title(title)
    _save(fig, path, dpi)
    return ("Fig. 2. Nine positions of a cuboid (bold; the paper's example, h = 1, N = 8, "
            "exact data) interpolated by the G1 quartic motion (left; phi_0' = phi_1' = 1, "
            f'keyframes Q_2i+1 inserted) and the G2 sextic motion (right); {between} thin '
            'cuboids per segment; blue: the trajectory of the body origin.')


def fig3(path, dpi):
    """Draw a cuboid corner's G1 and G2 trajectories."""
    times, g1, g2 = _example_motions()
    u = np.linspace(times[0], times[-1], 801)
    fig = Figure(figsize=(7, 6))
    axes = fig.add_subplot(projection='3d')
    curves = [m.point(CORNER, u) for m in (g1, g2)]
    axes.plot(*curves[0].T, color='0.65', linewidth=2.5, label='G1')
    axes.plot(*curves[1].T, color='k', linewidth=1.0, label='G2')
    keys = body_point(*paper_example.pose(times), CORNER)
    axes.scatter(*keys.T, color='tab:red', s=12, label='keyframes')
    axes.legend(loc='upper left')
    _equal_axes(axes, np.vstack(curves))
    _save(fig, path, dpi)
    gap = np.max(np.linalg.norm(curves[0] - curves[1], axis=1))
    return (f'Fig. 3. Trajectory of the cuboid corner p_hat = {_vector(CORNER)} under the G1 '
            f'motion (gray) and the G2 motion (black) of Fig. 2; dots: the corner at the '
            f'keyframes. Largest distance between the two at equal u: {gap:.3f}.')


def fig4(path, dpi, samples):
    """Draw curvature and torsion of the corner's G2 trajectory, segment by segment."""
    _, _, g2 = _example_motions()
    n_seg = len(g2.segments)
    t = np.linspace(0.0, 1.0, samples)
    seg = np.repeat(np.arange(n_seg), samples)
    kappa, tau = (x.reshape(n_seg, samples) for x in
                  curvature_torsion(g2, CORNER, seg, np.tile(t, n_seg)))
    u = g2.knots[:-1, None] + np.diff(g2.knots)[:, None] * t
    fig = Figure(figsize=(11, 4))
    for k, (values, label) in enumerate(((kappa, 'curvature'), (tau, 'torsion'))):
        axes = fig.add_subplot(1, 2, k + 1)
        for knot in g2.knots[1:-1]:
            axes.axvline(knot, color='0.8', linestyle=':', linewidth=0.8)
        for i in range(n_seg):
            axes.plot(u[i], values[i], color='k', linewidth=1.0)
        axes.set_xlabel('u')
        axes.set_title(label)
    _save(fig, path, dpi)
    kappa_jump = np.max(np.abs(kappa[:-1, -1] - kappa[1:, 0]))
    tau_jump = np.max(np.abs(tau[:-1, -1] - tau[1:, 0]))
    return ('Fig. 4. Curvature (left) and torsion (right) of the G2 trajectory of the corner '
            'of Fig. 3, each segment drawn on its own from exact derivatives. At the knots '
            f'(dotted) the curvature jumps by at most {kappa_jump:.1e}, the torsion by up to '
            f'{tau_jump:.3f}.')


def fig5(path, dpi, between):
    """Draw the G2 spherical motion from the rotations alone, derivatives estimated."""
    times, _, q, _ = paper_example.keyframes(1.0)
    motion = interpolate_motion(np.zeros((len(times), 3)), q, times=times)
    fig = Figure(figsize=(11, 3))
    fig.subplots_adjust(left=0.02, right=0.98, bottom=0.2, top=0.88)
    axes = fig.add_subplot()
    _draw_strip(axes, motion, times, between)
    axes.set_title('G2, rotations only, U and V estimated')
    _save(fig, path, dpi)
    return ('Fig. 5. Spherical part of the G2 motion through the nine rotations Q_i of the '
            'example (h = 1), U_i and V_i estimated by local quartic fits through five '
            'keyframes (interpolate_motion without Hermite data). Film strip: one oblique '
            f'view of the rotating cuboid, shifted sideways by {STRIP_SPACING:g} u for display '
            'only; blue: its corner p_hat. '
            f'{len(motion.perturbed_knots)} knot(s) perturbed, '
            f'{len(motion.report.fallback_segments)} fallback segment(s).')


def fig6(path, dpi, between):
    """Draw C2 (degree 10) against G2 (degree 6) on every second keyframe, spherical parts."""
    times, _, q, herm = paper_example.keyframes(2.0)
    zeros = np.zeros((len(times), 3))
    spherical = HermiteData(T=zeros, F=zeros, U=herm.U, V=herm.V)
    fig = Figure(figsize=(11, 4.8))
    fig.subplots_adjust(left=0.02, right=0.98, bottom=0.1, top=0.93, hspace=0.45)
    gaps = []

    def rotation_only(s):
        return np.zeros((len(s), 3)), paper_example.pose(s)[1]

    for k, scheme in enumerate(('c2', 'g2')):
        motion = interpolate_motion(zeros, q, times=times, hermite=spherical, scheme=scheme)
        axes = fig.add_subplot(2, 1, k + 1)
        _draw_strip(axes, motion, times, 3 * between, lambda s: rotation_only(s)[1])
        axes.set_title(f'{scheme.upper()}, degree {motion.segments[0].degree}')
        gaps.append(parametric_distance(motion, rotation_only, CORNER, 32))
    _save(fig, path, dpi)
    return ('Fig. 6. Spherical parts of the C2 motion of degree 10 (top) and the G2 motion of '
            'degree 6 (bottom) through every second keyframe of the example (t = 0, 2, ..., 8, '
            'exact derivatives of the unit quaternion curve); film strip as in Fig. 5, blue: '
            "the corner, dashed red: the original motion's corner. Parametric distance of the "
            "corner's path to the "
            f'original: C2 {gaps[0]:.4f}, G2 {gaps[1]:.4f}.')


def write_report(outdir, quick):
    """
    Measure, draw and write every output file into ``outdir``.

    Parameters
    ----------
    outdir : Path
        An existing directory.
    quick : bool
        Three rows of Table 1, fewer samples and small figures.

    Returns
    -------
    str
        The markdown of Table 1.

    """
    rows = table1(paper_example.TABLE1[:3] if quick else paper_example.TABLE1,
                  16 if quick else 32)
    dpi, between, samples = (40, 1, 24) if quick else (100, 4, 200)
    captions = {'fig2': fig2(outdir / 'fig2.png', dpi, between),
                'fig3': fig3(outdir / 'fig3.png', dpi),
                'fig4': fig4(outdir / 'fig4.png', dpi, samples),
                'fig5': fig5(outdir / 'fig5.png', dpi, between),
                'fig6': fig6(outdir / 'fig6.png', dpi, between)}
    table = table1_markdown(rows)
    text = ["# Hermite interpolation by rational G^k motions: the paper's results, measured",
            '', '## Table 1', '',
            'Parametric distance between the trajectories of the body point '
            f'p_hat = {_vector(P_HAT)} under the example motion and under the G2 sextic motion '
            'through its keyframes t_i = i h (exact Hermite data), beside the published '
            'values. The second table measures the same for the G1 quartic motion (inserted '
            'points chosen automatically) and the C2 motion of degree 10 (derivatives of the '
            'unit quaternion curve); the paper gives no values for them.', '', table, '',
            '## Continuity at the knots', '',
            'Largest jumps (left against right limit, exact derivatives) at the interior knots '
            'of the example motion, h = 1, for the body points 0, e_x, e_y, e_z and the '
            'corner; G1 knots include the inserted points.', '', continuity_markdown(), '',
            '## Figures', '']
    for name in FIGURES:
        text += [f'![{name}]({name}.png)', '', captions[name], '']
    (outdir / 'report.md').write_text('\n'.join(text))
    return table


def main(argv=None):
    """
    Run ``ratmotion_report``.

    Parameters
    ----------
    argv : list of str, optional
        Arguments without the program name; ``sys.argv[1:]`` if omitted.

    Returns
    -------
    int
        0 on success, 1 on an error.

    """
    args = parse_or_report(_parser(), argv)
    if args is None:
        return 1
    outdir = args.outdir
    if outdir.exists() and not outdir.is_dir():
        print(f'ERROR: {outdir} exists and is not a directory', file=sys.stderr)
        return 1
    existing = [name for name in OUTPUTS if (outdir / name).exists()]
    if existing and not args.force:
        print(f'ERROR: {outdir / existing[0]} exists; pass --force to overwrite '
              f'{", ".join(existing)}', file=sys.stderr)
        return 1
    try:
        outdir.mkdir(parents=True, exist_ok=True)
    except OSError as error:
        print(f'ERROR: cannot create {outdir}: {error}', file=sys.stderr)
        return 1
    try:
        table = write_report(outdir, args.quick)
    except OSError as error:
        print(f'ERROR: {error}', file=sys.stderr)
        return 1
    print_report(f'{table}\nwrote {", ".join(OUTPUTS)} to {outdir}')
    return 0


if __name__ == '__main__':
    sys.exit(main())
