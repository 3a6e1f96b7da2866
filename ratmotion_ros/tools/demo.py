"""
``make demo``: run ``ratmotion_bag`` on the shipped sample bag and draw what it made.

Writes into the source tree's ``demo_output/``, replacing the demo's own previous files there
(and nothing else): ``trajectory_bag/`` (the tool's output, other topics copied) and
``trajectories.png`` (each keyframe message's poses as small frames on its dense trajectory).
It then prints commands to try next, as the shell can run them from the working directory;
their outputs (``NEXT_OUTPUTS``) are the demo's own too, removed by its next run so that the
commands run again.
"""

import os
from pathlib import Path
import shlex
import shutil
import sys

import matplotlib
from msg_adapters import cdr
import numpy as np
from rosbags.rosbag2 import Reader

from ..bag_tool import cli as bag_tool

SOURCE_ROOT = Path(__file__).resolve().parents[2]
INPUT_BAG = SOURCE_ROOT / 'bags' / 'sample_keyframes'
OUTPUT_DIR = SOURCE_ROOT / 'demo_output'
OUTPUT_BAG = OUTPUT_DIR / 'trajectory_bag'
FIGURE = OUTPUT_DIR / 'trajectories.png'
# Outputs of the commands printed at the end, below OUTPUT_DIR.
NEXT_OUTPUTS = ('trajectory_g1_bag', 'trajectory_path_bag', 'report')
TITLES = ('paper example, h = 1/2', 'pick and place', 'turntable (yaw only)', 'wrist turns')
# Axis triads drawn this long, as a share of each panel's largest extent.
FRAME_SCALE = 0.08


def _messages(bag, topic):
    with Reader(bag) as reader:
        connections = [c for c in reader.connections if c.topic == topic]
        return [(timestamp, cdr.pose_array_to_numpy(data))
                for _, timestamp, data in reader.messages(connections)]


def _rotation_matrices(quat_xyzw):
    """Rotation matrices ``(N, 3, 3)`` of unit quaternions ``(N, 4)``."""
    x, y, z, w = np.moveaxis(quat_xyzw / np.linalg.norm(quat_xyzw, axis=1, keepdims=True), 1, 0)
    return np.stack([
        np.stack([1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)], -1),
        np.stack([2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)], -1),
        np.stack([2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)], -1),
    ], axis=1)


def _draw_frames(axes, positions, quat_xyzw, length, width, alpha):
    rotations = _rotation_matrices(quat_xyzw)
    for column, colour in enumerate(('tab:red', 'tab:green', 'tab:blue')):
        tips = rotations[:, :, column] * length
        axes.quiver(*positions.T, *tips.T, color=colour, linewidth=width, alpha=alpha,
                    arrow_length_ratio=0.0)


def _panel(axes, title, keyframes, trajectory):
    points = trajectory.positions
    everything = np.vstack([points, keyframes.positions])
    length = FRAME_SCALE * np.ptp(everything, axis=0).max()
    axes.plot(*points.T, color='0.25', linewidth=1.2)
    # Every fifth sample's frame, faint: how the body turns between the keyframes.
    _draw_frames(axes, points[::5], trajectory.quat_xyzw[::5], 0.6 * length, 0.6, 0.35)
    _draw_frames(axes, keyframes.positions, keyframes.quat_xyzw, length, 2.0, 1.0)
    axes.scatter(*keyframes.positions.T, color='black', s=10)
    axes.set_title(f'{title}\n{len(keyframes.positions)} keyframes, {len(points)} samples',
                   fontsize=10)
    # One scale on all three axes, so that the frames look as orthogonal as they are.
    low, high = everything.min(axis=0) - length, everything.max(axis=0) + length
    axes.set_xlim(low[0], high[0])
    axes.set_ylim(low[1], high[1])
    axes.set_zlim(low[2], high[2])
    axes.set_box_aspect(high - low)
    axes.set_xlabel('x')
    axes.set_ylabel('y')
    axes.set_zlabel('z')
    axes.tick_params(labelsize=7)
    axes.locator_params(nbins=5)


