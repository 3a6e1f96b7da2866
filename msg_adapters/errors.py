"""Error types raised by the message adapters."""


class AdapterError(ValueError):
    """Values that cannot form the requested message; the text names the offending argument."""


class CdrError(AdapterError):
    """CDR bytes that are truncated, malformed or not of the expected message type."""
