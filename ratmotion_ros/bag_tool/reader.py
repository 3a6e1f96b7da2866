"""
The input bag: opened, its connections selected, its messages read.

A damaged storage file can fail in any way while it is opened or read: every such failure is
a :class:`BagToolError` that says so, with the storage's own text.
"""

from msg_adapters.rosbags_msgs import TYPESTORE
from rosbags.interfaces import MessageDefinitionFormat
from rosbags.interfaces import Nodetype
from rosbags.rosbag2 import Reader
from rosbags.rosbag2 import ReaderError

from .errors import BagToolError
from ..keyframe_messages import KEYFRAME_TYPES
from ..streams.poses import STATIC_TOPIC
from ..streams.poses import STREAM_TYPES
from ..streams.poses import TF_MESSAGE


def _unreadable(input_bag, error):
    # One line: a YAML parser's message spans several.
    detail = ' '.join(str(error).split()) or 'no detail'
    if isinstance(error, (ReaderError, OSError)):
        # rosbags' and the system's own texts say what is missing or refused.
        return BagToolError(f'cannot read input bag {input_bag}: {detail}')
    return BagToolError(f'cannot read input bag {input_bag}: expected a rosbag2 bag, found '
                        f'damaged or truncated data ({type(error).__name__}: {detail})')


def open_reader(input_bag):
    """Open the input bag; any failure to read it is a BagToolError."""
    try:
        if not input_bag.exists():
            raise BagToolError(f'input bag {input_bag} does not exist')
        if input_bag.is_dir() and not (input_bag / 'metadata.yaml').exists():
            raise BagToolError(f'cannot read input bag {input_bag}: expected a rosbag2 bag '
                               'directory, with a metadata.yaml, found none')
        reader = Reader(input_bag)
        reader.open()
    # The storage parses the input's bytes: whatever it raises is a fault of the input
    # (ReaderError, OSError, UnicodeDecodeError, apsw errors, MemoryError of a damaged length).
    except BagToolError:
        raise
    except Exception as error:  # noqa: B902
        raise _unreadable(input_bag, error) from None
    return reader


def read_messages(reader, connections, input_bag):
    """Yield the reader's messages of ``connections``; a storage failure is a BagToolError."""
    messages = reader.messages(connections)
    while True:
        try:
            item = next(messages)
        except StopIteration:
            return
        # As in _open_reader: a damaged storage file can fail in any way while it is read.
        except Exception as error:  # noqa: B902
            raise _unreadable(input_bag, error) from None
        yield item


def input_connections(reader, input_bag, topic):
    """Return the connections of ``topic``: one keyframe or stream type, or BagToolError."""
    connections = [c for c in reader.connections if c.topic == topic]
    if not connections:
        available = ', '.join(f'{c.topic} ({c.msgtype})' for c in reader.connections) or 'none'
        raise BagToolError(f'topic {topic} is not in {input_bag}; its topics: {available}')
    msgtypes = sorted({c.msgtype for c in connections})
    if len(msgtypes) > 1 or msgtypes[0] not in KEYFRAME_TYPES and msgtypes[0] not in STREAM_TYPES:
        raise BagToolError(f'topic {topic} has type {" and ".join(msgtypes)}; supported: '
                           f'{", ".join(KEYFRAME_TYPES)} (keyframes) or {", ".join(STREAM_TYPES)} '
                           '(streams)')
    return connections


def at_stamps_connections(reader, input_bag, topic, stamps):
    """Return the connections of the at stamps topic, whose stamps can be read, or BagToolError."""
    connections = [c for c in reader.connections if c.topic == topic]
    if not connections:
        available = ', '.join(f'{c.topic} ({c.msgtype})' for c in reader.connections)
        raise BagToolError(f'at stamps topic {topic} is not in {input_bag}; its topics: '
                           f'{available}')
    msgtypes = sorted({c.msgtype for c in connections})
    if stamps == 'receive':
        return connections
    if len(msgtypes) > 1:
        raise BagToolError(f'at stamps topic {topic} has type {" and ".join(msgtypes)}; its '
                           'header stamps need one type (or use receive stamps)')
    fields = TYPESTORE.fielddefs.get(msgtypes[0])
    if fields is None:
        raise BagToolError(f'at stamps topic {topic} has type {msgtypes[0]}, which is not a '
                           'standard ROS 2 Jazzy type: its header cannot be found; use receive '
                           'stamps')
    if not fields[1] or fields[1][0][1] != (Nodetype.NAME, 'std_msgs/msg/Header'):
        raise BagToolError(f'at stamps topic {topic} has type {msgtypes[0]}, which does not '
                           'start with a std_msgs/msg/Header; use receive stamps')
    return connections


def definition(connection):
    """Message definition and type hash to write for a copied connection."""
    msgdef, digest = connection.msgdef, connection.digest
    if msgdef.format != MessageDefinitionFormat.NONE and msgdef.data and digest:
        return msgdef.data, digest
    # Bags before rosbag2 version 7 store no type hash, and some no definition: Jazzy's
    # typestore knows the standard types.
    if connection.msgtype not in TYPESTORE.fielddefs:
        raise BagToolError(
            f'cannot copy topic {connection.topic}: the bag stores no message definition or '
            f'type hash for {connection.msgtype}, and it is not a standard ROS 2 Jazzy type; '
            'run without --copy-other-topics')
    return (TYPESTORE.generate_msgdef(connection.msgtype, ros_version=2)[0],
            TYPESTORE.hash_rihs01(connection.msgtype))


def static_connections(reader, msgtype, topic):
    """Return the static topic's connections, which complete a TFMessage stream's chains."""
    if msgtype != TF_MESSAGE or topic == STATIC_TOPIC:
        return []
    return [c for c in reader.connections
            if c.topic == STATIC_TOPIC and c.msgtype == TF_MESSAGE]
