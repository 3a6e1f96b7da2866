"""The bag tool's error types: what stops a run, and a run that wrote nothing."""


class BagToolError(Exception):
    """A run that cannot start or finish: bad arguments, unreadable input, unwritable output."""


class NothingWrittenError(BagToolError):
    """
    A run that read its input but could write no output message; no output bag is left.

    Attributes
    ----------
    summary : BagSummary
        What the run found, with every message or motion skipped and why.

    """

    def __init__(self, summary):
        hint = summary.stream.burst_hint if summary.stream is not None else ''
        super().__init__(f'no output message could be written to {summary.output_topic}; no '
                         f'output bag was left at {summary.output_bag}'
                         + (f' ({hint})' if hint else ''))
        self.summary = summary