def draw(input_bag, output_bag, figure_path):
    """
    Draw every converted keyframe message of ``input_bag`` with its trajectory.

    Parameters
    ----------
    input_bag : str or os.PathLike
        Bag with PoseArray keyframes on ``/keyframes``.
    output_bag : str or os.PathLike
        The tool's output for it, with the trajectories on ``/trajectory``.
    figure_path : str or os.PathLike
        PNG to write.

    Returns
    -------
    int
        Number of panels drawn.

    """
    matplotlib.use('Agg')
    from matplotlib import pyplot

    trajectories = dict(_messages(output_bag, '/trajectory'))
    # The tool keeps receive timestamps: they pair each trajectory with its keyframes.
    pairs = [(keyframes, trajectories[timestamp])
             for timestamp, keyframes in _messages(input_bag, '/keyframes')
             if timestamp in trajectories]
    columns = min(len(pairs), 2)
    rows = -(-len(pairs) // columns)
    figure = pyplot.figure(figsize=(6.0 * columns, 5.5 * rows + 0.6))
    for index, (keyframes, trajectory) in enumerate(pairs):
        title = TITLES[index] if index < len(TITLES) else f'message {index}'
        _panel(figure.add_subplot(rows, columns, index + 1, projection='3d'), title, keyframes,
               trajectory)
    figure.suptitle('ratmotion_bag: keyframe poses (bold frames) and the G2 rational motion '
                    'through them\n(red, green, blue: body x, y, z; faint: every 5th sample)',
                    fontsize=12)
    figure.tight_layout(rect=(0.0, 0.0, 1.0, 0.95))
    figure.savefig(figure_path, dpi=110)
    pyplot.close(figure)
    return len(pairs)


def shell_path(path):
    """
    Spell ``path`` as a shell takes it in the working directory: relative below it.

    Parameters
    ----------
    path : str or os.PathLike
        An absolute path.

    Returns
    -------
    str
        Quoted for a POSIX shell where needed; a relative path always holds a ``/``, so that
        an executable is not looked up on ``PATH``.

    """
    try:
        text = str(Path(path).relative_to(Path.cwd()))
    except ValueError:
        return shlex.quote(str(path))
    return shlex.quote(text if os.sep in text else os.path.join('.', text))


def command(name, module):
    """
    Spell the command ``name`` as installed beside this interpreter, or as ``python -m``.

    Parameters
    ----------
    name : str
        Console script, e.g. ``'ratmotion_bag'``.
    module : str
        Module that ``python -m`` runs instead where the script is not installed.

    Returns
    -------
    str

    """
    # Not resolved: a venv's interpreter is a symbolic link out of the venv.
    script = Path(sys.executable).parent / name
    if script.is_file():
        return shell_path(script)
    return f'{shell_path(sys.executable)} -m {module}'


def next_commands():
    """Return the commands printed at the end of the demo, each writing one of NEXT_OUTPUTS."""
    bag_tool_command = command('ratmotion_bag', 'ratmotion_ros.bag_tool')
    g1, path, report = (shell_path(OUTPUT_DIR / name) for name in NEXT_OUTPUTS)
    mcap = shell_path(INPUT_BAG.with_name(INPUT_BAG.name + '_mcap'))
    return [
        f'{bag_tool_command} {shell_path(INPUT_BAG)} {g1} --scheme g1 --samples-per-segment 5',
        f'{bag_tool_command} {mcap} {path} --topic /keyframes_path '
        '--output-topic /trajectory_path --storage mcap',
        f'{command("ratmotion_report", "ratmotion_ros.tools.report")} {report}',
    ]


def main(argv=None):
    """
    Run the demo.

    Parameters
    ----------
    argv : list of str, optional
        Must be empty; the demo takes no arguments.

    Returns
    -------
    int
        0 on success, 1 with ``ERROR: ...`` on stderr otherwise.

    """
    argv = sys.argv[1:] if argv is None else argv
    if argv:
        print(f'ERROR: the demo takes no arguments, got {" ".join(argv)}', file=sys.stderr)
        return 1
    if not INPUT_BAG.is_dir():
        print(f'ERROR: sample bag {INPUT_BAG} not found; run the demo from a source tree',
              file=sys.stderr)
        return 1
    OUTPUT_DIR.mkdir(exist_ok=True)
    for own in (OUTPUT_BAG,) + tuple(OUTPUT_DIR / name for name in NEXT_OUTPUTS):
        if own.exists():
            shutil.rmtree(own)
    FIGURE.unlink(missing_ok=True)
    print(f'$ {command("ratmotion_bag", "ratmotion_ros.bag_tool")} {shell_path(INPUT_BAG)} '
          f'{shell_path(OUTPUT_BAG)} --copy-other-topics')
    status = bag_tool.main([str(INPUT_BAG), str(OUTPUT_BAG), '--copy-other-topics'])
    if status:
        return status
    panels = draw(INPUT_BAG, OUTPUT_BAG, FIGURE)
    print(f'\nbag:    {shell_path(OUTPUT_BAG)}\nfigure: {shell_path(FIGURE)} ({panels} '
          'trajectories)')
    print('\nNext, from this directory:')
    for line in next_commands():
        print(f'  {line}')
    return 0


if __name__ == '__main__':
    sys.exit(main())
