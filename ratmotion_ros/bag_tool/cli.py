"""
``ratmotion_bag``: interpolate the keyframe messages or pose streams of a bag into a new bag.

    ratmotion_bag INPUT_BAG OUTPUT_BAG [--topic /keyframes] [--output-topic /trajectory]
        [--scheme g2|g1|c2] [--estimation auto|quartic|spline]
        [--samples-per-segment 20 | --rate HZ | --at-stamps TOPIC]
        [--output-type pose_array|path|pose_stamped|odometry|multi_dof|tf]
        [--stamps header|receive] [--frames PARENT CHILD] [--max-gap 0.5]
        [--child-frame base_link] [--lookahead K] [--storage sqlite3|mcap]
        [--max-output-bytes 268435456] [--copy-other-topics]

The command-line half; the work is :func:`ratmotion_ros.bag_tool.processing.process_bag`, with
the options of :class:`ratmotion_ros.bag_tool.options.BagOptions` by their flat names.
Exit status 0 on success; 1 with ``ERROR: ...`` on stderr for anything that stops the run; 2
(``EXIT_NOTHING_WRITTEN``) when the input was read but no output message could be written
(every message or motion skipped, an empty topic: the summary says why); 130 on SIGINT
(Ctrl-C) and 143 on SIGTERM. No output is left behind unless the status is 0. The summary goes
to stdout after the output is complete: a reader that closes the pipe early (``| head``) loses
the summary, not the output or the status.

The signal handlers are installed before the core and rosbags are imported, so a signal at
start-up is handled like one later on; :func:`main` restores the previous handlers on return.
"""

import argparse
import math
import signal
import sys
import threading
import time

from ..cli import ArgumentParser
from ..cli import parse_or_report
from ..cli import print_report
from ..limits import MAX_OUTPUT_BYTES

# Redraws of the progress line at most this often (s): a terminal is slow to scroll.
PROGRESS_PERIOD_S = 0.1
PROGRESS_WIDTH = 30
# Exit status of a run stopped by a signal: 128 + the signal's number, as a shell reports it.
EXIT_SIGINT = 128 + signal.SIGINT
EXIT_SIGTERM = 128 + signal.SIGTERM
# Exit status of a run that read its input and could write nothing.
EXIT_NOTHING_WRITTEN = 2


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


def _positive_float(text):
    try:
        value = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f'expected a number > 0, got {text!r}') from None
    if not math.isfinite(value) or value <= 0:
        raise argparse.ArgumentTypeError(f'expected a finite number > 0, got {text}')
    return value


