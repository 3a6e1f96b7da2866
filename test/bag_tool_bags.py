# Copyright 2026 ratmotion_ros developers
#
# Licensed under the Apache License, Version 2.0 (the "License").

"""Small rosbag2 bags for the bag tool's tests: written with rosbags, or by hand in old formats."""

from pathlib import Path
import sqlite3

from message_types import STRING
from msg_adapters import cdr
from msg_adapters import Header
from msg_adapters.rosbags_msgs import TYPESTORE
import numpy as np
from ratmotion_ros.core import paper_example
from rosbags.interfaces import Qos
from rosbags.interfaces import QosDurability
from rosbags.interfaces import QosHistory
from rosbags.interfaces import QosLiveliness
from rosbags.interfaces import QosReliability
from rosbags.interfaces import QosTime
from rosbags.rosbag2 import Reader
from rosbags.rosbag2 import StoragePlugin
from rosbags.rosbag2 import Writer

STORAGES = {'sqlite3': StoragePlugin.SQLITE3, 'mcap': StoragePlugin.MCAP}
LATCHED = Qos(QosHistory.KEEP_LAST, 3, QosReliability.RELIABLE, QosDurability.TRANSIENT_LOCAL,
              QosTime(0, 0), QosTime(0, 0), QosLiveliness.AUTOMATIC, QosTime(0, 0), False)
BEST_EFFORT = Qos(QosHistory.KEEP_LAST, 5, QosReliability.BEST_EFFORT, QosDurability.VOLATILE,
                  QosTime(0, 0), QosTime(0, 0), QosLiveliness.AUTOMATIC, QosTime(0, 0), False)


def keyframes(count=9, shift=0.0):
    """Paper-example poses at ``count`` even knots of [shift, shift + 8]."""
    return paper_example.pose(np.linspace(shift, shift + 8.0, count))


def pose_array(count=9, shift=0.0, header=None):
    """CDR of a PoseArray of paper-example keyframes."""
    return cdr.numpy_to_pose_array(*keyframes(count, shift),
                                   Header(7, 8, 'world') if header is None else header)


def path(count=9, start_ns=1_700_000_000 * 10 ** 9, step_ns=250_000_000):
    """CDR of a Path of paper-example keyframes with stamps ``start + i step``."""
    stamps = start_ns + step_ns * np.arange(count)
    return cdr.numpy_to_path(*keyframes(count), stamps, Header.from_stamp_ns(start_ns, 'map'))


def string(text):
    """CDR of a std_msgs/String."""
    return bytes(TYPESTORE.serialize_cdr(TYPESTORE.types[STRING](data=text), STRING))


def write_bag(path, topics, storage='sqlite3', version=9):
    """
    Write a bag of raw messages with rosbags.

    ``topics`` is a list of ``(topic, msgtype, messages, qos)`` with messages a list of
    ``(timestamp_ns, data)``.
    """
    writer = Writer(path, version=version, storage_plugin=STORAGES[storage])
    writer.open()
    connections = [writer.add_connection(topic, msgtype, typestore=TYPESTORE,
                                         offered_qos_profiles=qos)
                   for topic, msgtype, _, qos in topics]
    stream = sorted((timestamp, index, data) for index, (_, _, messages, _) in enumerate(topics)
                    for timestamp, data in messages)
    for timestamp, index, data in stream:
        writer.write(connections[index], timestamp, data)
    writer.close()
    return Path(path)


def write_old_bag(path, topics, version):
    """
    Write a bag the way early rosbag2 releases did: no type hashes nor message definitions.

    Version 4 (Foxy) has a sqlite schema with QoS profiles as a YAML string; versions 1-3
    (Dashing, Eloquent) have none. ``topics`` is a list of ``(topic, msgtype, messages)``.
    """
    path = Path(path)
    path.mkdir()
    qos_column = ', offered_qos_profiles TEXT NOT NULL' if version >= 4 else ''
    database = sqlite3.connect(path / 'old_0.db3')
    database.execute('CREATE TABLE topics(id INTEGER PRIMARY KEY, name TEXT NOT NULL, '
                     f'type TEXT NOT NULL, serialization_format TEXT NOT NULL{qos_column})')
    database.execute('CREATE TABLE messages(id INTEGER PRIMARY KEY, topic_id INTEGER NOT NULL, '
                     'timestamp INTEGER NOT NULL, data BLOB NOT NULL)')
    qos_text = ('- history: 1\n  depth: 4\n  reliability: 1\n  durability: 1\n'
                '  deadline:\n    sec: 0\n    nsec: 0\n  lifespan:\n    sec: 0\n    nsec: 0\n'
                '  liveliness: 1\n  liveliness_lease_duration:\n    sec: 0\n    nsec: 0\n'
                '  avoid_ros_namespace_conventions: false')
    entries, count, times = [], 0, []
    for topic_id, (topic, msgtype, messages) in enumerate(topics, 1):
        row = (topic_id, topic, msgtype, 'cdr') + ((qos_text,) if version >= 4 else ())
        database.execute(f'INSERT INTO topics VALUES ({", ".join("?" * len(row))})', row)
        for timestamp, data in messages:
            database.execute('INSERT INTO messages(topic_id, timestamp, data) VALUES (?, ?, ?)',
                             (topic_id, timestamp, data))
            times.append(timestamp)
        escaped = qos_text.replace('\n', '\\n')
        qos_entry = f'        offered_qos_profiles: "{escaped}"\n' if version >= 4 else ''
        entries.append(f'    - topic_metadata:\n        name: {topic}\n        type: {msgtype}\n'
                       f'        serialization_format: cdr\n{qos_entry}'
                       f'      message_count: {len(messages)}\n')
        count += len(messages)
    database.commit()
    database.close()
    metadata = (
        'rosbag2_bagfile_information:\n'
        f'  version: {version}\n'
        '  storage_identifier: sqlite3\n'
        '  relative_file_paths:\n    - old_0.db3\n'
        f'  duration:\n    nanoseconds: {max(times) - min(times)}\n'
        f'  starting_time:\n    nanoseconds_since_epoch: {min(times)}\n'
        f'  message_count: {count}\n'
        '  topics_with_message_count:\n' + ''.join(entries) +
        '  compression_format: ""\n  compression_mode: ""\n')
    (path / 'metadata.yaml').write_text(metadata)
    return path


def read_bag(path):
    """Map topic -> (connection, [(timestamp_ns, bytes)]) of every message in a bag."""
    topics = {}
    with Reader(path) as reader:
        for connection in reader.connections:
            topics[connection.topic] = (connection, [])
        for connection, timestamp, data in reader.messages():
            topics[connection.topic][1].append((timestamp, bytes(data)))
    return topics
