"""
``ratmotion_bag``: interpolate the keyframe messages of a rosbag2 bag into a new bag.

    ratmotion_bag INPUT_BAG OUTPUT_BAG [--topic /keyframes] [--output-topic /trajectory]
        [--scheme g2|g1|c2] [--samples-per-segment 20] [--storage sqlite3|mcap]
        [--copy-other-topics]

The command-line half; the work is :func:`ratmotion_ros.bag_tool.processing.process_bag`.
Exit status 0 on success, 1 with ``ERROR: ...`` on stderr for anything that stops the run,
130 when interrupted (no output is left behind then).
"""

import argparse
import sys
import time

from .allocator import keep_freed_memory
from .processing import BagToolError
from .processing import process_bag
from .processing import STORAGES
from ..cli import ArgumentParser
from ..cli import parse_or_report
from ..core import SCHEMES
from ..core.warm_up import warm_up

# Redraws of the progress line at most this often (s): a terminal is slow to scroll.
PROGRESS_PERIOD_S = 0.1
PROGRESS_WIDTH = 30


def _positive_int(text):
    try:
        value = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f'expected an integer >= 1, got {text!r}') from None
    if value < 1:
        raise argparse.ArgumentTypeError(f'expected an integer >= 1, got {value}')
    return value


def _parser():
    parser = ArgumentParser(
        prog='ratmotion_bag',
        description='Interpolate every geometry_msgs/PoseArray (knots 0..N) or nav_msgs/Path '
                    '(knots: pose stamps) message of a topic with a rational spline motion, '
                    'and write the dense trajectories to a new bag.')
    parser.add_argument('input_bag', metavar='INPUT_BAG',
                        help='rosbag2 directory (sqlite3 or mcap) or a .db3/.mcap file')
    parser.add_argument('output_bag', metavar='OUTPUT_BAG',
                        help='bag directory to create; must not exist')
    parser.add_argument('--topic', default='/keyframes', help='keyframe topic (%(default)s)')
    parser.add_argument('--output-topic', default='/trajectory',
                        help='trajectory topic, of the input type (%(default)s)')
    parser.add_argument('--scheme', default='g2', choices=SCHEMES,
                        help='interpolation scheme (%(default)s)')
    parser.add_argument('--samples-per-segment', type=_positive_int, default=20, metavar='S',
                        help='samples per segment: K + 1 keyframes give K * S + 1 poses '
                             '(%(default)s)')
    parser.add_argument('--storage', default='sqlite3', choices=tuple(STORAGES),
                        help='storage of the output bag (%(default)s)')
    parser.add_argument('--copy-other-topics', action='store_true',
                        help='also copy every topic but the keyframe topic, byte for byte')
    return parser


class _ProgressLine:
    """Progress bar redrawn in place (carriage return) on a terminal stream."""

    def __init__(self, stream):
        self.stream = stream
        self.last = 0.0
        self.drawn = False

    def __call__(self, done, total):
        now = time.monotonic()
        if done < total and now - self.last < PROGRESS_PERIOD_S:
            return
        self.last = now
        fraction = done / total if total else 1.0
        filled = int(round(fraction * PROGRESS_WIDTH))
        self.stream.write('\r[%s%s] %3d%% %d/%d messages' % (
            '#' * filled, '.' * (PROGRESS_WIDTH - filled), 100 * fraction, done, total))
        self.stream.flush()
        self.drawn = True

    def end(self):
        if self.drawn:
            self.stream.write('\n')
            self.stream.flush()


def format_summary(summary):
    """
    Render a BagSummary as the lines the tool prints.

    Parameters
    ----------
    summary : BagSummary
        The outcome of a run.

    Returns
    -------
    str
        Several lines, without a trailing newline.

    """
    lines = [
        f'wrote {summary.output_bag}: {summary.topic} ({summary.msgtype}) -> '
        f'{summary.output_topic}',
        f'  messages processed: {summary.processed}, written: {summary.written}, '
        f'skipped: {len(summary.skipped)}, trajectory poses: {summary.output_poses}',
    ]
    lines += [f'  skipped message {s.index} (t = {s.timestamp_ns} ns): {s.reason}'
              for s in summary.skipped]
    lines.append(f'  perturbed knots: {summary.perturbed_knots}, fallback segments: '
                 f'{summary.fallback_segments}, messages with either: '
                 f'{summary.adjusted_messages}')
    lines += [f'  warning: {text}' for text in summary.warnings]
    if summary.copied:
        lines.append(f'  other topics: {summary.copied} messages copied')
    lines.append(f'  elapsed: {summary.elapsed_s:.2f} s')
    return '\n'.join(lines)


def main(argv=None):
    """
    Run ``ratmotion_bag``.

    The process keeps freed heap memory for the next batch (``allocator.keep_freed_memory``).

    Parameters
    ----------
    argv : list of str, optional
        Arguments without the program name; ``sys.argv[1:]`` if omitted.

    Returns
    -------
    int
        0 on success, 1 on an error, 130 when interrupted.

    """
    args = parse_or_report(_parser(), argv)
    if args is None:
        return 1
    warm_up(lambda notice: print(notice, file=sys.stderr, flush=True), preload=False)
    progress = _ProgressLine(sys.stderr) if sys.stderr.isatty() else None
    keep_freed_memory()
    try:
        summary = process_bag(
            args.input_bag, args.output_bag, topic=args.topic, output_topic=args.output_topic,
            scheme=args.scheme, samples_per_segment=args.samples_per_segment,
            storage=args.storage, copy_other_topics=args.copy_other_topics, progress=progress)
    except BagToolError as error:
        _end(progress)
        print(f'ERROR: {error}', file=sys.stderr)
        return 1
    except KeyboardInterrupt:
        _end(progress)
        print(f'ERROR: interrupted; {args.output_bag} was not written', file=sys.stderr)
        return 130
    _end(progress)
    print(format_summary(summary))
    return 0


def _end(progress):
    if progress is not None:
        progress.end()


if __name__ == '__main__':
    sys.exit(main())
