"""
The sample bags shipped in ``bags/`` and their expected ``ratmotion_bag`` outputs.

    python -m ratmotion_ros.tools.sample_bags [DEST]    # DEST defaults to the source tree's bags/

writes whichever of these bags do not exist yet (existing ones are kept, never replaced):

- ``sample_keyframes/`` (sqlite3) and ``sample_keyframes_mcap/`` (mcap), the same messages:
  ``/keyframes`` (``geometry_msgs/msg/PoseArray``, reliable and transient-local): the paper's
  example motion (SPEC section 8) at ``h = 1/2``, a pick-and-place waypoint sequence of a robot
  arm's tool, a yaw-only turntable sweep (degenerate: fallback segments), a wrist
  reorientation with large turns, and one single-pose message that the tool must skip;
  ``/keyframes_path`` (``nav_msgs/msg/Path``): the paper's example at uneven times and the
  pick-and-place sequence with waypoint times; ``/annotations`` (``std_msgs/msg/String``), for
  ``--copy-other-topics``.
- ``expected/trajectory/`` and ``expected/trajectory_path/``: ``ratmotion_bag`` outputs for the
  two keyframe topics of ``sample_keyframes`` with the default settings.
"""

from pathlib import Path
import sys

from msg_adapters import cdr
from msg_adapters import Header
from msg_adapters.rosbags_msgs import TYPESTORE
from msg_adapters.stamps import NS_PER_S
from msg_adapters.stamps import stamps_after
import numpy as np
from rosbags.interfaces import Qos
from rosbags.interfaces import QosDurability
from rosbags.interfaces import QosHistory
from rosbags.interfaces import QosLiveliness
from rosbags.interfaces import QosReliability
from rosbags.interfaces import QosTime
from rosbags.rosbag2 import Writer

from ..bag_tool.processing import BAG_VERSION
from ..bag_tool.processing import BagToolError
from ..bag_tool.processing import process_bag
from ..bag_tool.processing import STORAGES
from ..core import paper_example

SOURCE_BAGS = Path(__file__).resolve().parents[2] / 'bags'
INPUTS = {'sample_keyframes': 'sqlite3', 'sample_keyframes_mcap': 'mcap'}
# Expected output directory -> (input topic, output topic).
EXPECTED = {'trajectory': ('/keyframes', '/trajectory'),
            'trajectory_path': ('/keyframes_path', '/trajectory_path')}
# 2023-11-14T22:13:20Z: stamps of a plausible recording, with sec far from zero.
BASE_NS = 1_700_000_000 * NS_PER_S

_LATCHED = Qos(QosHistory.KEEP_LAST, 1, QosReliability.RELIABLE, QosDurability.TRANSIENT_LOCAL,
               QosTime(0, 0), QosTime(0, 0), QosLiveliness.AUTOMATIC, QosTime(0, 0), False)


def _quat(axis, degrees):
    """Return the unit quaternion (x, y, z, w) of a turn about ``axis``."""
    axis = np.asarray(axis, dtype=float) / np.linalg.norm(axis)
    half = np.radians(degrees) / 2.0
    return np.append(axis * np.sin(half), np.cos(half))


def _multiply(a, b):
    """Hamilton product of quaternions in (x, y, z, w) order."""
    (ax, ay, az, aw), (bx, by, bz, bw) = a, b
    return np.array([aw * bx + ax * bw + ay * bz - az * by,
                     aw * by - ax * bz + ay * bw + az * bx,
                     aw * bz + ax * by - ay * bx + az * bw,
                     aw * bw - ax * bx - ay * by - az * bz])


def _tool_down(yaw, tilt_axis=(1.0, 0.0, 0.0), tilt=0.0):
    """Tool pointing down (half turn about x), then a yaw about z and a tilt."""
    return _multiply(_multiply(_quat((0, 0, 1), yaw), _quat((1, 0, 0), 180.0)),
                     _quat(tilt_axis, tilt))


