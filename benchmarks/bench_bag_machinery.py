"""
Interleaved A/B of the bag tool's speed machinery: each piece on against off, pair by pair.

    .venv/bin/python benchmarks/bench_bag_machinery.py [--pairs 10] [--messages 1000]
        [--poses 100] [--samples-per-segment 10] [--storage sqlite3] [--smoke]

Pieces: ``allocator`` (glibc ``mallopt`` top pad of 64 MiB, set in the process),
``writeback`` (Linux ``sync_file_range`` after every batch written) and ``worker`` (one batch
converted on a worker thread while the one before is written). Every run is a fresh process
that converts a small bag first (imports, compiled kernels, caches) and then times
``process_bag`` on the benchmark's input (the one of ``bench_bag_tool.py``). For every piece
the pairs alternate which of the two runs first, so load from other processes falls on both
alike. Printed per pair: seconds without and with the piece and their ratio (without / with,
above 1 when the piece helps); then the median ratio. A piece earns its place with a median
of at least 1.15.
"""

import argparse
import ctypes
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

PIECES = ('allocator', 'writeback', 'worker')
# glibc malloc.h: the top pad parameter of mallopt.
M_TOP_PAD = -2
TOP_PAD_BYTES = 64 << 20
GAIN_FLOOR = 1.15


class _InlineExecutor:
    """A stand-in for the worker thread's executor: every task runs when it is submitted."""

    def __init__(self, *args, **kwargs):
        pass

    def submit(self, function, *args):
        from concurrent.futures import Future

        future = Future()
        try:
            future.set_result(function(*args))
        except BaseException as error:
            future.set_exception(error)
        return future

    def shutdown(self, cancel_futures=False):
        pass


def _configure(piece, on):
    """Switch ``piece`` on or off in this process; the other pieces are off."""
    from ratmotion_ros.bag_tool import processing

    active = {name: name == piece and on for name in PIECES}
    if active['allocator']:
        mallopt = ctypes.CDLL(None).mallopt
        mallopt.argtypes, mallopt.restype = (ctypes.c_int, ctypes.c_int), ctypes.c_int
        mallopt(M_TOP_PAD, TOP_PAD_BYTES)
    if not active['writeback']:
        processing.start_writeback = lambda bag_dir: 0
    if not active['worker']:
        processing.ThreadPoolExecutor = _InlineExecutor


def child(args):
    """Time one run of ``process_bag`` with ``args.piece`` on or off; print the seconds."""
    from ratmotion_ros.bag_tool.processing import process_bag

    _configure(args.piece, args.on == 'on')
    workdir = Path(args.workdir)
    process_bag(workdir / 'warm_up', workdir / f'warm_{args.tag}',
                samples_per_segment=args.samples_per_segment, storage=args.storage)
    start = time.perf_counter()
    process_bag(workdir / 'input', workdir / f'out_{args.tag}',
                samples_per_segment=args.samples_per_segment, storage=args.storage)
    print(f'{time.perf_counter() - start:.6f}')


def _timed(args, workdir, piece, on, tag):
    command = [sys.executable, __file__, '--child', piece, 'on' if on else 'off',
               '--workdir', str(workdir), '--tag', tag,
               '--samples-per-segment', str(args.samples_per_segment), '--storage', args.storage]
    result = subprocess.run(command, check=True, capture_output=True, text=True)
    for name in (f'warm_{tag}', f'out_{tag}'):
        shutil.rmtree(workdir / name, ignore_errors=True)
    return float(result.stdout.split()[-1])


def _parser():
    parser = argparse.ArgumentParser(description=__doc__.split('\n\n')[0].strip())
    parser.add_argument('--pairs', type=int, default=10)
    parser.add_argument('--messages', type=int, default=1000)
    parser.add_argument('--poses', type=int, default=100)
    parser.add_argument('--samples-per-segment', type=int, default=10)
    parser.add_argument('--storage', default='sqlite3', choices=('sqlite3', 'mcap'))
    parser.add_argument('--pieces', nargs='+', choices=PIECES, default=list(PIECES))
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
        args.pairs, args.messages, args.poses = 1, 20, 10
    from bench_bag_tool import make_input

    with tempfile.TemporaryDirectory() as tmp:
        workdir = Path(tmp)
        make_input(workdir / 'input', args.messages, args.poses, args.storage)
        make_input(workdir / 'warm_up', 10, args.poses, args.storage)
        print(f'{args.messages} PoseArray messages x {args.poses} keyframes, '
              f'{args.samples_per_segment} samples per segment, {args.storage}, '
              f'{args.pairs} interleaved pairs per piece, one fresh process per run')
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
