"""
``ratmotion_bag``: interpolate the keyframe messages of a rosbag2 bag into a new bag.

    ratmotion_bag INPUT_BAG OUTPUT_BAG [--topic /keyframes] [--output-topic /trajectory]
        [--scheme g2|g1|c2] [--estimation auto|quartic|spline] [--samples-per-segment 20]
        [--storage sqlite3|mcap]
        [--max-output-bytes 268435456] [--copy-other-topics]

The command-line half; the work is :func:`ratmotion_ros.bag_tool.processing.process_bag`.
Exit status 0 on success, 1 with ``ERROR: ...`` on stderr for anything that stops the run,
130 on SIGINT (Ctrl-C) and 143 on SIGTERM; no output is left behind then.

The signal handlers are installed before the core and rosbags are imported, so a signal at
start-up is handled like one later on; :func:`main` restores the previous handlers on return.
"""

import argparse
import signal
import sys
import threading
import time

from ..cli import ArgumentParser
from ..cli import parse_or_report
from ..limits import MAX_OUTPUT_BYTES

# Redraws of the progress line at most this often (s): a terminal is slow to scroll.
PROGRESS_PERIOD_S = 0.1
PROGRESS_WIDTH = 30
# Exit status of a run stopped by a signal: 128 + the signal's number, as a shell reports it.
EXIT_SIGINT = 128 + signal.SIGINT
EXIT_SIGTERM = 128 + signal.SIGTERM


class Terminated(BaseException):
    """SIGTERM, raised in the main thread as KeyboardInterrupt is for SIGINT."""


def _positive_int(text):
    try:
        value = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f'expected an integer >= 1, got {text!r}') from None
    if value < 1:
        raise argparse.ArgumentTypeError(f'expected an integer >= 1, got {value}')
    return value


def _parser(schemes, estimations, storages):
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
    parser.add_argument('--scheme', default='g2', choices=schemes,
                        help='interpolation scheme (%(default)s)')
    parser.add_argument('--estimation', default='auto', choices=estimations,
                        help='derivatives of the keyframes: quartic fits (exact, smooth '
                             'keyframes), C2 splines (recorded, noisy ones) or auto, chosen '
                             'per message (%(default)s)')
    parser.add_argument('--samples-per-segment', type=_positive_int, default=20, metavar='S',
                        help='samples per segment: K + 1 keyframes give K * S + 1 poses '
                             '(%(default)s)')
    parser.add_argument('--storage', default='sqlite3', choices=storages,
                        help='storage of the output bag (%(default)s)')
    parser.add_argument('--max-output-bytes', type=_positive_int, default=MAX_OUTPUT_BYTES,
                        metavar='B',
                        help='largest trajectory message, encoded; a keyframe message whose '
                             'trajectory would be larger is skipped (%(default)s)')
    parser.add_argument('--copy-other-topics', action='store_true',
                        help='also copy every topic but the keyframe topic, byte for byte')
    return parser


class _ProgressLine:
    """Progress bar redrawn in place (carriage return) on a terminal stream."""

    def __init__(self, stream, clock=time.monotonic):
        self.stream = stream
        self.clock = clock
        self.last = None
        self.drawn = False

    def __call__(self, done, total):
        now = self.clock()
        if done < total and self.last is not None and now - self.last < PROGRESS_PERIOD_S:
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


def _on_signal(signum, frame):
    # A second signal would interrupt the clean-up that the first one starts.
    for other in (signal.SIGINT, signal.SIGTERM):
        signal.signal(other, signal.SIG_IGN)
    raise KeyboardInterrupt if signum == signal.SIGINT else Terminated()


def _install_handlers():
    """Route SIGINT and SIGTERM to ``_on_signal``; return the handlers to restore."""
    if threading.current_thread() is not threading.main_thread():
        return {}
    # A signal the parent made this process ignore (nohup, a background job) stays ignored.
    return {signum: signal.signal(signum, _on_signal)
            for signum in (signal.SIGINT, signal.SIGTERM)
            if signal.getsignal(signum) is not signal.SIG_IGN}


class _Run:
    """One invocation: parse, clean stale staging, process, report."""

    def __init__(self):
        self.progress = None

    def __call__(self, argv):
        # Imported here, after the signal handlers are in place: the core and rosbags take
        # most of the start-up.
        from . import processing
        from ..core import ESTIMATIONS
        from ..core import SCHEMES
        from ..core.warm_up import warm_up

        args = parse_or_report(_parser(SCHEMES, ESTIMATIONS, tuple(processing.STORAGES)), argv)
        if args is None:
            return 1
        for removed in processing.remove_stale_staging(args.output_bag):
            print(f'removed {removed.path}: staging directory of process {removed.pid}, which '
                  'no longer runs', file=sys.stderr)
        warm_up(lambda notice: print(notice, file=sys.stderr, flush=True), preload=False)
        self.progress = _ProgressLine(sys.stderr) if sys.stderr.isatty() else None
        try:
            summary = processing.process_bag(
                args.input_bag, args.output_bag, topic=args.topic,
                output_topic=args.output_topic, scheme=args.scheme, estimation=args.estimation,
                samples_per_segment=args.samples_per_segment, storage=args.storage,
                copy_other_topics=args.copy_other_topics,
                max_output_bytes=args.max_output_bytes, progress=self.progress)
        except processing.BagToolError as error:
            self.end_progress()
            print(f'ERROR: {error}', file=sys.stderr)
            return 1
        self.end_progress()
        print(format_summary(summary))
        return 0

    def end_progress(self):
        if self.progress is not None:
            self.progress.end()

    def stopped(self, what, status):
        self.end_progress()
        print(f'ERROR: {what}; nothing was written', file=sys.stderr)
        return status


def main(argv=None):
    """
    Run ``ratmotion_bag``.

    Parameters
    ----------
    argv : list of str, optional
        Arguments without the program name; ``sys.argv[1:]`` if omitted.

    Returns
    -------
    int
        0 on success, 1 on an error, 130 on SIGINT, 143 on SIGTERM.

    """
    previous = _install_handlers()
    run = _Run()
    try:
        return run(argv)
    except KeyboardInterrupt:
        return run.stopped('interrupted (SIGINT)', EXIT_SIGINT)
    except Terminated:
        return run.stopped('terminated (SIGTERM)', EXIT_SIGTERM)
    finally:
        for signum, handler in previous.items():
            signal.signal(signum, handler)


if __name__ == '__main__':
    sys.exit(main())
