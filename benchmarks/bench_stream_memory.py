"""
Peak memory of ``ratmotion_bag`` resampling a long PoseStamped stream, per pose.

    .venv/bin/python benchmarks/bench_stream_memory.py [--messages 1000000] [--rate 50]
        [--smoke]

The input bag holds ``--messages`` PoseStamped at 1 kHz (a noisy motion capture of a slow
helix, stamps of 2023, sqlite3), resampled to ``--rate`` Hz as PoseStamped. Each run is a fresh
process, as a user starts it (``python -m ratmotion_ros.bag_tool``), and its peak resident set
size is the kernel's (``wait4`` of the child). The baseline, in the same run, is the same
command on the first ``BASELINE_MESSAGES`` messages alone: the program itself, its kernels
loaded. The table gives both, the bytes per pose above the baseline, and the stream's message
bytes.
``--smoke`` runs 2,000 messages, to check that the script runs.
"""

import argparse
import os
from pathlib import Path
import subprocess
import sys
import tempfile

sys.path.insert(0, str(Path(__file__).resolve().parent.parent))

from msg_adapters import stream_encoders  # noqa: E402
from msg_adapters.rosbags_msgs import TYPESTORE  # noqa: E402
from msg_adapters.stamps import NS_PER_S  # noqa: E402
import numpy as np  # noqa: E402
from ratmotion_ros.bag_tool.bulk_write import write_messages  # noqa: E402
from rosbags.rosbag2 import StoragePlugin  # noqa: E402
from rosbags.rosbag2 import Writer  # noqa: E402
from scipy.spatial.transform import Rotation  # noqa: E402

ROOT = Path(__file__).resolve().parent.parent
T0 = 1_700_000_000 * NS_PER_S
TOPIC = '/mocap'
# Messages encoded and written at a time.
CHUNK = 1 << 16
BASELINE_MESSAGES = 100


def make_input(path, messages):
    """Write the input bag; return the bytes of its messages."""
    rng = np.random.default_rng(0)
    writer = Writer(path, version=9, storage_plugin=StoragePlugin.SQLITE3)
    writer.open()
    connection = writer.add_connection(TOPIC, 'geometry_msgs/msg/PoseStamped',
                                       typestore=TYPESTORE)
    total = 0
    for lo in range(0, messages, CHUNK):
        index = np.arange(lo, min(lo + CHUNK, messages))
        t = index * 1e-3
        positions = np.stack([np.cos(0.2 * t), np.sin(0.2 * t), 0.01 * t], axis=1)
        positions += rng.normal(0.0, 5e-4, positions.shape)
        rotvec = np.stack([0.3 * np.sin(0.5 * t), 0.2 * np.cos(0.3 * t), 0.1 * t], axis=1)
        quat = Rotation.from_rotvec(rotvec + rng.normal(0.0, 1e-3, rotvec.shape)).as_quat()
        stamps = T0 + index * 1_000_000
        batch = stream_encoders.numpy_to_pose_stamped_batch(stamps, positions, quat, 'world')
        write_messages(writer, connection, stamps.tolist(), batch)
        total += sum(map(len, batch))
    writer.close()
    return total


def peak_rss(argv):
    """Run ``argv`` as a child process; return its peak resident set size in bytes."""
    process = subprocess.Popen(argv, cwd=ROOT, stdout=subprocess.DEVNULL,
                               env=dict(os.environ, PYTHONPATH=str(ROOT)))
    _, status, usage = os.wait4(process.pid, 0)
    if os.waitstatus_to_exitcode(status) != 0:
        raise SystemExit(f'{argv} failed with status {os.waitstatus_to_exitcode(status)}')
    # Linux reports ru_maxrss in kilobytes.
    return usage.ru_maxrss * 1024


def main(argv=None):
    """Run the benchmark and print its table."""
    parser = argparse.ArgumentParser(description=__doc__.split('\n\n')[0])
    parser.add_argument('--messages', type=int, default=1_000_000)
    parser.add_argument('--rate', type=float, default=50.0)
    parser.add_argument('--smoke', action='store_true')
    args = parser.parse_args(argv)
    messages = 2000 if args.smoke else args.messages
    with tempfile.TemporaryDirectory() as workdir:
        work = Path(workdir)
        message_bytes = make_input(work / 'in', messages)
        make_input(work / 'small', BASELINE_MESSAGES)
        program, tool = (peak_rss([sys.executable, '-m', 'ratmotion_ros.bag_tool',
                                   str(work / name), str(work / f'{name}_out'), '--topic',
                                   TOPIC, '--rate', str(args.rate)])
                         for name in ('small', 'in'))
    print('| messages | program MB | ratmotion_bag MB | B per pose above the program | '
          'message bytes per pose |')
    print('|---|---|---|---|---|')
    print(f'| {messages} | {program / 1e6:.1f} | {tool / 1e6:.1f} | '
          f'{(tool - program) / messages:.1f} | {message_bytes / messages:.1f} |')
    print(f'ratmotion_bag peak / program = {tool / program:.2f}')
    return 0


if __name__ == '__main__':
    sys.exit(main())