def _parser(schemes, estimations, storages, output_types, stamps, max_gap_s, child_frame):
    parser = ArgumentParser(
        prog='ratmotion_bag',
        description='Interpolate every geometry_msgs/PoseArray (knots 0..N) or nav_msgs/Path '
                    '(knots: pose stamps) message of a topic with a rational spline motion, '
                    'or a whole stream of PoseStamped, PoseWithCovarianceStamped, Odometry, '
                    'TransformStamped or TFMessage messages as timed motions, and write the '
                    'dense trajectories to a new bag. Exit status: 0 written, 1 error, 2 '
                    'nothing could be written.')
    parser.add_argument('input_bag', metavar='INPUT_BAG',
                        help='rosbag2 directory (sqlite3 or mcap) or a .db3/.mcap file')
    parser.add_argument('output_bag', metavar='OUTPUT_BAG',
                        help='bag directory to create; must not exist')
    parser.add_argument('--topic', default='/keyframes',
                        help='keyframe or stream topic (%(default)s)')
    parser.add_argument('--output-topic', default='/trajectory',
                        help='trajectory topic (%(default)s)')
    parser.add_argument('--output-type', choices=output_types,
                        help='output message type: a PoseArray or Path topic gives its own '
                             'type only (any other is an error); a stream gives pose_stamped '
                             '(default: one per sample), odometry (twist in the child frame), '
                             'path or multi_dof (one per motion) or tf (one TFMessage per '
                             'sample)')
    parser.add_argument('--scheme', default='g2', choices=schemes,
                        help='interpolation scheme (%(default)s)')
    parser.add_argument('--estimation', default='auto', choices=estimations,
                        help='derivatives of the keyframes: quartic fits (exact, smooth '
                             'keyframes), C2 splines (recorded, noisy ones) or auto, chosen '
                             'per message (%(default)s)')
    resampling = parser.add_mutually_exclusive_group()
    resampling.add_argument('--samples-per-segment', type=_positive_int, default=20,
                            metavar='S',
                            help='samples per segment: K + 1 keyframes give K * S + 1 poses, '
                                 '2K * S + 1 with g1 (%(default)s)')
    resampling.add_argument('--rate', type=_positive_float, metavar='HZ',
                            help='stream: resample uniformly at HZ, on one grid from the '
                                 "stream's first stamp")
    resampling.add_argument('--at-stamps', metavar='TOPIC',
                            help="stream: resample at the stamps of TOPIC's messages (header "
                                 'stamps, or receive stamps with --stamps receive)')
    parser.add_argument('--stamps', choices=stamps,
                        help='stream: the stamps of the poses: header (default) or the '
                             "bag's receive times")
    parser.add_argument('--frames', nargs=2, metavar=('PARENT', 'CHILD'),
                        help='TFMessage or TransformStamped stream: the transform to follow '
                             '(required for TFMessage; a TFMessage topic without the pair '
                             'gives the chain joining the frames through it and /tf_static)')
    parser.add_argument('--max-gap', type=_positive_float, metavar='SECONDS',
                        help='stream: a longer interval between stamps splits the stream into '
                             f'separate motions ({max_gap_s:g})')
    parser.add_argument('--child-frame', metavar='FRAME',
                        help='PoseStamped or PoseWithCovarianceStamped stream: the moving '
                             f'frame for odometry, multi_dof and tf output ({child_frame})')
    parser.add_argument('--lookahead', type=_positive_int, metavar='K',
                        help='stream: fixed-lag resampling as the ratmotion node does it: the '
                             'data of each keyframe from the K keyframes on either side, each '
                             'segment built once (default: the whole motion at once)')
    parser.add_argument('--storage', default='sqlite3', choices=storages,
                        help='storage of the output bag (%(default)s)')
    parser.add_argument('--max-output-bytes', type=_positive_int, default=MAX_OUTPUT_BYTES,
                        metavar='B',
                        help='largest trajectory message, encoded; a keyframe message (or a '
                             'stream motion as path or multi_dof) whose trajectory would be '
                             'larger is skipped (%(default)s)')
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
    # A stream's output type is its own choice; a keyframe topic's is its input type.
    output_type = f' ({summary.output_msgtype})' if summary.stream is not None else ''
    lines = [
        f'{"wrote" if summary.written else "could not write"} {summary.output_bag}: '
        f'{summary.topic} ({summary.msgtype}) -> {summary.output_topic}{output_type}',
        f'  messages processed: {summary.processed}, written: {summary.written}, '
        f'skipped: {len(summary.skipped)}, trajectory poses: {summary.output_poses}',
    ]
    lines += [f'  skipped message {s.index} (t = {s.timestamp_ns} ns): {s.reason}'
              for s in summary.skipped]
    if summary.stream is not None:
        lines += _stream_lines(summary.stream)
    lines.append(f'  perturbed knots: {summary.perturbed_knots}, {_fallback_text(summary)}, '
                 f'{"messages" if summary.stream is None else "motions"} with either: '
                 f'{summary.adjusted_messages}')
    lines += [f'  warning: {text}' for text in summary.warnings]
    if summary.copied:
        lines.append(f'  other topics: {summary.copied} messages copied')
    lines.append(f'  elapsed: {summary.elapsed_s:.2f} s')
    return '\n'.join(lines)


def _fallback_text(summary):
    """Return the fallback segments by reason, the expected paths counted apart."""
    text = f'fallback segments: {summary.fallback_segments}'
    if summary.fallback_reasons:
        text += ' (' + ', '.join(f'{reason} {count}'
                                 for reason, count in summary.fallback_reasons) + ')'
    return (f'{text}; degenerate: {summary.degenerate_segments}; '
            f'pause: {summary.pause_segments}')


