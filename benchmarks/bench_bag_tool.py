"""
Wall time of ``ratmotion_bag`` against two baselines, on one generated bag (run by hand).

    .venv/bin/python benchmarks/bench_bag_tool.py [--messages 1000] [--poses 100]
        [--samples-per-segment 10] [--storage sqlite3] [--repeat 3] [--smoke]

The input bag holds ``--messages`` PoseArray messages of ``--poses`` keyframes each (the paper's
example motion, shifted per message). Every variant reads that bag with rosbags and writes a
bag of the same messages sizes, so the ratios compare only what differs:

- ``io baseline``: writes pre-built CDR bytes of the output size (no interpolation at all);
- ``ratmotion_bag``: :func:`process_bag`, CDR via msg_adapters;
- ``rosbags objects``: the same interpolation, with messages decoded by
  ``typestore.deserialize_cdr`` and encoded from message objects by ``serialize_cdr``;
- ``core only``: the interpolation and sampling alone, on arrays decoded beforehand, one
  ``interpolate_motion`` call per message;
- ``core batched``: the same through ``sample_motions``, in the tool's batches;
- ``cdr, no core`` and ``objects, no core``: the two message paths with the interpolation
  replaced by a pre-computed trajectory, which isolates what the adapters cost.

The best of ``--repeat`` runs is reported for each; every output is deleted after its run.
``--smoke`` runs 20 messages of 10 keyframes once, to check that the script runs.
"""

import argparse
from pathlib import Path
import shutil
import sys
import tempfile
import time

sys.path.insert(0, str(Path(__file__).resolve().parent.parent))

from msg_adapters import cdr  # noqa: E402
from msg_adapters import Header  # noqa: E402
from msg_adapters import rosbags_msgs  # noqa: E402
from msg_adapters.rosbags_msgs import TYPESTORE  # noqa: E402
import numpy as np  # noqa: E402
from ratmotion_ros.bag_tool.keyframe_topics import BATCH_MESSAGES  # noqa: E402
from ratmotion_ros.bag_tool.options import BagOptions  # noqa: E402
from ratmotion_ros.bag_tool.options import STORAGES  # noqa: E402
from ratmotion_ros.bag_tool.processing import process_bag  # noqa: E402
from ratmotion_ros.core import interpolate_motion  # noqa: E402
from ratmotion_ros.core import paper_example  # noqa: E402
from ratmotion_ros.core import sample_motions  # noqa: E402
from rosbags.rosbag2 import Reader  # noqa: E402
from rosbags.rosbag2 import Writer  # noqa: E402

POSE_ARRAY = 'geometry_msgs/msg/PoseArray'
TOPIC = '/keyframes'


def make_input(path, messages, poses, storage):
    """Write the benchmark's input bag; return the keyframe arrays of every message."""
    arrays = []
    writer = Writer(path, version=9, storage_plugin=STORAGES[storage])
    writer.open()
    connection = writer.add_connection(TOPIC, POSE_ARRAY, typestore=TYPESTORE)
    for index in range(messages):
        offset = 8.0 * index / messages
        positions, quat_xyzw = paper_example.pose(np.linspace(offset, offset + 8.0, poses))
        arrays.append((positions, quat_xyzw))
        writer.write(connection, (index + 1) * 10 ** 8, cdr.numpy_to_pose_array(
            positions, quat_xyzw, Header(index, 0, 'map')))
    writer.close()
    return arrays


def _rewrite(input_bag, output_bag, storage, convert):
    """Write ``convert(data)`` of every input message to ``/trajectory`` of a new bag."""
    with Reader(input_bag) as reader:
        writer = Writer(output_bag, version=9, storage_plugin=STORAGES[storage])
        writer.open()
        connection = writer.add_connection('/trajectory', POSE_ARRAY, typestore=TYPESTORE)
        for _, timestamp, data in reader.messages():
            writer.write(connection, timestamp, convert(data))
        writer.close()


def io_baseline(input_bag, output_bag, storage, output_size):
    """Read every message and write pre-built bytes of the trajectory's size."""
    payload = bytes(output_size)
    _rewrite(input_bag, output_bag, storage, lambda data: payload)


def rosbags_objects(input_bag, output_bag, storage, samples_per_segment):
    """Interpolate as the tool does, through rosbags' message objects."""
    def convert(data):
        message = TYPESTORE.deserialize_cdr(data, POSE_ARRAY)
        keyframes = rosbags_msgs.pose_array_to_numpy(message)
        motion = interpolate_motion(keyframes.positions, keyframes.quat_xyzw)
        _, positions, quat_xyzw = motion.sample(samples_per_segment)
        out = rosbags_msgs.numpy_to_pose_array(positions, quat_xyzw, keyframes.header)
        return TYPESTORE.serialize_cdr(out, POSE_ARRAY)

    _rewrite(input_bag, output_bag, storage, convert)


def cdr_no_core(input_bag, output_bag, storage, dense):
    """Decode and encode through msg_adapters.cdr, writing a pre-computed trajectory."""
    def convert(data):
        return cdr.numpy_to_pose_array(*dense, cdr.pose_array_to_numpy(data).header)

    _rewrite(input_bag, output_bag, storage, convert)


