"""
CPU per message of a live stream (``streams.live.LiveStream``) at any length of the stream.

    .venv/bin/python benchmarks/bench_live.py [--batch 4] [--repeats 5] [--smoke]

An Odometry stream at 1 kHz (a noisy helix, stamps of 2023) resampled at 1 kHz on the grid,
as odometry with twist, encoded: the node's work per message, without DDS. Each stream of N
messages is pushed whole in batches of 4,096 up to its last 2,000 messages (the state a
stream of N messages leaves), which are then pushed ``--batch`` at a time (4: a step of the
node every 4 ms at 1 kHz) and timed, CPU time of the process, best of ``--repeats``. The
ratios compare each length with the shortest, 1,000 messages (timed whole): work per message
must not grow with the stream. The last line gives the same 2,000 messages pushed 4,096 at a
time, as the bag tool's ``--lookahead`` pushes them.
``--smoke`` runs streams of 1,000 and 3,000 messages once, to check that the script runs.
"""

import argparse
from pathlib import Path
import sys
import time

sys.path.insert(0, str(Path(__file__).resolve().parent.parent))

from msg_adapters import stream_encoders  # noqa: E402
from msg_adapters.stamps import NS_PER_S  # noqa: E402
import numpy as np  # noqa: E402
from ratmotion_ros.streams.live import LiveOptions  # noqa: E402
from ratmotion_ros.streams.live import LiveStream  # noqa: E402
from ratmotion_ros.streams.outputs import OUTPUTS  # noqa: E402
from scipy.spatial.transform import Rotation  # noqa: E402

T0 = 1_700_000_000 * NS_PER_S
ODOMETRY = 'nav_msgs/msg/Odometry'
TIMED = 2_000
PREFIX_BATCH = 1 << 12
OPTIONS = LiveOptions(ODOMETRY, period_ns=1_000_000, kinematics=True)


def messages(first, count, rng):
    """Encode Odometry messages ``first .. first + count - 1`` of the stream; and stamps."""
    index = np.arange(first, first + count)
    t = index * 1e-3
    positions = np.stack([np.cos(0.2 * t), np.sin(0.2 * t), 0.01 * t], axis=1)
    positions += rng.normal(0.0, 5e-4, positions.shape)
    rotvec = np.stack([0.3 * np.sin(0.5 * t), 0.2 * np.cos(0.3 * t), 0.1 * t], axis=1)
    quat = Rotation.from_rotvec(rotvec + rng.normal(0.0, 1e-3, rotvec.shape)).as_quat()
    stamps = T0 + index * 1_000_000
    zero = np.zeros((count, 3))
    return stream_encoders.numpy_to_odometry_batch(stamps, positions, quat, zero, zero,
                                                   'odom', 'base_link'), stamps


def push(live, batch, stamps, size):
    """Push ``batch`` ``size`` messages at a time, encoding every step's samples."""
    output = OUTPUTS['odometry']
    for lo in range(0, len(batch), size):
        step = live.push(batch[lo:lo + size], stamps[lo:lo + size])
        if step.grid is not None:
            output.encode(step.grid, live.frames)


def per_message(length, batch_size, repeats):
    """CPU seconds per message over the last ``TIMED`` messages of a stream of ``length``."""
    rng = np.random.default_rng(0)
    prefix = length - TIMED if length > TIMED else 0
    head = [messages(lo, min(PREFIX_BATCH, prefix - lo), rng)
            for lo in range(0, prefix, PREFIX_BATCH)]
    tail, tail_stamps = messages(prefix, min(length, TIMED) if prefix else length, rng)
    best = np.inf
    for _ in range(repeats):
        live = LiveStream(OPTIONS)
        for batch, stamps in head:
            push(live, batch, stamps, PREFIX_BATCH)
        start = time.process_time()
        push(live, tail, tail_stamps, batch_size)
        best = min(best, (time.process_time() - start) / len(tail))
    return best


def main(argv=None):
    """Print the table of CPU per message, and the ratios."""
    parser = argparse.ArgumentParser(description=__doc__.split('\n\n')[0])
    parser.add_argument('--batch', type=int, default=4)
    parser.add_argument('--repeats', type=int, default=5)
    parser.add_argument('--smoke', action='store_true')
    args = parser.parse_args(argv)
    lengths = (1_000, 3_000) if args.smoke else (1_000, 100_000, 1_000_000)
    repeats = 1 if args.smoke else args.repeats
    # The kernels are loaded from the cache before anything is timed.
    per_message(1_000, args.batch, 1)
    results = {n: per_message(n, args.batch, repeats) for n in lengths}
    print(f'| poses | us per message, batches of {args.batch} |')
    print('|---|---|')
    for n, seconds in results.items():
        print(f'| {n} | {seconds * 1e6:.1f} |')
    for n in lengths[1:]:
        print(f'per message at {n} / at {lengths[0]} = {results[n] / results[lengths[0]]:.2f} '
              '(floor: <= 1.2)')
    bulk = per_message(lengths[-1], PREFIX_BATCH, repeats)
    print(f'batches of {PREFIX_BATCH}: {bulk * 1e6:.1f} us per message; batches of '
          f'{args.batch} / {PREFIX_BATCH} = {results[lengths[-1]] / bulk:.2f}')


if __name__ == '__main__':
    main()
