"""write_messages gives the bag a loop of Writer.write gives, on every storage."""

from pathlib import Path
import sqlite3

from message_types import STRING
from msg_adapters.rosbags_msgs import TYPESTORE
import numpy as np
import pytest
from ratmotion_ros.bag_tool.bulk_write import ROWS_PER_STATEMENT
from ratmotion_ros.bag_tool.bulk_write import write_messages
from rosbags.rosbag2 import Reader
from rosbags.rosbag2 import StoragePlugin
from rosbags.rosbag2 import Writer
from rosbags.rosbag2 import WriterError
from rosbags.rosbag2.enums import CompressionFormat
from rosbags.rosbag2.enums import CompressionMode

T0 = 1_700_000_000_000_000_000


def _batches():
    """
    Two chunks of one topic, with a message of another topic between and after them.

    The first chunk is two statements of ``ROWS_PER_STATEMENT`` rows and some rows after them;
    the second is fewer rows than one statement.
    """
    rng = np.random.default_rng(7)
    first = 2 * ROWS_PER_STATEMENT + 9
    count = first + 180
    stamps = (T0 + np.cumsum(rng.integers(1, 1000, count))).tolist()
    data = [bytes(rng.integers(0, 256, int(n), dtype=np.uint8))
            for n in rng.integers(8, 64, count)]
    return [('out', stamps[:first], data[:first]),
            ('other', [stamps[first - 1]], [b'\x00\x01\x00\x00']),
            ('out', stamps[first:], data[first:]), ('out', [], []),
            ('other', [stamps[-1] + 5], [b'\x00\x01\x00\x00'])]


def _write(path, storage, bulk, compression=None, rows_per_statement=ROWS_PER_STATEMENT):
    writer = Writer(path, version=9, storage_plugin=storage)
    if compression is not None:
        writer.set_compression(compression, CompressionFormat.ZSTD)
    writer.open()
    connections = {'out': writer.add_connection('/out', STRING, typestore=TYPESTORE),
                   'other': writer.add_connection('/other', STRING, typestore=TYPESTORE)}
    for name, stamps, data in _batches():
        if bulk and name == 'out':
            write_messages(writer, connections[name], stamps, data,
                           rows_per_statement=rows_per_statement)
        else:
            for stamp, message in zip(stamps, data):
                writer.write(connections[name], stamp, message)
    writer.close()


def _bag_content(path):
    """Everything of a bag but its file names: metadata.yaml, and its messages in order."""
    path = Path(path)
    metadata = (path / 'metadata.yaml').read_text()
    databases = list(path.glob('*.db3'))
    if databases:
        with sqlite3.connect(databases[0]) as db:
            rows = db.execute('SELECT id, topic_id, timestamp, data FROM messages '
                              'ORDER BY id').fetchall()
    else:
        rows = [file.read_bytes() for file in sorted(path.glob('*.mcap'))]
    with Reader(path) as reader:
        messages = [(c.topic, t, bytes(d)) for c, t, d in reader.messages()]
    return metadata, rows, messages


@pytest.mark.parametrize('storage', [StoragePlugin.SQLITE3, StoragePlugin.MCAP])
@pytest.mark.parametrize('compression', [None, CompressionMode.MESSAGE, CompressionMode.FILE])
def test_write_messages_gives_the_bag_of_a_write_loop(tmp_path, storage, compression):
    _write(tmp_path / 'loop' / 'bag', storage, False, compression)
    _write(tmp_path / 'bulk' / 'bag', storage, True, compression)
    loop, bulk = _bag_content(tmp_path / 'loop' / 'bag'), _bag_content(tmp_path / 'bulk' / 'bag')
    assert bulk == loop
    # The batches' message counts and times reach metadata.yaml.
    count = 2 * ROWS_PER_STATEMENT + 9 + 180 + 2
    assert f'message_count: {count}' in loop[0]
    assert len(loop[2]) == count


@pytest.mark.parametrize('rows_per_statement', [1, 7, 1000])
def test_write_messages_gives_the_sqlite3_bag_of_a_write_loop_whatever_its_statements(
        tmp_path, rows_per_statement):
    _write(tmp_path / 'loop' / 'bag', StoragePlugin.SQLITE3, False)
    _write(tmp_path / 'bulk' / 'bag', StoragePlugin.SQLITE3, True,
           rows_per_statement=rows_per_statement)
    loop, bulk = _bag_content(tmp_path / 'loop' / 'bag'), _bag_content(tmp_path / 'bulk' / 'bag')
    assert bulk == loop


def test_write_messages_refuses_a_connection_of_another_writer(tmp_path):
    other = Writer(tmp_path / 'other', version=9)
    other.open()
    foreign = other.add_connection('/foreign', STRING, typestore=TYPESTORE)
    writer = Writer(tmp_path / 'bag', version=9)
    writer.open()
    writer.add_connection('/out', STRING, typestore=TYPESTORE)
    with pytest.raises(WriterError, match='unknown connection'):
        write_messages(writer, foreign, [T0], [b'\x00\x01\x00\x00'])
    writer.close()
    other.close()


def test_write_messages_refuses_a_writer_not_open(tmp_path):
    writer = Writer(tmp_path / 'bag', version=9)
    with pytest.raises(WriterError, match='not opened'):
        write_messages(writer, None, [T0], [b'\x00\x01\x00\x00'])