def _stream_lines(stream):
    lines = [
        f'  stream: {stream.keyframes} keyframes in {stream.motions} motions, '
        f'{stream.gaps} gaps over {stream.max_gap_s:g} s, {stream.single_poses} single poses '
        f'not interpolated; frames {stream.frames.frame_id!r} -> '
        f'{stream.frames.child_frame_id!r}',
        f'  duplicates dropped: {stream.duplicates}, conflicting stamps skipped: '
        f'{stream.conflict_stamps} ({stream.conflict_poses} poses)',
    ]
    if stream.dropped:
        lines.append(f'  poses dropped: {sum(count for _, count in stream.dropped)} ('
                     + ', '.join(f'{cause} {count}' for cause, count in stream.dropped) + ')')
    if stream.burst_hint:
        lines.append(f'  note: {stream.burst_hint}')
    lines += [_edge_line(edge) for edge in stream.edges]
    if stream.requested_stamps is not None:
        lines.append(f'  requested stamps: {stream.requested_stamps}, skipped (outside the '
                     f'motions or in a gap): {stream.skipped_stamps}')
    lines += [f'  skipped motion {m.index} ({m.keyframes} keyframes, t = {m.first_ns} .. '
              f'{m.last_ns} ns): {m.reason}' for m in stream.skipped_motions]
    return lines


def _edge_line(edge):
    # A chain's motions are where every dynamic edge has one: each edge's counts.
    step = (f'  chain edge {edge.parent!r} -> {edge.child!r}'
            f'{" (inverted)" if edge.inverted else ""}: ')
    if edge.static:
        return step + 'static'
    return step + (f'{edge.keyframes} keyframes in {edge.motions} motions, {edge.gaps} gaps, '
                   f'{edge.single_poses} single poses, {edge.duplicates} duplicates, '
                   f'{edge.conflict_stamps} conflicting stamps')


def _on_signal(signum, frame):
    # A second signal would interrupt the clean-up that the first one starts.
    for other in (signal.SIGINT, signal.SIGTERM):
        signal.signal(other, signal.SIG_IGN)
    raise KeyboardInterrupt if signum == signal.SIGINT else Terminated()


def _install_handlers(previous):
    """Route SIGINT and SIGTERM to ``_on_signal``; each handler replaced goes to ``previous``."""
    if threading.current_thread() is not threading.main_thread():
        return
    for signum in (signal.SIGINT, signal.SIGTERM):
        # A signal the parent made this process ignore (nohup, a background job) stays
        # ignored.
        if signal.getsignal(signum) is not signal.SIG_IGN:
            previous[signum] = signal.getsignal(signum)
            signal.signal(signum, _on_signal)


class _Run:
    """One invocation: parse, clean stale staging, process, report."""

    def __init__(self):
        self.progress = None

    def __call__(self, argv):
        # Imported here, after the signal handlers are in place: the core and rosbags take
        # most of the start-up.
        from . import processing
        from .errors import BagToolError
        from .errors import NothingWrittenError
        from .options import BagOptions
        from .options import OUTPUT_TYPES
        from .options import STORAGES
        from .staging import remove_stale_staging
        from ..core import ESTIMATIONS
        from ..core import SCHEMES
        from ..core.warm_up import warm_up
        from ..streams.poses import STAMPS
        from ..streams.resample import DEFAULT_CHILD_FRAME
        from ..streams.resample import DEFAULT_MAX_GAP_S

        args = parse_or_report(_parser(SCHEMES, ESTIMATIONS, tuple(STORAGES), OUTPUT_TYPES,
                                       STAMPS, DEFAULT_MAX_GAP_S, DEFAULT_CHILD_FRAME), argv)
        if args is None:
            return 1
        for removed in remove_stale_staging(args.output_bag):
            print(f'removed {removed.path}: staging directory of process {removed.pid}, which '
                  'no longer runs', file=sys.stderr)
        warm_up(lambda notice: print(notice, file=sys.stderr, flush=True), preload=False)
        self.progress = _ProgressLine(sys.stderr) if sys.stderr.isatty() else None
        options = {name: value for name, value in vars(args).items()
                   if name not in ('input_bag', 'output_bag')}
        try:
            summary = processing.process_bag(args.input_bag, args.output_bag,
                                             BagOptions.of(**options), self.progress)
        except NothingWrittenError as error:
            self.end_progress()
            print_report(format_summary(error.summary))
            print(f'ERROR: {error}', file=sys.stderr)
            return EXIT_NOTHING_WRITTEN
        except BagToolError as error:
            self.end_progress()
            print(f'ERROR: {error}', file=sys.stderr)
            return 1
        self.end_progress()
        print_report(format_summary(summary))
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
        0 on success, 1 on an error, 2 when nothing could be written, 130 on SIGINT, 143
        on SIGTERM.

    """
    run = _Run()
    previous = {}
    # Inside the try from the start: a signal that comes while the handlers are installed
    # is stopped like one later on.
    try:
        _install_handlers(previous)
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
