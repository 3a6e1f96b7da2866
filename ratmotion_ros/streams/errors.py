"""The stream layer's error types."""


class StreamInputError(Exception):
    """A stream that cannot be read as asked: a frame pair missing, not named or unchained."""


class TfTreeError(ValueError):
    """Transforms that give no chain between two frames, or arrays that do not fit a chain."""
