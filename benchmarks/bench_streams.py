"""
Wall time of ``ratmotion_bag`` resampling an Odometry stream, against two baselines.

    .venv/bin/python benchmarks/bench_streams.py [--messages 100000] [--input-rate 50]
        [--rate 200] [--storage sqlite3] [--repeat 3] [--smoke]

The input bag holds ``--messages`` Odometry messages at ``--input-rate`` Hz (a slow circle with
a small vertical oscillation, stamps of 2023), resampled to ``--rate`` Hz as Odometry (twist
from the motion's velocity): 100,000 messages at 50 Hz give 400,000 messages out at 200 Hz.
Every variant reads the input bag with rosbags and writes a bag of as many messages:

- ``io baseline``: writes pre-built CDR bytes of the output message's size at the output
  stamps (no decoding, interpolation or encoding at all);
- ``ratmotion_bag``: :func:`process_bag` with ``rate`` and ``output_type='odometry'``;
- ``rosbags objects``: the same fit and evaluation (one ``interpolate_motion``, the motion's
  ``evaluate`` and ``kinematics`` at the output stamps), with the input decoded by
  ``typestore.deserialize_cdr`` and every output built as a message object and encoded by
  ``serialize_cdr``.

The best of ``--repeat`` rounds is reported for each, every round running each variant once
(so that a change of the machine's load touches all of them); every output is deleted after
its run.
``--smoke`` runs 2,000 messages to 200 Hz once, to check that the script runs.
"""

import argparse
from pathlib import Path
import shutil
import sys
import tempfile
import time

sys.path.insert(0, str(Path(__file__).resolve().parent.parent))

from msg_adapters import stream_encoders  # noqa: E402
from msg_adapters.rosbags_msgs import TYPESTORE  # noqa: E402
from msg_adapters.stamps import NS_PER_S  # noqa: E402
from msg_adapters.stamps import seconds_after  # noqa: E402
import numpy as np  # noqa: E402
from ratmotion_ros.bag_tool.options import BagOptions  # noqa: E402
from ratmotion_ros.bag_tool.options import STORAGES  # noqa: E402
from ratmotion_ros.bag_tool.processing import process_bag  # noqa: E402
from ratmotion_ros.core import interpolate_motion  # noqa: E402
from ratmotion_ros.core.warm_up import warm_up  # noqa: E402
from ratmotion_ros.streams.outputs import body_twist  # noqa: E402
from rosbags.rosbag2 import Reader  # noqa: E402
from rosbags.rosbag2 import Writer  # noqa: E402
from scipy.spatial.transform import Rotation  # noqa: E402

ODOMETRY = 'nav_msgs/msg/Odometry'
TOPIC = '/odom'
T0 = 1_700_000_000 * NS_PER_S
TYPES = TYPESTORE.types


def make_input(path, messages, input_rate, storage):
    """Write the benchmark's input bag; return its stamps."""
    stamps = T0 + np.rint(np.arange(messages) * NS_PER_S / input_rate).astype(np.int64)
    t = seconds_after(T0, stamps)
    positions = np.stack([10 * np.cos(0.05 * t), 10 * np.sin(0.05 * t), 0.01 * np.sin(t)], 1)
    quat_xyzw = Rotation.from_rotvec(np.outer(0.05 * t, [0.0, 0.0, 1.0])).as_quat()
    zero = np.zeros((messages, 3))
    data = stream_encoders.numpy_to_odometry_batch(stamps, positions, quat_xyzw, zero, zero,
                                                   'odom', 'base_link')
    writer = Writer(path, version=9, storage_plugin=STORAGES[storage])
    writer.open()
    connection = writer.add_connection(TOPIC, ODOMETRY, typestore=TYPESTORE)
    for stamp, message in zip(stamps.tolist(), data):
        writer.write(connection, stamp, message)
    writer.close()
    return stamps


def output_stamps(stamps, rate):
    """Return the grid of the tool's ``rate`` resampling, from the first stamp to the last."""
    count = (stamps[-1] - stamps[0]) * rate // NS_PER_S + 1
    return stamps[0] + np.rint(np.arange(count) * NS_PER_S / rate).astype(np.int64)


def io_baseline(input_bag, output_bag, storage, out_stamps, output_size):
    """Read every message and write pre-built bytes of the output's size at its stamps."""
    payload = bytes(output_size)
    with Reader(input_bag) as reader:
        read = [data for _, _, data in reader.messages()]
        writer = Writer(output_bag, version=9, storage_plugin=STORAGES[storage])
        writer.open()
        connection = writer.add_connection('/trajectory', ODOMETRY, typestore=TYPESTORE)
        for stamp in out_stamps.tolist():
            writer.write(connection, stamp, payload)
        writer.close()
    return read


def _vector(name, values):
    return TYPES[name](*values)


