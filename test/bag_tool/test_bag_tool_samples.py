# Copyright 2026 ratmotion_ros developers
#
# Licensed under the Apache License, Version 2.0 (the "License").

"""The committed sample bags: regenerable by their script, and the tool still gives the outputs."""

from types import SimpleNamespace

import bag_tool_bags as bags
from message_types import MULTI_DOF
from message_types import PATH
from message_types import POSE_ARRAY
from message_types import STRING
from msg_adapters import cdr
from msg_adapters import stream_decoders
from msg_adapters.rosbags_msgs import TYPESTORE
import numpy as np
import pytest
from ratmotion_ros.bag_tool.options import BagOptions
from ratmotion_ros.bag_tool.processing import process_bag
from ratmotion_ros.tools import demo
from ratmotion_ros.tools import sample_bags as bag_tool_samples

SAMPLES = bag_tool_samples.SOURCE_BAGS
DECODERS = {POSE_ARRAY: cdr.pose_array_to_numpy, PATH: cdr.path_to_numpy,
            STRING: bytes}


def _assert_same_bag(got, want):
    """Assert equal topics, types, QoS, timestamps and headers, pose values within 1e-12."""
    got, want = bags.read_bag(got), bags.read_bag(want)
    assert sorted(got) == sorted(want)
    for topic, (connection, messages) in want.items():
        other, other_messages = got[topic]
        assert (other.msgtype, other.ext) == (connection.msgtype, connection.ext)
        assert [t for t, _ in other_messages] == [t for t, _ in messages]
        decode = DECODERS[connection.msgtype]
        for (_, data), (_, other_data) in zip(messages, other_messages):
            a, b = decode(data), decode(other_data)
            if connection.msgtype == STRING:
                assert a == b
                continue
            assert a.header == b.header
            np.testing.assert_allclose(b.positions, a.positions, rtol=0, atol=1e-12)
            np.testing.assert_allclose(b.quat_xyzw, a.quat_xyzw, rtol=0, atol=1e-12)
            if connection.msgtype == PATH:
                np.testing.assert_array_equal(b.stamps_ns, a.stamps_ns)
                assert b.frame_ids == a.frame_ids


@pytest.mark.parametrize('source', sorted(bag_tool_samples.INPUTS))
@pytest.mark.parametrize('expected', sorted(bag_tool_samples.EXPECTED))
def test_tool_output_equals_the_committed_expected_output(tmp_path, source, expected):
    topic, output_topic = bag_tool_samples.EXPECTED[expected]
    summary = process_bag(SAMPLES / source, tmp_path / 'out',
                          BagOptions.of(topic=topic, output_topic=output_topic))
    assert summary.written > 0
    _assert_same_bag(tmp_path / 'out', SAMPLES / 'expected' / expected)


def _multi_dof(messages):
    """Return the stamps, frames and point values of MultiDOFJointTrajectory messages."""
    decoded = [TYPESTORE.deserialize_cdr(data, MULTI_DOF) for data in messages]
    points = [p for message in decoded for p in message.points]

    def vectors(field, part, axes='xyz'):
        return np.array([[getattr(getattr(getattr(p, field)[0], part), a) for a in axes]
                         for p in points])

    return SimpleNamespace(
        stamps_ns=np.array([m.header.stamp.sec * 10 ** 9 + m.header.stamp.nanosec
                            for m in decoded]),
        frame_ids=[m.header.frame_id for m in decoded],
        child_frame_ids=[tuple(m.joint_names) for m in decoded],
        times=np.array([p.time_from_start.sec * 10 ** 9 + p.time_from_start.nanosec
                        for p in points], dtype=float),
        translations=vectors('transforms', 'translation'),
        quat_xyzw=vectors('transforms', 'rotation', 'xyzw'),
        velocities=np.concatenate([vectors('velocities', 'linear'),
                                   vectors('velocities', 'angular')], axis=1),
        accelerations=np.concatenate([vectors('accelerations', 'linear'),
                                      vectors('accelerations', 'angular')], axis=1))


def _paths(messages):
    decoded = [cdr.path_to_numpy(data) for data in messages]
    return SimpleNamespace(
        stamps_ns=np.concatenate([path.stamps_ns for path in decoded]),
        frame_ids=[frame for path in decoded for frame in path.frame_ids],
        positions=np.concatenate([path.positions for path in decoded]),
        quat_xyzw=np.concatenate([path.quat_xyzw for path in decoded]))


STREAM_DECODERS = {
    'nav_msgs/msg/Path': (_paths, ('positions', 'quat_xyzw')),
    MULTI_DOF: (_multi_dof, ('times', 'translations', 'quat_xyzw', 'velocities',
                             'accelerations')),
    'geometry_msgs/msg/PoseStamped': (stream_decoders.pose_stamped_batch_to_numpy,
                                      ('positions', 'quat_xyzw')),
    'nav_msgs/msg/Odometry': (stream_decoders.odometry_batch_to_numpy,
                              ('positions', 'quat_xyzw', 'linear', 'angular')),
    'tf2_msgs/msg/TFMessage': (stream_decoders.tf_message_batch_to_numpy,
                               ('translations', 'quat_xyzw')),
}


