"""
Interleaved A/B of speed machinery for the bag tool: each piece on against off, pair by pair.

    .venv/bin/python benchmarks/bench_bag_machinery.py [--pairs 10] [--messages 1000]
        [--poses 100] [--samples-per-segment 10] [--storage sqlite3] [--pieces ...] [--smoke]

The pieces, each added to the plain tool (``process_bag``), which has none of them:

- ``allocator``: the library's opt-in ``allocator.keep_freed_memory()`` (glibc ``mallopt``
  top pad of 64 MiB), so freed memory stays at the top of the heap for the next batch instead
  of being returned to the kernel and faulted in again;
- ``writeback`` (rejected, re-implemented here): Linux
  ``sync_file_range(SYNC_FILE_RANGE_WRITE)`` on the bag's storage file after every batch
  written, so the disk works while the next batch is computed and the commit at the end waits
  for less;
- ``worker`` (rejected, re-implemented here): every batch decoded, solved, sampled and encoded
  on a worker thread while the batch before it is written on the main thread.

Every measurement is a fresh process that converts a small bag first (imports, compiled
kernels, caches) and then times ``process_bag`` on the benchmark's input (that of
``bench_bag_tool.py``) ``--runs`` times, reporting the best: ``--runs 1`` is the command's
case, one conversion per process; more runs are the case of a program that converts bag after
bag, and load from other processes inflates the best of them least. For every piece the pairs
alternate which of the two processes goes first, so load from other processes falls on both
alike. Printed per pair: seconds without and with the piece and their ratio (without / with,
above 1 when the piece helps); then the median ratio. A piece earns its place with a median
of at least 1.15 (doc/design-notes.md, Bag tool).
"""

import argparse
from concurrent.futures import ThreadPoolExecutor
import ctypes
import os
from pathlib import Path
import shutil
import statistics
import subprocess
import sys
import tempfile
import time

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))
sys.path.insert(0, str(ROOT / 'benchmarks'))

from ratmotion_ros.bag_tool import processing  # noqa: E402
from ratmotion_ros.bag_tool.allocator import keep_freed_memory  # noqa: E402

PIECES = ('allocator', 'writeback', 'worker')
# linux/fs.h: start writeback of the dirty pages of a range, without waiting for it.
SYNC_FILE_RANGE_WRITE = 2
GAIN_FLOOR = 1.15


def _sync_file_range():
    function = ctypes.CDLL(None, use_errno=True).sync_file_range
    function.argtypes = (ctypes.c_int, ctypes.c_int64, ctypes.c_int64, ctypes.c_uint)
    function.restype = ctypes.c_int
    return function


class _WritebackBatches(processing._BatchWriter):
    """After every batch written, start the writeback of the bag's storage files."""

    sync_file_range = None

    def write(self, held, conversions):
        super().write(held, conversions)
        for path in self.writer.path.iterdir():
            if path.suffix in ('.db3', '.mcap'):
                fd = os.open(path, os.O_RDONLY)
                try:
                    # Offset 0 and length 0: the whole file, however far it has grown.
                    self.sync_file_range(fd, 0, 0, SYNC_FILE_RANGE_WRITE)
                finally:
                    os.close(fd)


class _WorkerBatches(processing._BatchWriter):
    """Convert each batch on a worker thread while the main thread writes the one before."""

    def __init__(self, *args):
        super().__init__(*args)
        self.executor = ThreadPoolExecutor(max_workers=1)
        self.pending = None

    def add(self, connection, timestamp, data):
        self.held.append(processing._Held(connection.id in self.input_ids, connection.id,
                                          timestamp, data))
        self.held_bytes += len(data)
        if len(self.held) >= processing.BATCH_MESSAGES or \
                self.held_bytes >= processing.BATCH_BYTES:
            self._submit()

    def flush(self):
        # process_bag calls this once, after the last message read.
        self._submit()
        self._write_pending()
        self.executor.shutdown()

    def _submit(self):
        held, self.held, self.held_bytes = self.held, [], 0
        converting = self.executor.submit(lambda: list(self.convert(held)))
        self._write_pending()
        self.pending = held, converting

    def _write_pending(self):
        if self.pending is not None:
            (held, converting), self.pending = self.pending, None
            self.write(held, iter(converting.result()))


def _configure(piece, on):
    """Add ``piece`` to the tool in this process if ``on``."""
    if not on:
        return
    if piece == 'allocator':
        if not keep_freed_memory():
            raise OSError('the C library refused mallopt(M_TOP_PAD)')
    elif piece == 'writeback':
        _WritebackBatches.sync_file_range = _sync_file_range()
        processing._BatchWriter = _WritebackBatches
    else:
        processing._BatchWriter = _WorkerBatches


