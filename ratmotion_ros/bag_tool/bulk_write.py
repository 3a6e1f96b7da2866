"""
Many messages of one connection written with one storage call, as ``Writer.write`` each.

:func:`write_messages` gives the bag that a loop of ``writer.write(connection, stamp, data)``
over the same messages gives: the same rows of the ``messages`` table in the same order, the
same message counts and times in ``metadata.yaml``. For a sqlite3 bag it inserts the messages
with one ``executemany`` instead of one ``execute`` each; every other bag (mcap, or messages
compressed one by one) is written by that loop.

The sqlite3 path relies on these internals of ``rosbags.rosbag2`` (rosbags==0.11.9, pinned in
requirements.txt; ``writer.py`` and ``storage_sqlite3.py``), which ``Writer.write`` itself
uses:

- ``Writer.storage``, the open storage, a ``Sqlite3Writer`` whose ``cursor`` runs
  ``INSERT INTO messages (topic_id, timestamp, data) VALUES(?, ?, ?)`` per message;
- ``Writer.compression_mode``: only ``CompressionMode.MESSAGE`` changes a message's bytes
  before the storage writes them (the file and storage modes compress at close);
- ``Writer.connections``, the connections added, and ``Writer.counts``, ``min_timestamp`` and
  ``max_timestamp``, which ``Writer.close`` writes to ``metadata.yaml``.

``test/test_bag_tool_bulk_write.py`` checks that both paths give identical bags.
"""

from itertools import repeat

from rosbags.rosbag2.enums import CompressionMode
from rosbags.rosbag2.storage_sqlite3 import Sqlite3Writer

# The statement of Sqlite3Writer.write.
_INSERT = 'INSERT INTO messages (topic_id, timestamp, data) VALUES(?, ?, ?)'


def write_messages(writer, connection, stamps, messages):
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
    storage.cursor.executemany(_INSERT, zip(repeat(connection.id), stamps, messages))
    writer.counts[connection.id] += len(messages)
    writer.min_timestamp = min(writer.min_timestamp, min(stamps))
    writer.max_timestamp = max(writer.max_timestamp, max(stamps))