def pick_and_place():
    """
    Waypoints of a tool picking a part at one spot and placing it at another (metres).

    Returns
    -------
    positions : ndarray, shape (9, 3)
    quat_xyzw : ndarray, shape (9, 4)
    seconds : ndarray, shape (9,)
        Times of the waypoints: slow near the part, fast in transfer.

    """
    waypoints = [
        ((0.30, 0.00, 0.50), _tool_down(0.0)),
        ((0.45, -0.20, 0.30), _tool_down(30.0)),
        ((0.45, -0.20, 0.12), _tool_down(30.0)),
        ((0.45, -0.20, 0.30), _tool_down(30.0, (0, 1, 0), 10.0)),
        ((0.25, 0.20, 0.42), _tool_down(-30.0, (0, 1, 0), 20.0)),
        ((0.00, 0.45, 0.30), _tool_down(-90.0)),
        ((0.00, 0.45, 0.10), _tool_down(-90.0)),
        ((0.00, 0.45, 0.30), _tool_down(-90.0, (1, 0, 0), -10.0)),
        ((0.30, 0.00, 0.50), _tool_down(0.0)),
    ]
    seconds = np.array([0.0, 2.0, 3.5, 4.5, 6.0, 7.5, 9.0, 10.0, 12.0])
    return (np.array([p for p, _ in waypoints]), np.array([q for _, q in waypoints]), seconds)


def turntable():
    """Six poses of a part on a turntable: rotation about z only (a degenerate motion)."""
    angles = np.radians([0.0, 40.0, 85.0, 120.0, 170.0, 200.0])
    positions = np.stack([0.5 * np.cos(angles), 0.5 * np.sin(angles), np.full(6, 0.2)], axis=1)
    quat_xyzw = np.array([_quat((0, 0, 1), np.degrees(a)) for a in angles])
    return positions, quat_xyzw


def wrist_turns():
    """Seven poses with large turns about changing axes, at a slowly moving wrist centre."""
    axes = [(1, 0, 0), (0, 1, 0), (0, 0, 1), (1, 1, 0), (0, 1, 1), (1, 0, 1), (1, 1, 1)]
    quat = [_quat((0, 0, 1), 0.0)]
    for axis, degrees in zip(axes, (70.0, -80.0, 95.0, 60.0, -75.0, 85.0)):
        quat.append(_multiply(quat[-1], _quat(axis, degrees)))
    positions = np.stack([np.linspace(0.4, 0.5, 7), np.linspace(-0.1, 0.1, 7),
                          0.35 + 0.03 * np.sin(np.arange(7))], axis=1)
    return positions, np.array(quat)


def paper_keyframes(h=0.5):
    """Return unit keyframe poses of the paper's example at ``t = 0, h, ..., 8``."""
    return paper_example.pose(np.arange(0.0, paper_example.T_END + h / 2.0, h))


def _pose_array_messages():
    single = paper_keyframes()
    yield cdr.numpy_to_pose_array(*paper_keyframes(), Header(1_700_000_000, 0, 'world'))
    yield cdr.numpy_to_pose_array(*pick_and_place()[:2], Header(1_700_000_001, 0, 'base_link'))
    yield cdr.numpy_to_pose_array(*turntable(), Header(1_700_000_002, 0, 'turntable'))
    yield cdr.numpy_to_pose_array(*wrist_turns(), Header(1_700_000_003, 0, 'base_link'))
    yield cdr.numpy_to_pose_array(single[0][:1], single[1][:1],
                                  Header(1_700_000_004, 0, 'world'))