def rosbags_objects(input_bag, output_bag, storage, rate):
    """Resample as the tool does, through rosbags' message objects."""
    with Reader(input_bag) as reader:
        messages = [TYPESTORE.deserialize_cdr(data, ODOMETRY)
                    for _, _, data in reader.messages()]
    stamps = np.array([m.header.stamp.sec * NS_PER_S + m.header.stamp.nanosec
                       for m in messages])
    positions = np.array([[m.pose.pose.position.x, m.pose.pose.position.y,
                           m.pose.pose.position.z] for m in messages])
    quat_xyzw = np.array([[m.pose.pose.orientation.x, m.pose.pose.orientation.y,
                           m.pose.pose.orientation.z, m.pose.pose.orientation.w]
                          for m in messages])
    motion = interpolate_motion(positions, quat_xyzw, times=seconds_after(stamps[0], stamps))
    out = output_stamps(stamps, rate)
    u = seconds_after(stamps[0], out)
    out_positions, out_quat = motion.evaluate(u)
    kinematics = motion.kinematics(u)
    linear, angular = body_twist(out_quat, kinematics.velocity, kinematics.angular_velocity)
    writer = Writer(output_bag, version=9, storage_plugin=STORAGES[storage])
    writer.open()
    connection = writer.add_connection('/trajectory', ODOMETRY, typestore=TYPESTORE)
    for stamp, p, q, v, w in zip(out.tolist(), out_positions.tolist(), out_quat.tolist(),
                                 linear.tolist(), angular.tolist()):
        sec, nanosec = divmod(stamp, NS_PER_S)
        message = TYPES[ODOMETRY](
            header=TYPES['std_msgs/msg/Header'](
                stamp=TYPES['builtin_interfaces/msg/Time'](sec=sec, nanosec=nanosec),
                frame_id='odom'),
            child_frame_id='base_link',
            pose=TYPES['geometry_msgs/msg/PoseWithCovariance'](
                pose=TYPES['geometry_msgs/msg/Pose'](
                    position=_vector('geometry_msgs/msg/Point', p),
                    orientation=_vector('geometry_msgs/msg/Quaternion', q)),
                covariance=np.zeros(36)),
            twist=TYPES['geometry_msgs/msg/TwistWithCovariance'](
                twist=TYPES['geometry_msgs/msg/Twist'](
                    linear=_vector('geometry_msgs/msg/Vector3', v),
                    angular=_vector('geometry_msgs/msg/Vector3', w)),
                covariance=np.zeros(36)))
        writer.write(connection, stamp, TYPESTORE.serialize_cdr(message, ODOMETRY))
    writer.close()


def _best_interleaved(variants, repeat, workdir):
    """Best time of each variant over ``repeat`` rounds that run every variant once."""
    best = dict.fromkeys(variants, float('inf'))
    for index in range(repeat):
        for name, run in variants.items():
            output = workdir / f'out_{index}'
            start = time.perf_counter()
            run(output)
            best[name] = min(best[name], time.perf_counter() - start)
            # Every run starts from the same disk: earlier outputs left behind would still be
            # written back while later variants run.
            shutil.rmtree(output, ignore_errors=True)
    return best


def stream_parser(doc):
    """Return a parser of the stream workload's ``--messages``, ``--input-rate``, ``--rate``."""
    parser = argparse.ArgumentParser(description=doc.split('\n\n')[0].strip())
    parser.add_argument('--messages', type=int, default=100_000)
    parser.add_argument('--input-rate', type=float, default=50.0)
    parser.add_argument('--rate', type=int, default=200)
    return parser


def main(argv=None):
    """Build the input, time every variant, print the table."""
    parser = stream_parser(__doc__)
    parser.add_argument('--storage', default='sqlite3', choices=tuple(STORAGES))
    parser.add_argument('--repeat', type=int, default=3)
    parser.add_argument('--smoke', action='store_true',
                        help='2,000 messages, once: checks that the script runs')
    args = parser.parse_args(argv)
    if args.smoke:
        args.messages, args.repeat = 2000, 1
    warm_up(lambda notice: print(notice, file=sys.stderr), preload=True)
    with tempfile.TemporaryDirectory() as tmp:
        workdir = Path(tmp)
        input_bag = workdir / 'input'
        stamps = make_input(input_bag, args.messages, args.input_rate, args.storage)
        out_stamps = output_stamps(stamps, args.rate)
        zeros = np.zeros((1, 3))
        output_size = len(stream_encoders.numpy_to_odometry_batch(
            out_stamps[:1], zeros, [[0, 0, 0, 1.0]], zeros, zeros, 'odom', 'base_link')[0])
        rows = _best_interleaved({
            'io baseline': lambda out: io_baseline(input_bag, out, args.storage, out_stamps,
                                                   output_size),
            'ratmotion_bag': lambda out: process_bag(input_bag, out, BagOptions.of(
                topic=TOPIC, rate=float(args.rate), output_type='odometry',
                storage=args.storage)),
            'rosbags objects': lambda out: rosbags_objects(input_bag, out, args.storage,
                                                           args.rate),
        }, args.repeat, workdir)
    tool = rows['ratmotion_bag']
    print(f'{args.messages} Odometry messages at {args.input_rate:g} Hz -> {len(out_stamps)} '
          f'at {args.rate} Hz, {args.storage}, best of {args.repeat}')
    print('| variant | wall s | us per output message | tool / this |')
    print('|---|---|---|---|')
    for name, seconds in rows.items():
        print(f'| {name} | {seconds:.3f} | {1e6 * seconds / len(out_stamps):.2f} | '
              f'{tool / seconds:.2f} |')
    print(f'ratmotion_bag / io baseline     = {tool / rows["io baseline"]:.2f} (floor: <= 3)')
    print(f'rosbags objects / ratmotion_bag = {rows["rosbags objects"] / tool:.2f} '
          '(floor: >= 5)')


if __name__ == '__main__':
    raise SystemExit(main())