@pytest.mark.parametrize('expected', sorted(bag_tool_samples.STREAM_EXPECTED))
def test_stream_output_equals_the_committed_expected_output(tmp_path, expected):
    """Stamps, receive times and frames exact, values within 1e-12."""
    source, arguments = bag_tool_samples.STREAM_EXPECTED[expected]
    summary = process_bag(SAMPLES / source, tmp_path / 'out',
                          BagOptions.of(storage='mcap', **arguments))
    assert summary.written > 0
    got, want = bags.read_bag(tmp_path / 'out'), bags.read_bag(SAMPLES / 'expected' / expected)
    assert sorted(got) == sorted(want)
    [(topic, (connection, messages))] = want.items()
    other, other_messages = got[topic]
    assert (other.msgtype, other.ext) == (connection.msgtype, connection.ext)
    assert [t for t, _ in other_messages] == [t for t, _ in messages]
    decode, fields = STREAM_DECODERS[connection.msgtype]
    a = decode([data for _, data in messages])
    b = decode([data for _, data in other_messages])
    np.testing.assert_array_equal(b.stamps_ns, a.stamps_ns)
    assert b.frame_ids == a.frame_ids
    assert getattr(b, 'child_frame_ids', None) == getattr(a, 'child_frame_ids', None)
    for field in fields:
        np.testing.assert_allclose(getattr(b, field), getattr(a, field), rtol=0, atol=1e-12)
    assert sum(f.stat().st_size for f in (SAMPLES / 'expected' / expected).iterdir()) < 100_000


def test_committed_inputs_are_what_the_script_writes(tmp_path):
    written, kept = bag_tool_samples.write_sample_bags(tmp_path)
    assert kept == []
    assert len(written) == len(bag_tool_samples.INPUTS) + len(bag_tool_samples.STREAMS) + \
        len(bag_tool_samples.EXPECTED) + len(bag_tool_samples.STREAM_EXPECTED)
    for name in bag_tool_samples.INPUTS:
        _assert_same_bag(tmp_path / name, SAMPLES / name)
    assert sum(f.stat().st_size for f in SAMPLES.rglob('*') if f.is_file()) < 1_000_000


def test_script_keeps_existing_bags_and_fills_in_missing_ones(tmp_path, capsys):
    bag_tool_samples.write_input_bag(tmp_path / 'sample_keyframes', 'sqlite3')
    before = (tmp_path / 'sample_keyframes' / 'sample_keyframes.db3').read_bytes()
    assert bag_tool_samples.main([str(tmp_path)]) == 0
    out = capsys.readouterr().out
    assert f'kept existing {tmp_path / "sample_keyframes"}' in out
    assert f'wrote {tmp_path / "expected" / "trajectory"}' in out
    assert (tmp_path / 'sample_keyframes' / 'sample_keyframes.db3').read_bytes() == before
    assert (tmp_path / 'expected' / 'trajectory_path' / 'metadata.yaml').is_file()
    assert bag_tool_samples.main([str(tmp_path)]) == 0
    assert 'wrote' not in capsys.readouterr().out


def test_script_usage_error(capsys):
    assert bag_tool_samples.main(['a', 'b']) == 1
    assert capsys.readouterr().err.startswith('ERROR: usage: python -m')


def test_script_reports_a_destination_it_cannot_create(tmp_path, capsys):
    (tmp_path / 'file').write_text('')
    assert bag_tool_samples.main([str(tmp_path / 'file')]) == 1
    assert capsys.readouterr().err.startswith('ERROR: ')


def test_script_defaults_to_the_source_tree(monkeypatch, tmp_path, capsys):
    monkeypatch.setattr(bag_tool_samples, 'SOURCE_BAGS', tmp_path)
    monkeypatch.setattr(bag_tool_samples.sys, 'argv', ['bag_tool_samples'])
    assert bag_tool_samples.main() == 0
    assert f'wrote {tmp_path / "sample_keyframes"}' in capsys.readouterr().out


def _demo_in(tmp_path, monkeypatch):
    output = tmp_path / 'demo_output'
    monkeypatch.setattr(demo, 'OUTPUT_DIR', output)
    monkeypatch.setattr(demo, 'OUTPUT_BAG', output / 'trajectory_bag')
    monkeypatch.setattr(demo, 'FIGURE', output / 'trajectories.png')
    return output


def test_demo_replaces_only_its_own_previous_output(tmp_path, monkeypatch, capsys):
    output = _demo_in(tmp_path, monkeypatch)
    assert demo.main([]) == 0
    first = capsys.readouterr().out
    assert f'figure: {output / "trajectories.png"} (4 trajectories)' in first
    assert (output / 'trajectories.png').read_bytes().startswith(b'\x89PNG')
    (output / 'notes.txt').write_text('mine')
    assert demo.main([]) == 0
    assert sorted(p.name for p in output.iterdir()) == ['notes.txt', 'trajectories.png',
                                                        'trajectory_bag']
    _assert_same_bag(output / 'trajectory_bag', tmp_path / 'demo_output' / 'trajectory_bag')
    copied = bags.read_bag(output / 'trajectory_bag')
    assert sorted(copied) == ['/annotations', '/keyframes_path', '/trajectory']


def test_demo_rejects_arguments(capsys):
    assert demo.main(['--fast']) == 1
    assert capsys.readouterr().err == 'ERROR: the demo takes no arguments, got --fast\n'


def test_demo_needs_the_source_tree(tmp_path, monkeypatch, capsys):
    monkeypatch.setattr(demo, 'INPUT_BAG', tmp_path / 'missing')
    assert demo.main([]) == 1
    assert 'run the demo from a source tree' in capsys.readouterr().err


def test_demo_stops_when_the_tool_fails(tmp_path, monkeypatch, capsys):
    output = _demo_in(tmp_path, monkeypatch)
    monkeypatch.setattr(demo.bag_tool, 'main', lambda argv: 1)
    assert demo.main([]) == 1
    assert not (output / 'trajectories.png').exists()
