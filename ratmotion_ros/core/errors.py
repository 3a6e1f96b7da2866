"""Error types raised by the numpy core."""


class MotionInputError(ValueError):
    """Input that no motion can be built from; the message names the offending argument."""
