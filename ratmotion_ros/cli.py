"""
What the console scripts share: usage errors and output on stdout.

A usage error is ``ERROR: ...`` on stderr and exit status 1. A script's report on stdout goes
through :func:`print_report`, so that a reader that stops early (``ratmotion_bag ... | head -1``)
loses the rest of the report, never the run or its exit status.
"""

import argparse
import os
import sys


class _UsageError(Exception):
    """An argument argparse rejected."""


class ArgumentParser(argparse.ArgumentParser):
    """``argparse.ArgumentParser`` whose errors ``parse_or_report`` turns into exit code 1."""

    def error(self, message):
        # argparse would exit 2 with its own prefix; the tools' contract is ERROR and exit 1.
        raise _UsageError(message)


def parse_or_report(parser, argv):
    """
    Parse ``argv``; on a usage error print the usage and ``ERROR: ...`` to stderr.

    Parameters
    ----------
    parser : ArgumentParser
        The script's parser.
    argv : list of str or None
        Arguments without the program name; ``sys.argv[1:]`` if None.

    Returns
    -------
    argparse.Namespace or None
        None after a usage error, for the caller to return 1.

    """
    try:
        return parser.parse_args(argv)
    except _UsageError as error:
        parser.print_usage(sys.stderr)
        print(f'ERROR: {error}', file=sys.stderr)
        return None


def print_report(text):
    """
    Print ``text`` to stdout; when the reader has closed the pipe, drop it silently.

    Parameters
    ----------
    text : str
        The report, without the final newline.

    """
    try:
        print(text, flush=True)
    except BrokenPipeError:
        # Later writes, and the interpreter's flush at exit, go nowhere instead of raising
        # again (the recipe of the Python documentation's note on SIGPIPE).
        devnull = os.open(os.devnull, os.O_WRONLY)
        os.dup2(devnull, sys.stdout.fileno())
        os.close(devnull)