def child(args):
    """Print the best of ``args.runs`` runs of ``process_bag`` with ``args.piece`` on or off."""
    process_bag = processing.process_bag
    _configure(args.piece, args.on == 'on')
    workdir = Path(args.workdir)
    options = {'samples_per_segment': args.samples_per_segment, 'storage': args.storage}
    process_bag(workdir / 'warm_up', workdir / f'warm_{args.tag}', **options)
    times = []
    for run in range(args.runs):
        output = workdir / f'out_{args.tag}_{run}'
        start = time.perf_counter()
        process_bag(workdir / 'input', output, **options)
        times.append(time.perf_counter() - start)
        # Deleted, its pages are not written back during the next run.
        shutil.rmtree(output)
    print(f'{min(times):.6f}')


def _timed(args, workdir, piece, on, tag):
    command = [sys.executable, __file__, '--child', piece, 'on' if on else 'off',
               '--workdir', str(workdir), '--tag', tag, '--runs', str(args.runs),
               '--samples-per-segment', str(args.samples_per_segment), '--storage', args.storage]
    result = subprocess.run(command, check=True, capture_output=True, text=True)
    shutil.rmtree(workdir / f'warm_{tag}', ignore_errors=True)
    return float(result.stdout.split()[-1])


def _parser():
    parser = argparse.ArgumentParser(description=__doc__.split('\n\n')[0].strip())
    parser.add_argument('--pairs', type=int, default=10)
    parser.add_argument('--messages', type=int, default=1000)
    parser.add_argument('--poses', type=int, default=100)
    parser.add_argument('--samples-per-segment', type=int, default=10)
    parser.add_argument('--storage', default='sqlite3', choices=('sqlite3', 'mcap'))
    parser.add_argument('--pieces', nargs='+', choices=PIECES, default=list(PIECES))
    parser.add_argument('--runs', type=int, default=3, help='timed runs per process, best '
                        'taken (%(default)s)')
    parser.add_argument('--smoke', action='store_true',
                        help='tiny sizes, 1 pair: checks that the script runs')
    parser.add_argument('--child', nargs=2, metavar=('PIECE', 'ON'), help=argparse.SUPPRESS)
    parser.add_argument('--workdir', help=argparse.SUPPRESS)
    parser.add_argument('--tag', help=argparse.SUPPRESS)
    return parser


def main(argv=None):
    """Build the input once, run the pairs, print per-pair ratios and medians."""
    args = _parser().parse_args(argv)
    if args.child:
        args.piece, args.on = args.child
        child(args)
        return 0
    if args.smoke:
        args.pairs, args.messages, args.poses, args.runs = 1, 20, 10, 1
    from bench_bag_tool import make_input

    with tempfile.TemporaryDirectory() as tmp:
        workdir = Path(tmp)
        make_input(workdir / 'input', args.messages, args.poses, args.storage)
        make_input(workdir / 'warm_up', 10, args.poses, args.storage)
        print(f'{args.messages} PoseArray messages x {args.poses} keyframes, '
              f'{args.samples_per_segment} samples per segment, {args.storage}, '
              f'{args.pairs} interleaved pairs per piece, one fresh process each, best of '
              f'{args.runs} runs in it')
        # One untimed run first: it fills the compiled kernels' cache all runs then load.
        _timed(args, workdir, args.pieces[0], False, 'cache')
        medians = {}
        for piece in args.pieces:
            print(f'| {piece} pair | first | without s | with s | without / with |')
            print('|---|---|---|---|---|')
            ratios = []
            for pair in range(args.pairs):
                order = (False, True) if pair % 2 == 0 else (True, False)
                seconds = {on: _timed(args, workdir, piece, on, f'{piece}_{pair}_{on}')
                           for on in order}
                ratios.append(seconds[False] / seconds[True])
                print(f'| {pair + 1} | {"with" if order[0] else "without"} '
                      f'| {seconds[False]:.3f} | {seconds[True]:.3f} | {ratios[-1]:.3f} |')
            medians[piece] = statistics.median(ratios)
            print()
        for piece, median in medians.items():
            verdict = 'keep' if median >= GAIN_FLOOR else 'remove'
            print(f'{piece}: median without / with = {median:.3f} '
                  f'(keep at >= {GAIN_FLOOR}): {verdict}')
    return 0


if __name__ == '__main__':
    raise SystemExit(main())
