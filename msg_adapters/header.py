"""The ``std_msgs/msg/Header`` value: a stamp and a frame id."""

from dataclasses import dataclass
import numbers
from typing import Optional

from msg_adapters.errors import AdapterError
from msg_adapters.stamps import INT32_MAX
from msg_adapters.stamps import INT32_MIN
from msg_adapters.stamps import NS_PER_S
from msg_adapters.stamps import UINT32_MAX


def _as_int(value, name, low, high):
    # Plain ints (every decoded header) skip the slower Integral check.
    if type(value) is int and low <= value <= high:
        return value
    # bool is an Integral, but a True stamp is a caller's mistake, not a time.
    if isinstance(value, bool) or not isinstance(value, numbers.Integral):
        raise AdapterError(f'{name} must be an integer, got {type(value).__name__} {value!r}')
    if not low <= value <= high:
        raise AdapterError(f'{name} must lie in [{low}, {high}], got {value}')
    return int(value)


@dataclass(frozen=True)
class Header:
    """
    Message header: stamp (``sec``, ``nanosec``) and ``frame_id``, as stored in a message.

    Attributes
    ----------
    sec : int
        Seconds of the stamp, int32 as in ``builtin_interfaces/msg/Time``.
    nanosec : int
        Nanoseconds of the stamp, uint32 as the field is stored. A decoded header's lie below
        10**9, as ``builtin_interfaces/msg/Time`` defines them (the decoders reject others);
        one built here is written as it is.
    frame_id : str
        Coordinate frame of the message.

    """

    sec: int = 0
    nanosec: int = 0
    frame_id: str = ''

    def __post_init__(self) -> None:
        """Check the field ranges and store plain Python ints."""
        # The dataclass is frozen; normalising numpy integers needs object.__setattr__.
        object.__setattr__(self, 'sec', _as_int(self.sec, 'sec', INT32_MIN, INT32_MAX))
        object.__setattr__(self, 'nanosec', _as_int(self.nanosec, 'nanosec', 0, UINT32_MAX))
        if not isinstance(self.frame_id, str):
            raise AdapterError(
                f'frame_id must be a str, got {type(self.frame_id).__name__} {self.frame_id!r}')

    @property
    def stamp_ns(self) -> int:
        """Stamp in integer nanoseconds, ``sec * 10**9 + nanosec``."""
        return self.sec * NS_PER_S + self.nanosec

    @classmethod
    def from_stamp_ns(cls, stamp_ns: int, frame_id: str = '') -> 'Header':
        """
        Build a header from a stamp in integer nanoseconds.

        Parameters
        ----------
        stamp_ns : int
            Stamp in nanoseconds; ``sec`` is its floor in seconds, ``nanosec`` the remainder.
        frame_id : str
            Coordinate frame.

        Returns
        -------
        Header
            The header, ``nanosec`` in ``[0, 10**9)``.

        """
        if isinstance(stamp_ns, bool) or not isinstance(stamp_ns, numbers.Integral):
            raise AdapterError(
                f'stamp_ns must be an integer, got {type(stamp_ns).__name__} {stamp_ns!r}')
        sec, nanosec = divmod(int(stamp_ns), NS_PER_S)
        return cls(sec, nanosec, frame_id)


def check_header(header: object) -> None:
    """
    Reject anything but a :class:`Header` where a message header is expected.

    Parameters
    ----------
    header : Header
        The value given as a header.

    Raises
    ------
    AdapterError
        ``header`` is not a Header.

    """
    if not isinstance(header, Header):
        raise AdapterError(f'header must be a Header, got {type(header).__name__}')


def header_or_default(header: Optional[Header]) -> Header:
    """
    Return the header that an encoder or builder writes for its ``header`` argument.

    Parameters
    ----------
    header : Header or None
        The caller's header; None stands for stamp 0 and an empty frame id.

    Returns
    -------
    Header
        ``header``, or ``Header()`` for None.

    Raises
    ------
    AdapterError
        ``header`` is neither None nor a Header.

    """
    header = Header() if header is None else header
    check_header(header)
    return header
