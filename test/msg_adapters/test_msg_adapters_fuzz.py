# Copyright 2026 ratmotion_ros developers
#
# Licensed under the Apache License, Version 2.0 (the "License").

"""
Hostile bytes into every CDR decoder: an adapter error or a valid decode, nothing else.

Seeded cases over valid messages of every type the project reads, both byte orders: random
truncations, random bytes, every sequence and string length set to 2**31 and 2**32 - 1, and bit
flips. The whole run is traced by tracemalloc, so that an allocation sized by a declared length
(as ``np.empty`` of 2**31 poses was) fails the test even where the operating system would
overcommit it.
"""

import tracemalloc

from msg_adapters import AdapterError
from msg_adapters import cdr
from msg_adapters import cdr_io
from msg_adapters import Header
from msg_adapters import stream_decoders
from msg_adapters import stream_encoders
from msg_adapters.cdr_io import Reader
from msg_adapters.rosbags_msgs import TYPESTORE
import numpy as np
import pytest

RNG = np.random.default_rng(16)
# Every case allocates a few kB; a decoder that trusts a declared length allocates GBs.
PEAK_BYTES = 64 * 2 ** 20
TRUNCATIONS = 40
FLIPS = 40
RANDOM_MESSAGES = 40
DECLARED = (2 ** 31, 2 ** 32 - 1)


def _poses(count):
    return RNG.normal(size=(count, 3)), RNG.normal(size=(count, 4))


def _samples():
    """Yield valid messages of every decoded type: name, decoder, batch decoder, messages."""
    positions, quat_xyzw = _poses(4)
    stamps = np.array([0, 10 ** 9, 2 * 10 ** 9 + 7, 2 ** 40], np.int64)
    twist = RNG.normal(size=(4, 3))
    header = Header(3, 4, 'map')
    single = {
        'pose': (cdr.pose_to_numpy, None, [cdr.numpy_to_pose(positions[0], quat_xyzw[0])]),
        'pose_stamped': (cdr.pose_stamped_to_numpy, stream_decoders.pose_stamped_batch_to_numpy,
                         stream_encoders.numpy_to_pose_stamped_batch(stamps[:2], positions[:2],
                                                                     quat_xyzw[:2], 'odom')),
        'pose_array': (cdr.pose_array_to_numpy, None, [
            cdr.numpy_to_pose_array(positions, quat_xyzw, header),
            cdr.numpy_to_pose_array(positions[:0], quat_xyzw[:0])]),
        'path': (cdr.path_to_numpy, None, [
            cdr.numpy_to_path(positions, quat_xyzw, stamps, header),
            cdr.numpy_to_path(positions, quat_xyzw, stamps, header, ['a', 'bb', 'a', '']),
            cdr.numpy_to_path(positions[:1], quat_xyzw[:1], stamps[:1], header)]),
        'odometry': (stream_decoders.odometry_to_numpy, stream_decoders.odometry_batch_to_numpy,
                     stream_encoders.numpy_to_odometry_batch(stamps[:2], positions[:2],
                                                             quat_xyzw[:2], twist[:2], twist[:2],
                                                             'odom', 'base_link')),
        'tf_message': (stream_decoders.tf_message_to_numpy,
                       stream_decoders.tf_message_batch_to_numpy,
                       stream_encoders.numpy_to_tf_message_batch(stamps[:2], positions[:2],
                                                                 quat_xyzw[:2], 'odom', 'base')),
    }
    # Types without an encoder of ours, and TFMessages of several transforms, from rosbags.
    for name, typename, decode, batch in (
            ('pose_with_covariance', 'geometry_msgs/msg/PoseWithCovarianceStamped',
             stream_decoders.pose_with_covariance_stamped_to_numpy,
             stream_decoders.pose_with_covariance_stamped_batch_to_numpy),
            ('transform_stamped', 'geometry_msgs/msg/TransformStamped',
             stream_decoders.transform_stamped_to_numpy,
             stream_decoders.transform_stamped_batch_to_numpy),
            ('tf_message_chain', 'tf2_msgs/msg/TFMessage', stream_decoders.tf_message_to_numpy,
             stream_decoders.tf_message_batch_to_numpy)):
        single[name] = (decode, batch, [_rosbags_message(TYPESTORE, typename)])
    for name, (decode, batch, messages) in single.items():
        # Both byte orders: rosbags re-serializes our messages big-endian.
        typename = _TYPENAMES[name]
        messages = list(messages) + [bytes(TYPESTORE.serialize_cdr(
            TYPESTORE.deserialize_cdr(messages[0], typename), typename, little_endian=False))]
        yield name, decode, batch, messages


_TYPENAMES = {
    'pose': 'geometry_msgs/msg/Pose', 'pose_stamped': 'geometry_msgs/msg/PoseStamped',
    'pose_array': 'geometry_msgs/msg/PoseArray', 'path': 'nav_msgs/msg/Path',
    'odometry': 'nav_msgs/msg/Odometry', 'tf_message': 'tf2_msgs/msg/TFMessage',
    'pose_with_covariance': 'geometry_msgs/msg/PoseWithCovarianceStamped',
    'transform_stamped': 'geometry_msgs/msg/TransformStamped',
    'tf_message_chain': 'tf2_msgs/msg/TFMessage',
}