def _path_messages():
    # Uneven knots: dense at the start, where the paper's example turns fastest.
    times = paper_example.T_END * (np.arange(17) / 16.0) ** 1.5
    positions, quat_xyzw = paper_example.pose(times)
    stamps = stamps_after(BASE_NS, times)
    yield cdr.numpy_to_path(positions, quat_xyzw, stamps, Header.from_stamp_ns(BASE_NS, 'world'))
    positions, quat_xyzw, seconds = pick_and_place()
    start = BASE_NS + 20 * NS_PER_S
    stamps = stamps_after(start, seconds)
    yield cdr.numpy_to_path(positions, quat_xyzw, stamps,
                            Header.from_stamp_ns(start, 'base_link'))


def _string(text):
    return bytes(TYPESTORE.serialize_cdr(TYPESTORE.types['std_msgs/msg/String'](data=text),
                                         'std_msgs/msg/String'))


def write_input_bag(path, storage):
    """
    Write the sample keyframe bag.

    Parameters
    ----------
    path : str or os.PathLike
        Bag directory to create; it must not exist.
    storage : str
        ``'sqlite3'`` or ``'mcap'``.

    """
    writer = Writer(path, version=BAG_VERSION, storage_plugin=STORAGES[storage])
    writer.open()
    keyframes = writer.add_connection('/keyframes', 'geometry_msgs/msg/PoseArray',
                                      typestore=TYPESTORE, offered_qos_profiles=[_LATCHED])
    path_topic = writer.add_connection('/keyframes_path', 'nav_msgs/msg/Path',
                                       typestore=TYPESTORE)
    notes = writer.add_connection('/annotations', 'std_msgs/msg/String', typestore=TYPESTORE)
    for index, data in enumerate(_pose_array_messages()):
        writer.write(keyframes, BASE_NS + index * NS_PER_S + 500_000, data)
    for index, data in enumerate(_path_messages()):
        writer.write(path_topic, BASE_NS + (10 + index) * NS_PER_S, data)
    for index, text in enumerate(('paper example', 'pick and place', 'turntable', 'wrist')):
        writer.write(notes, BASE_NS + index * NS_PER_S, _string(text))
    writer.close()


def write_sample_bags(dest):
    """
    Write whichever of the input bags and expected outputs under ``dest`` do not exist yet.

    Existing bags are kept, never replaced: after a change to the core, delete
    ``expected/`` and run again to regenerate only the expected outputs.

    Parameters
    ----------
    dest : str or os.PathLike
        Directory to write into; it is created if missing.

    Returns
    -------
    written, kept : list of pathlib.Path
        The bags written and the existing ones left alone.

    """
    dest = Path(dest)
    (dest / 'expected').mkdir(parents=True, exist_ok=True)
    written, kept = [], []
    for name, storage in INPUTS.items():
        if (dest / name).exists():
            kept.append(dest / name)
        else:
            write_input_bag(dest / name, storage)
            written.append(dest / name)
    for name, (topic, output_topic) in EXPECTED.items():
        target = dest / 'expected' / name
        if target.exists():
            kept.append(target)
        else:
            process_bag(dest / 'sample_keyframes', target, topic=topic,
                        output_topic=output_topic)
            written.append(target)
    return written, kept


def main(argv=None):
    """
    Write the sample bags into ``argv[0]`` or the source tree's ``bags/``.

    Parameters
    ----------
    argv : list of str, optional
        At most one argument, the destination; ``sys.argv[1:]`` if omitted.

    Returns
    -------
    int
        0 on success, 1 with ``ERROR: ...`` on stderr otherwise.

    """
    argv = sys.argv[1:] if argv is None else argv
    if len(argv) > 1:
        print('ERROR: usage: python -m ratmotion_ros.tools.sample_bags [DEST]', file=sys.stderr)
        return 1
    try:
        written, kept = write_sample_bags(Path(argv[0]) if argv else SOURCE_BAGS)
    except (BagToolError, OSError) as error:
        print(f'ERROR: {error}', file=sys.stderr)
        return 1
    for path in written:
        print(f'wrote {path}')
    for path in kept:
        print(f'kept existing {path}')
    return 0


if __name__ == '__main__':
    sys.exit(main())
