"""
Interleaved A/B of ``bulk_write.write_messages`` against a loop of ``Writer.write``.

    .venv/bin/python benchmarks/bench_bulk_write.py [--messages 400000] [--size 724]
        [--chunk 65536] [--storage sqlite3] [--pairs 7] [--smoke]

Both write ``--messages`` messages of ``--size`` bytes (distinct, pre-built) at increasing
stamps to a new bag of one connection, in chunks of ``--chunk`` messages as the bag tool's
stream path hands them over (open, write, close timed): ``loop`` calls
``writer.write(connection, stamp, data)`` per message, ``bulk`` calls ``write_messages`` per
chunk. The pairs alternate which variant goes first, so that load from other processes falls
on both alike; every output is deleted after its run. Printed per pair: seconds of each and
their ratio (loop / bulk, above 1 when ``write_messages`` helps), then the medians.
``--smoke`` writes 5,000 messages, one pair, to check that the script runs.
"""

import argparse
from pathlib import Path
import shutil
import statistics
import sys
import tempfile
import time

sys.path.insert(0, str(Path(__file__).resolve().parent.parent))

from msg_adapters.rosbags_msgs import TYPESTORE  # noqa: E402
import numpy as np  # noqa: E402
from ratmotion_ros.bag_tool.bulk_write import write_messages  # noqa: E402
from ratmotion_ros.bag_tool.options import STORAGES  # noqa: E402
from rosbags.rosbag2 import Writer  # noqa: E402

ODOMETRY = 'nav_msgs/msg/Odometry'
T0 = 1_700_000_000_000_000_000


def _chunks(messages, size, chunk):
    """Pre-built chunks of ``(stamps, messages)``, as the stream path yields them."""
    rng = np.random.default_rng(3)
    stamps = (T0 + 5_000_000 * np.arange(messages, dtype=np.int64)).tolist()
    block = rng.integers(0, 256, (messages, size), dtype=np.uint8)
    data = [row.tobytes() for row in block]
    return [(stamps[lo:lo + chunk], data[lo:lo + chunk]) for lo in range(0, messages, chunk)]


def _loop(writer, connection, stamps, data):
    for stamp, message in zip(stamps, data):
        writer.write(connection, stamp, message)


def _run(write, path, storage, chunks):
    start = time.perf_counter()
    writer = Writer(path, version=9, storage_plugin=STORAGES[storage])
    writer.open()
    connection = writer.add_connection('/trajectory', ODOMETRY, typestore=TYPESTORE)
    for stamps, data in chunks:
        write(writer, connection, stamps, data)
    writer.close()
    seconds = time.perf_counter() - start
    shutil.rmtree(path)
    return seconds


def main(argv=None):
    """Time both variants pair by pair; print each pair and the medians."""
    parser = argparse.ArgumentParser(description=__doc__.split('\n\n')[0].strip())
    parser.add_argument('--messages', type=int, default=400_000)
    parser.add_argument('--size', type=int, default=724)
    parser.add_argument('--chunk', type=int, default=65_536)
    parser.add_argument('--storage', default='sqlite3', choices=tuple(STORAGES))
    parser.add_argument('--pairs', type=int, default=7)
    parser.add_argument('--smoke', action='store_true',
                        help='5,000 messages, one pair: checks that the script runs')
    args = parser.parse_args(argv)
    if args.smoke:
        args.messages, args.pairs = 5000, 1
    chunks = _chunks(args.messages, args.size, args.chunk)
    variants = {'loop': _loop, 'bulk': write_messages}
    print(f'{args.messages} messages of {args.size} bytes in chunks of {args.chunk}, '
          f'{args.storage}, {args.pairs} pairs')
    print('| pair | loop s | bulk s | loop / bulk |')
    print('|---|---|---|---|')
    times = {name: [] for name in variants}
    ratios = []
    with tempfile.TemporaryDirectory() as tmp:
        for pair in range(args.pairs):
            order = list(variants) if pair % 2 == 0 else list(reversed(variants))
            for name in order:
                times[name].append(_run(variants[name], Path(tmp) / 'out', args.storage,
                                        chunks))
            ratios.append(times['loop'][-1] / times['bulk'][-1])
            print(f'| {pair} | {times["loop"][-1]:.3f} | {times["bulk"][-1]:.3f} | '
                  f'{ratios[-1]:.3f} |')
    print(f'median loop {statistics.median(times["loop"]):.3f} s, bulk '
          f'{statistics.median(times["bulk"]):.3f} s; median loop / bulk = '
          f'{statistics.median(ratios):.3f}')


if __name__ == '__main__':
    raise SystemExit(main())