def _rosbags_message(typestore, typename):
    types = typestore.types
    header = types['std_msgs/msg/Header'](
        stamp=types['builtin_interfaces/msg/Time'](sec=5, nanosec=6), frame_id='odom')
    transform = types['geometry_msgs/msg/Transform'](
        translation=types['geometry_msgs/msg/Vector3'](1.0, 2.0, 3.0),
        rotation=types['geometry_msgs/msg/Quaternion'](0.0, 0.0, 0.0, 1.0))
    if typename == 'geometry_msgs/msg/PoseWithCovarianceStamped':
        pose = types['geometry_msgs/msg/Pose'](
            position=types['geometry_msgs/msg/Point'](1.0, 2.0, 3.0),
            orientation=types['geometry_msgs/msg/Quaternion'](0.0, 0.0, 0.0, 1.0))
        message = types[typename](header=header, pose=types[
            'geometry_msgs/msg/PoseWithCovariance'](pose=pose, covariance=np.arange(36.0)))
    elif typename == 'geometry_msgs/msg/TransformStamped':
        message = types[typename](header=header, child_frame_id='base', transform=transform)
    else:
        message = types[typename](transforms=[
            types['geometry_msgs/msg/TransformStamped'](
                header=header, child_frame_id=child, transform=transform)
            for child in ('base_footprint', 'base_link', 'camera', 'x')])
    return bytes(typestore.serialize_cdr(message, typename))


def _length_offsets(decode, data, monkeypatch):
    """Byte offsets of every sequence and string length that decoding ``data`` reads."""
    offsets = []
    scalar = Reader.scalar

    def recording(reader, code, what):
        value = scalar(reader, code, what)
        if what.endswith(' length'):
            offsets.append(reader.pos - 4)
        return value

    with monkeypatch.context() as patch:
        patch.setattr(Reader, 'scalar', recording)
        # Record by record, so that every record's lengths are read as scalars.
        patch.setattr(cdr_io, 'read_stamped_block', lambda *args: None)
        decode(data)
    return offsets


def _cases(data, length_offsets):
    """Hostile variants of one valid message."""
    for size in RNG.integers(0, len(data), TRUNCATIONS):
        yield data[:size]
    order = 'little' if data[1] else 'big'
    for offset in length_offsets:
        for value in DECLARED:
            changed = bytearray(data)
            changed[offset:offset + 4] = value.to_bytes(4, order)
            yield bytes(changed)
    for _ in range(FLIPS):
        changed = bytearray(data)
        for bit in RNG.integers(0, 8 * len(data), RNG.integers(1, 4)):
            changed[bit // 8] ^= 1 << (bit % 8)
        yield bytes(changed)


def _random_messages():
    for _ in range(RANDOM_MESSAGES):
        body = RNG.integers(0, 256, RNG.integers(0, 400), dtype=np.uint8).tobytes()
        # Mostly a valid encapsulation, so that the decoders read on into the garbage.
        yield (b'\x00\x01\x00\x00' if RNG.random() < 0.8 else b'') + body


def _decode_all(decode, batch, valid, data):
    """
    Decode ``data`` alone, and in batches after and between valid messages.

    In the batches, ``data`` is once compared with a valid template and once the template
    itself; skipping malformed messages, the batch decoders raise nothing.
    Returns the number of decodes.
    """
    try:
        decode(data)
    except AdapterError:
        pass
    if batch is None:
        return 1
    for messages, good in (([valid, data, valid], {0, 2}), ([data, data], set())):
        stream = batch(messages, skip_malformed=True)
        skipped = {s.index for s in stream.skipped}
        assert skipped | set(stream.message_indices.tolist()) == set(range(len(messages)))
        assert not skipped & good
    return 3


SAMPLES = list(_samples())


@pytest.mark.parametrize('name, decode, batch, messages', SAMPLES,
                         ids=[sample[0] for sample in SAMPLES])
def test_hostile_bytes_end_in_an_adapter_error_or_a_decode(name, decode, batch, messages,
                                                           monkeypatch):
    offsets = [_length_offsets(decode, data, monkeypatch) for data in messages]
    # Every message has a length field: at least a string's or a sequence's.
    assert name == 'pose' or all(offsets)
    tracemalloc.start()
    try:
        cases = 0
        for data, length_offsets in zip(messages, offsets):
            for hostile in _cases(data, length_offsets):
                cases += _decode_all(decode, batch, messages[0], hostile)
        for hostile in _random_messages():
            cases += _decode_all(decode, batch, messages[0], hostile)
        peak = tracemalloc.get_traced_memory()[1]
    finally:
        tracemalloc.stop()
    assert cases >= len(messages) * (TRUNCATIONS + FLIPS) + RANDOM_MESSAGES
    assert peak < PEAK_BYTES, f'{name}: peak of {peak} bytes traced'
