"""
Interleaved A/B of the stream path's write machinery: rows per INSERT, samples per chunk.

    .venv/bin/python benchmarks/bench_stream_write.py [--messages 100000] [--input-rate 50]
        [--rate 200] [--pairs 5] [--smoke]

The run is that of ``bench_streams.py``: ``process_bag`` resamples an Odometry stream of
``--messages`` messages at ``--input-rate`` Hz to ``--rate`` Hz as Odometry, into a sqlite3
bag. Four variants, each round running every one once in a rotated order (so that load from
other processes falls on all alike; every output is deleted after its run):

- ``one row, 65536``: one INSERT per message (``rows_per_statement=1``), chunks of 65536
  samples;
- ``one row, chunk``: one INSERT per message, chunks of ``streams.CHUNK_SAMPLES``;
- ``rows, 65536``: ``write_messages``' own ``ROWS_PER_STATEMENT`` rows per INSERT, chunks of
  65536 samples;
- ``current``: ``ROWS_PER_STATEMENT`` rows per INSERT, chunks of ``CHUNK_SAMPLES``.

The variants are set through ``streams.CHUNK_SAMPLES`` and the ``rows_per_statement``
argument of ``write_messages``; every variant writes the same bag. Printed per round: wall
seconds of each; then the medians, and the median ratios of the others to ``current``
(above 1 when the current machinery helps).
``--smoke`` runs 2,000 messages, one round, to check that the script runs.
"""

from functools import partial
from pathlib import Path
import shutil
import statistics
import sys
import tempfile
import time

sys.path.insert(0, str(Path(__file__).resolve().parent.parent))
sys.path.insert(0, str(Path(__file__).resolve().parent))

from bench_streams import make_input  # noqa: E402
from bench_streams import stream_parser  # noqa: E402
from bench_streams import TOPIC  # noqa: E402
from ratmotion_ros.bag_tool import bulk_write  # noqa: E402
from ratmotion_ros.bag_tool import processing  # noqa: E402
from ratmotion_ros.bag_tool.options import BagOptions  # noqa: E402
from ratmotion_ros.core.warm_up import warm_up  # noqa: E402
from ratmotion_ros.streams import resample as streams  # noqa: E402

CURRENT = 'current'
# Last: the variant the others are compared with.
VARIANTS = {
    'one row, 65536': (1, 1 << 16),
    'one row, chunk': (1, streams.CHUNK_SAMPLES),
    'rows, 65536': (bulk_write.ROWS_PER_STATEMENT, 1 << 16),
    CURRENT: (bulk_write.ROWS_PER_STATEMENT, streams.CHUNK_SAMPLES),
}


def _run(input_bag, output_bag, rate, rows_per_statement, chunk_samples):
    """Time one ``process_bag`` with the variant's machinery; restore the defaults after."""
    streams.CHUNK_SAMPLES = chunk_samples
    processing.write_messages = partial(bulk_write.write_messages,
                                        rows_per_statement=rows_per_statement)
    try:
        start = time.perf_counter()
        processing.process_bag(input_bag, output_bag, BagOptions.of(
            topic=TOPIC, rate=float(rate), output_type='odometry', storage='sqlite3'))
        return time.perf_counter() - start
    finally:
        streams.CHUNK_SAMPLES = VARIANTS[CURRENT][1]
        processing.write_messages = bulk_write.write_messages
        shutil.rmtree(output_bag, ignore_errors=True)


def main(argv=None):
    """Time every variant round by round; print each round, the medians and the ratios."""
    parser = stream_parser(__doc__)
    parser.add_argument('--pairs', type=int, default=5, help='rounds of every variant')
    parser.add_argument('--smoke', action='store_true',
                        help='2,000 messages, one round: checks that the script runs')
    args = parser.parse_args(argv)
    if args.smoke:
        args.messages, args.pairs = 2000, 1
    warm_up(lambda notice: print(notice, file=sys.stderr), preload=True)
    names = list(VARIANTS)
    times = {name: [] for name in names}
    print(f'{args.messages} Odometry messages at {args.input_rate:g} Hz to {args.rate} Hz, '
          f'sqlite3, {args.pairs} rounds')
    print('| round | ' + ' | '.join(f'{name} s' for name in names) + ' |')
    print('|---' * (len(names) + 1) + '|')
    with tempfile.TemporaryDirectory() as tmp:
        input_bag = Path(tmp) / 'input'
        make_input(input_bag, args.messages, args.input_rate, 'sqlite3')
        for index in range(args.pairs):
            order = names[index % len(names):] + names[:index % len(names)]
            for name in order:
                times[name].append(_run(input_bag, Path(tmp) / 'out', args.rate,
                                        *VARIANTS[name]))
            print(f'| {index} | ' + ' | '.join(f'{times[name][-1]:.3f}' for name in names)
                  + ' |')
    for name in names:
        print(f'{name}: median {statistics.median(times[name]):.3f} s')
    for name in names[:-1]:
        ratios = [a / b for a, b in zip(times[name], times[CURRENT])]
        print(f'median {name} / {CURRENT} = {statistics.median(ratios):.3f}')


if __name__ == '__main__':
    raise SystemExit(main())
