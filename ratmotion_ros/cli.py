"""Argument parsing shared by the console scripts: a usage error is ``ERROR: ...``, exit 1."""

import argparse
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