def objects_no_core(input_bag, output_bag, storage, dense):
    """Decode and encode through rosbags' message objects, writing a pre-computed trajectory."""
    def convert(data):
        keyframes = rosbags_msgs.pose_array_to_numpy(TYPESTORE.deserialize_cdr(data, POSE_ARRAY))
        out = rosbags_msgs.numpy_to_pose_array(*dense, keyframes.header)
        return TYPESTORE.serialize_cdr(out, POSE_ARRAY)

    _rewrite(input_bag, output_bag, storage, convert)


def core_only(arrays, samples_per_segment):
    """Interpolate and sample every message's keyframes, nothing else."""
    for positions, quat_xyzw in arrays:
        interpolate_motion(positions, quat_xyzw).sample(samples_per_segment)


def core_batched(arrays, samples_per_segment):
    """Interpolate and sample every message's keyframes batch by batch, as the tool does."""
    for start in range(0, len(arrays), BATCH_MESSAGES):
        sample_motions([(positions, quat_xyzw, None)
                        for positions, quat_xyzw in arrays[start:start + BATCH_MESSAGES]],
                       samples_per_segment)


def _best(run, repeat, workdir):
    times = []
    for index in range(repeat):
        output = workdir / f'out_{index}'
        start = time.perf_counter()
        run(output)
        times.append(time.perf_counter() - start)
        # Every run starts from the same disk: earlier outputs left behind would still be
        # written back while later variants run.
        shutil.rmtree(output, ignore_errors=True)
    return min(times)


def main(argv=None):
    """Build the input, time every variant, print the table."""
    parser = argparse.ArgumentParser(description=__doc__.split('\n\n')[0].strip())
    parser.add_argument('--messages', type=int, default=1000)
    parser.add_argument('--poses', type=int, default=100)
    parser.add_argument('--samples-per-segment', type=int, default=10)
    parser.add_argument('--storage', default='sqlite3', choices=tuple(STORAGES))
    parser.add_argument('--repeat', type=int, default=3)
    parser.add_argument('--smoke', action='store_true',
                        help='20 messages of 10 keyframes, once: checks that the script runs')
    args = parser.parse_args(argv)
    if args.smoke:
        args.messages, args.poses, args.repeat = 20, 10, 1
    samples = args.samples_per_segment
    output_poses = (args.poses - 1) * samples + 1
    with tempfile.TemporaryDirectory() as tmp:
        workdir = Path(tmp)
        input_bag = workdir / 'input'
        arrays = make_input(input_bag, args.messages, args.poses, args.storage)
        output_size = len(cdr.numpy_to_pose_array(np.zeros((output_poses, 3)),
                                                  np.zeros((output_poses, 4)),
                                                  Header(0, 0, 'map')))
        rows = {
            'io baseline': _best(lambda out: io_baseline(input_bag, out, args.storage,
                                                         output_size), args.repeat, workdir),
            'ratmotion_bag': _best(lambda out: process_bag(input_bag, out, BagOptions.of(
                samples_per_segment=samples, storage=args.storage)), args.repeat, workdir),
            'rosbags objects': _best(lambda out: rosbags_objects(input_bag, out, args.storage,
                                                                 samples),
                                     args.repeat, workdir),
            'core only': _best(lambda out: core_only(arrays, samples), args.repeat, workdir),
            'core batched': _best(lambda out: core_batched(arrays, samples), args.repeat,
                                  workdir),
        }
        dense = interpolate_motion(*arrays[0]).sample(samples)[1:]
        rows['cdr, no core'] = _best(
            lambda out: cdr_no_core(input_bag, out, args.storage, dense), args.repeat, workdir)
        rows['objects, no core'] = _best(
            lambda out: objects_no_core(input_bag, out, args.storage, dense), args.repeat,
            workdir)
    tool = rows['ratmotion_bag']
    print(f'{args.messages} PoseArray messages x {args.poses} keyframes, '
          f'{samples} samples per segment ({output_poses} poses out), {args.storage}, '
          f'best of {args.repeat}')
    print(f'{"variant":<18}{"wall s":>9}{"ms/msg":>9}{"tool / this":>13}')
    for name, seconds in rows.items():
        print(f'{name:<18}{seconds:>9.3f}{1e3 * seconds / args.messages:>9.3f}'
              f'{tool / seconds:>13.2f}')
    print(f'ratmotion_bag / io baseline     = {tool / rows["io baseline"]:.2f} (floor: <= 2)')
    print(f'rosbags objects / ratmotion_bag = {rows["rosbags objects"] / tool:.2f} '
          '(floor: >= 5)')
    print(f'cdr, no core / io baseline      = {rows["cdr, no core"] / rows["io baseline"]:.2f}')
    print(f'objects, no core / cdr, no core = '
          f'{rows["objects, no core"] / rows["cdr, no core"]:.2f}')
    print(f'core only / ratmotion_bag       = {rows["core only"] / tool:.2f}')
    print(f'core batched / ratmotion_bag    = {rows["core batched"] / tool:.2f}')


if __name__ == '__main__':
    raise SystemExit(main())
