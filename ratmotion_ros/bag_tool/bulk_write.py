"""
Many messages of one connection written with one storage call, as ``Writer.write`` each.

:func:`write_messages` gives the bag that a loop of ``writer.write(connection, stamp, data)``
over the same messages gives: the same rows of the ``messages`` table in the same order, the
same message counts and times in ``metadata.yaml``. For a sqlite3 bag it inserts the messages
with one ``executemany`` of a statement that inserts ``ROWS_PER_STATEMENT`` rows at a time
(a multi-row ``VALUES``, rows in message order, so that the table gets the same rows and ids
as one ``INSERT`` per message gives), instead of one ``execute`` each; every other bag (mcap,
or messages compressed one by one) is written by that loop.

The sqlite3 path relies on these internals of ``rosbags.rosbag2`` (rosbags==0.11.9, pinned in
requirements.txt; ``writer.py`` and ``storage_sqlite3.py``), which ``Writer.write`` itself
uses:

- ``Writer.storage``, the open storage, a ``Sqlite3Writer`` whose ``cursor`` runs
  ``INSERT INTO messages (topic_id, timestamp, data) VALUES(?, ?, ?)`` per message, in the
  transaction that ``Writer.close`` commits;
- ``Writer.compression_mode``: only ``CompressionMode.MESSAGE`` changes a message's bytes
  before the storage writes them (the file and storage modes compress at close);
- ``Writer.connections``, the connections added, and ``Writer.counts``, ``min_timestamp`` and
  ``max_timestamp``, which ``Writer.close`` writes to ``metadata.yaml``.

``test/test_bag_tool_bulk_write.py`` checks that both paths give identical bags.
"""

from functools import lru_cache
from itertools import repeat

from rosbags.rosbag2.enums import CompressionMode
from rosbags.rosbag2.storage_sqlite3 import Sqlite3Writer

# Rows inserted by one statement: 256 rows of 3 parameters are 768 parameters, under 999, the
# smallest default SQLITE_MAX_VARIABLE_NUMBER of any SQLite version (before 3.32).
ROWS_PER_STATEMENT = 256
_PARAMETERS_PER_ROW = 3


@lru_cache(maxsize=None)
def _insert(rows):
    """Return the statement inserting ``rows`` rows; for one row, Sqlite3Writer.write's own."""
    return ('INSERT INTO messages (topic_id, timestamp, data) VALUES'
            + ', '.join(['(?, ?, ?)'] * rows))


def write_messages(writer, connection, stamps, messages, *,
                   rows_per_statement=ROWS_PER_STATEMENT):
    """
    Write ``messages`` of ``connection`` in order, as ``writer.write`` would one by one.

    Parameters
    ----------
    writer : rosbags.rosbag2.Writer
        An open writer.
    connection : Connection
        One of ``writer``'s connections.
    stamps : list of int
        The messages' receive stamps (ns), Python ints.
    messages : list of bytes
        The serialized messages, as many as ``stamps``.
    rows_per_statement : int
        Rows of one sqlite3 ``INSERT``; 1 inserts them one by one, as ``Writer.write``.

    Raises
    ------
    WriterError
        As ``Writer.write``: the writer is not open, or ``connection`` is not its own.

    """
    if not messages:
        return
    storage = writer.storage
    if (not isinstance(storage, Sqlite3Writer)
            or writer.compression_mode == CompressionMode.MESSAGE
            or connection not in writer.connections):
        # Writer.write raises the error of a writer not open or a connection not its own.
        for stamp, data in zip(stamps, messages):
            writer.write(connection, stamp, data)
        return
    full = len(messages) - len(messages) % rows_per_statement
    # (topic_id, timestamp, data) of the first ``full`` rows, flat, in row order.
    parameters = [connection.id] * (_PARAMETERS_PER_ROW * full)
    parameters[1::_PARAMETERS_PER_ROW] = stamps[:full]
    parameters[2::_PARAMETERS_PER_ROW] = messages[:full]
    width = _PARAMETERS_PER_ROW * rows_per_statement
    storage.cursor.executemany(_insert(rows_per_statement),
                               (parameters[lo:lo + width] for lo in range(0, len(parameters),
                                                                          width)))
    storage.cursor.executemany(_insert(1), zip(repeat(connection.id), stamps[full:],
                                               messages[full:]))
    writer.counts[connection.id] += len(messages)
    writer.min_timestamp = min(writer.min_timestamp, min(stamps))
    writer.max_timestamp = max(writer.max_timestamp, max(stamps))
