# Copyright 2026 ratmotion_ros developers
#
# Licensed under the Apache License, Version 2.0 (the "License").

"""``ratmotion_bag`` end to end: conversions, both storages, and every way a run can fail."""

from collections import Counter
import os
from pathlib import Path

import bag_tool_bags as bags
from message_types import PATH
from message_types import POSE_ARRAY
from message_types import POSE_STAMPED
from message_types import STRING
from msg_adapters import cdr
import numpy as np
import pytest
from ratmotion_ros import keyframe_messages
from ratmotion_ros.bag_tool import cli as bag_tool
from ratmotion_ros.bag_tool import keyframe_topics
from ratmotion_ros.bag_tool import processing as bag_tool_processing
from ratmotion_ros.bag_tool import staging
from ratmotion_ros.bag_tool.errors import BagToolError
from ratmotion_ros.bag_tool.errors import NothingWrittenError
from ratmotion_ros.bag_tool.options import BagOptions
from ratmotion_ros.bag_tool.processing import process_bag
from ratmotion_ros.bag_tool.summary import SkippedMessage
from ratmotion_ros.core import interpolate_motion
from scipy.spatial.transform import Rotation

STAMP = 1_700_000_000 * 10 ** 9


def _keyframe_bag(path, storage='sqlite3', messages=3, extra=()):
    frames = [(STAMP + i * 10 ** 8, bags.pose_array(9, shift=0.5 * i)) for i in range(messages)]
    return bags.write_bag(path, [('/keyframes', POSE_ARRAY, frames, [bags.LATCHED]),
                                 *extra], storage)


def _run(capsys, *argv):
    status = bag_tool.main([str(arg) for arg in argv])
    out, err = capsys.readouterr()
    return status, out, err


def _listing(directory):
    return sorted(os.listdir(directory))


@pytest.mark.parametrize('input_storage', ['sqlite3', 'mcap'])
@pytest.mark.parametrize('output_storage', ['sqlite3', 'mcap'])
def test_pose_array_bag(tmp_path, capsys, input_storage, output_storage):
    source = _keyframe_bag(tmp_path / 'in', input_storage)
    status, out, err = _run(capsys, source, tmp_path / 'out', '--samples-per-segment', 4,
                            '--storage', output_storage)
    assert (status, err) == (0, '')
    assert 'messages processed: 3, written: 3, skipped: 0, trajectory poses: 99' in out
    written = bags.read_bag(tmp_path / 'out')
    assert list(written) == ['/trajectory']
    connection, messages = written['/trajectory']
    assert connection.msgtype == POSE_ARRAY
    assert connection.ext.offered_qos_profiles == [bags.LATCHED]
    assert (tmp_path / 'out' / f'out.{"db3" if output_storage == "sqlite3" else "mcap"}') \
        .is_file()
    for (timestamp, data), (in_stamp, in_data) in zip(messages,
                                                      bags.read_bag(source)['/keyframes'][1]):
        keyframes, trajectory = cdr.pose_array_to_numpy(in_data), cdr.pose_array_to_numpy(data)
        _, positions, quat_xyzw = interpolate_motion(
            keyframes.positions, keyframes.quat_xyzw).sample(4)
        assert timestamp == in_stamp
        assert trajectory.header == keyframes.header
        # The tool solves messages in batches (interpolate_motions): equal within rounding.
        np.testing.assert_allclose(trajectory.positions, positions, rtol=0, atol=1e-12)
        np.testing.assert_allclose(trajectory.quat_xyzw, quat_xyzw, rtol=0, atol=1e-12)


def test_path_bag_uses_stamps_relative_to_the_first_pose(tmp_path, capsys):
    source = bags.write_bag(tmp_path / 'in', [('/keyframes', PATH, [
        (5, bags.path(9, step_ns=250_000_000)), (6, bags.path(5, step_ns=10 ** 9))], [])])
    status, _, err = _run(capsys, source, tmp_path / 'out', '--samples-per-segment', 3,
                          '--output-topic', '/dense')
    assert (status, err) == (0, '')
    connection, messages = bags.read_bag(tmp_path / 'out')['/dense']
    assert connection.msgtype == PATH
    for (_, data), (_, in_data) in zip(messages, bags.read_bag(source)['/keyframes'][1]):
        keyframes, trajectory = cdr.path_to_numpy(in_data), cdr.path_to_numpy(data)
        seconds = (keyframes.stamps_ns - keyframes.stamps_ns[0]) / 1e9
        u, positions, _ = interpolate_motion(keyframes.positions, keyframes.quat_xyzw,
                                             times=seconds).sample(3)
        np.testing.assert_allclose(trajectory.positions, positions, rtol=0, atol=1e-12)
        assert trajectory.header == keyframes.header
        assert set(trajectory.frame_ids) == {keyframes.header.frame_id}
        # Every knot keeps its keyframe's stamp; the samples between are spread in time.
        np.testing.assert_array_equal(trajectory.stamps_ns[::3], keyframes.stamps_ns)
        assert np.all(np.diff(trajectory.stamps_ns) > 0)


@pytest.mark.parametrize('storage, suffix', [('sqlite3', 'db3'), ('mcap', 'mcap')])
def test_single_storage_file_as_input(tmp_path, capsys, storage, suffix):
    _keyframe_bag(tmp_path / 'in', storage)
    status, out, _ = _run(capsys, tmp_path / 'in' / f'in.{suffix}', tmp_path / 'out')
    assert status == 0 and 'written: 3' in out


@pytest.mark.parametrize('version', [1, 4])
def test_old_bag_versions(tmp_path, capsys, version):
    source = bags.write_old_bag(tmp_path / 'old', [
        ('/keyframes', POSE_ARRAY, [(1, bags.pose_array())]),
        ('/notes', STRING, [(2, bags.string('kept'))])], version)
    status, out, err = _run(capsys, source, tmp_path / 'out', '--copy-other-topics')
    assert (status, err) == (0, '')
    assert 'written: 1' in out and '1 messages copied' in out
    notes, messages = bags.read_bag(tmp_path / 'out')['/notes']
    assert messages == [(2, bags.string('kept'))]
    # The old bag stores neither; the output gets Jazzy's definition and hash of the type.
    assert notes.digest == bags.TYPESTORE.hash_rihs01(STRING)
    assert notes.msgdef.data.startswith('string data')


def test_copy_other_topics_byte_for_byte(tmp_path, capsys):
    notes = [(STAMP + 5, bags.string('first')), (STAMP + 2 * 10 ** 8, bags.string('x' * 99))]
    poses = [(STAMP + 7, cdr.numpy_to_pose_stamped([1, 2, 3], [0, 0, 0, 1]))]
    source = _keyframe_bag(tmp_path / 'in', extra=[
        ('/notes', STRING, notes, [bags.BEST_EFFORT]),
        ('/goal', POSE_STAMPED, poses, [bags.LATCHED, bags.BEST_EFFORT])])
    status, out, _ = _run(capsys, source, tmp_path / 'out', '--copy-other-topics')
    assert status == 0 and '3 messages copied' in out
    original, written = bags.read_bag(source), bags.read_bag(tmp_path / 'out')
    assert sorted(written) == ['/goal', '/notes', '/trajectory']
    for topic in ('/notes', '/goal'):
        before, after = original[topic], written[topic]
        assert after[1] == before[1]
        for field in ('msgtype', 'digest', 'msgdef'):
            assert getattr(after[0], field) == getattr(before[0], field)
        assert after[0].ext == before[0].ext


def test_other_topics_are_not_copied_by_default(tmp_path, capsys):
    source = _keyframe_bag(tmp_path / 'in', extra=[('/notes', STRING,
                                                   [(1, bags.string('a'))], [])])
    assert _run(capsys, source, tmp_path / 'out')[0] == 0
    assert list(bags.read_bag(tmp_path / 'out')) == ['/trajectory']


def test_copy_refuses_an_output_topic_that_exists(tmp_path, capsys):
    source = _keyframe_bag(tmp_path / 'in', extra=[('/trajectory', STRING,
                                                   [(1, bags.string('a'))], [])])
    status, _, err = _run(capsys, source, tmp_path / 'out', '--copy-other-topics')
    assert status == 1
    assert err == ('ERROR: output topic /trajectory is also a topic of the input bag that '
                   '--copy-other-topics would copy\n')
    assert _listing(tmp_path) == ['in']


def test_copy_refuses_an_unknown_type_without_definition(tmp_path, capsys):
    source = bags.write_old_bag(tmp_path / 'old', [
        ('/keyframes', POSE_ARRAY, [(1, bags.pose_array())]),
        ('/custom', 'my_msgs/msg/Thing', [(2, b'\x00\x01\x00\x00')])], 4)
    status, _, err = _run(capsys, source, tmp_path / 'out', '--copy-other-topics')
    assert status == 1
    assert err.startswith('ERROR: cannot copy topic /custom: the bag stores no message '
                          'definition or type hash for my_msgs/msg/Thing')
    assert _listing(tmp_path) == ['old']


def test_invalid_messages_are_skipped_and_counted(tmp_path, capsys):
    positions, quat_xyzw = bags.keyframes(6)
    nan = positions.copy()
    nan[2, 1] = np.nan
    zero = quat_xyzw.copy()
    zero[4] = 0.0
    frames = [
        (10, bags.pose_array()),
        (20, cdr.numpy_to_pose_array(nan, quat_xyzw)),
        (30, cdr.numpy_to_pose_array(positions, zero)),
        (40, cdr.numpy_to_pose_array(positions[:1], quat_xyzw[:1])),
        (50, b'\x00\x01\x00\x00\x01'),
        (60, bags.pose_array(5)),
    ]
    source = bags.write_bag(tmp_path / 'in', [('/keyframes', POSE_ARRAY, frames, [])])
    summary = process_bag(source, tmp_path / 'out')
    assert (summary.processed, summary.written) == (6, 2)
    assert [(s.index, s.timestamp_ns) for s in summary.skipped] == [
        (1, 20), (2, 30), (3, 40), (4, 50)]
    reasons = [s.reason for s in summary.skipped]
    assert reasons[:3] == ['positions[2] contains NaN or inf',
                           'quat_xyzw[4] is a zero quaternion',
                           'positions must hold at least 2 keyframes, got 1']
    assert reasons[3].startswith('geometry_msgs/msg/PoseArray: truncated at byte 4')
    assert [t for t, _ in bags.read_bag(tmp_path / 'out')['/trajectory'][1]] == [10, 60]
    status, out, _ = _run(capsys, source, tmp_path / 'again')
    assert status == 0
    assert 'messages processed: 6, written: 2, skipped: 4' in out
    assert 'skipped message 2 (t = 30 ns): quat_xyzw[4] is a zero quaternion' in out


def test_path_with_repeated_stamps_is_skipped(tmp_path):
    source = bags.write_bag(tmp_path / 'in', [('/keyframes', PATH, [
        (1, bags.path(4, step_ns=0)), (2, bags.path(4))], [])])
    summary = process_bag(source, tmp_path / 'out')
    assert summary.written == 1
    assert summary.skipped[0].reason.startswith('times must be strictly increasing')


@pytest.mark.parametrize('estimation', ['quartic', 'spline'])
def test_the_estimation_option_reaches_the_core(tmp_path, capsys, estimation):
    rng = np.random.default_rng(4)
    positions = np.cumsum(rng.normal(size=(12, 3)), axis=0)
    quat_xyzw = Rotation.from_rotvec(np.cumsum(rng.uniform(-0.3, 0.3, (12, 3)), axis=0)).as_quat()
    source = bags.write_bag(tmp_path / 'in', [
        ('/keyframes', POSE_ARRAY, [(1, cdr.numpy_to_pose_array(positions, quat_xyzw))],
         [])])
    status, _, _ = _run(capsys, source, tmp_path / 'out', '--estimation', estimation,
                        '--samples-per-segment', '4')
    assert status == 0
    _, [(_, data)] = bags.read_bag(tmp_path / 'out')['/trajectory']
    written = cdr.pose_array_to_numpy(data)
    _, want_positions, want_quat = interpolate_motion(
        positions, quat_xyzw, estimation=estimation).sample(4)
    np.testing.assert_allclose(written.positions, want_positions, rtol=0, atol=1e-12)
    np.testing.assert_allclose(written.quat_xyzw, want_quat, rtol=0, atol=1e-12)


def test_summary_counts_perturbations_fallbacks_and_warnings(tmp_path):
    turn = np.radians([0.0, 40.0, 85.0, 120.0, 170.0])
    yaw_only = np.stack([np.zeros(5), np.zeros(5), np.sin(turn / 2), np.cos(turn / 2)], axis=1)
    flip = np.array([[0, 0, 0, 1], [0, 0, 1, 0.02], [0, 0, 0, 1.0]])
    frames = [(1, cdr.numpy_to_pose_array(np.eye(5, 3), yaw_only)),
              (2, cdr.numpy_to_pose_array(np.eye(3), flip))]
    source = bags.write_bag(tmp_path / 'in', [('/keyframes', POSE_ARRAY, frames, [])])
    summary = process_bag(source, tmp_path / 'out')
    expected = [interpolate_motion(cdr.pose_array_to_numpy(data).positions,
                                   cdr.pose_array_to_numpy(data).quat_xyzw).report
                for _, data in frames]
    reasons = Counter(reason for report in expected for reason in report.fallback_reasons)
    assert summary.degenerate_segments == reasons.pop('degenerate') > 0
    assert summary.pause_segments == reasons.pop('pause', 0)
    assert summary.fallback_reasons == tuple(sorted(reasons.items()))
    assert summary.fallback_segments == sum(reasons.values())
    assert summary.perturbed_knots == sum(len(r.perturbed_knots) for r in expected)
    assert summary.warnings == tuple(f'message {i}: {text}' for i, report in enumerate(expected)
                                     for text in report.warnings)
    assert summary.warnings
    text = bag_tool.format_summary(summary)
    assert (f'fallback segments: {summary.fallback_segments}; degenerate: '
            f'{summary.degenerate_segments}; pause: 0, messages with either: ') in text
    assert f'warning: {summary.warnings[0]}' in text


def test_missing_input(tmp_path, capsys):
    status, out, err = _run(capsys, tmp_path / 'nothing', tmp_path / 'out')
    assert (status, out) == (1, '')
    assert err == f'ERROR: input bag {tmp_path / "nothing"} does not exist\n'
    assert _listing(tmp_path) == []


@pytest.mark.parametrize('make', ['empty directory', 'bad yaml', 'missing storage file',
                                  'not a database', 'unknown suffix'])
def test_unreadable_input(tmp_path, capsys, make):
    source = tmp_path / 'in'
    if make == 'unknown suffix':
        source = tmp_path / 'in.bag'
        source.write_bytes(b'#ROSBAG V2.0')
    else:
        source.mkdir()
    if make == 'bad yaml':
        (source / 'metadata.yaml').write_text('rosbag2_bagfile_information: [')
    if make in ('missing storage file', 'not a database'):
        _keyframe_bag(tmp_path / 'good')
        (source / 'metadata.yaml').write_text(
            (tmp_path / 'good' / 'metadata.yaml').read_text().replace('good.db3', 'in.db3'))
    if make == 'not a database':
        (source / 'in.db3').write_bytes(b'garbage' * 100)
    status, _, err = _run(capsys, source, tmp_path / 'out')
    assert status == 1
    assert err.startswith(f'ERROR: cannot read input bag {source}: ')
    assert 'Traceback' not in err
    assert not (tmp_path / 'out').exists()


@pytest.mark.parametrize('existing', ['bag', 'empty directory', 'file', 'dangling symlink'])
def test_existing_output_is_never_overwritten(tmp_path, capsys, existing):
    source = _keyframe_bag(tmp_path / 'in')
    target = tmp_path / 'out'
    if existing == 'bag':
        _keyframe_bag(target, messages=1)
    elif existing == 'empty directory':
        target.mkdir()
    elif existing == 'file':
        target.write_text('keep me')
    else:
        target.symlink_to(tmp_path / 'nowhere')
    before = {p: p.read_bytes() for p in tmp_path.rglob('*') if p.is_file()}
    status, _, err = _run(capsys, source, target)
    assert status == 1
    assert err == f'ERROR: output bag {target} exists already; not overwriting it\n'
    assert {p: p.read_bytes() for p in tmp_path.rglob('*') if p.is_file()} == before
    assert _listing(tmp_path) == ['in', 'out']


def test_output_directory_must_exist(tmp_path, capsys):
    source = _keyframe_bag(tmp_path / 'in')
    status, _, err = _run(capsys, source, tmp_path / 'no' / 'out')
    assert status == 1
    assert err == f'ERROR: directory {tmp_path / "no"} of the output bag does not exist\n'


def test_output_directory_must_be_a_directory(tmp_path, capsys):
    source = _keyframe_bag(tmp_path / 'in')
    (tmp_path / 'file').write_text('not a directory')
    status, _, err = _run(capsys, source, tmp_path / 'file' / 'out')
    assert status == 1
    assert err == (f'ERROR: {tmp_path / "file"} is not a directory; the output bag needs an '
                   'existing directory to be written into\n')


@pytest.mark.parametrize('arguments, message', [
    (['--samples-per-segment', '0'], 'argument --samples-per-segment: expected an integer >= 1, '
                                     'got 0'),
    (['--samples-per-segment', 'many'], 'argument --samples-per-segment: expected an integer '
                                        ">= 1, got 'many'"),
    (['--scheme', 'g3'], "argument --scheme: invalid choice: 'g3'"),
    (['--estimation', 'cubic'], "argument --estimation: invalid choice: 'cubic'"),
    (['--storage', 'rosbag1'], "argument --storage: invalid choice: 'rosbag1'"),
    (['--unknown'], 'unrecognized arguments: --unknown'),
    (['--topic', 'keyframes'], "topic 'keyframes' is not a fully qualified ROS 2 topic name"),
    (['--output-topic', '/bad topic'], "output topic '/bad topic' is not a fully qualified"),
    (['--output-topic', '/2d'], "output topic '/2d' is not a fully qualified"),
])
def test_bad_arguments(tmp_path, capsys, arguments, message):
    source = _keyframe_bag(tmp_path / 'in')
    status, out, err = _run(capsys, source, tmp_path / 'out', *arguments)
    assert (status, out) == (1, '')
    assert f'ERROR: {message}' in err
    assert 'Traceback' not in err
    assert not (tmp_path / 'out').exists()


def test_missing_positional_argument(capsys):
    status, _, err = _run(capsys, 'only_input')
    assert status == 1
    assert err.startswith('usage: ratmotion_bag')
    assert 'ERROR: the following arguments are required: OUTPUT_BAG' in err


@pytest.mark.parametrize('kwargs, message', [
    ({'scheme': 'nope'}, "scheme 'nope' is not one of g2"),
    ({'estimation': 'cubic'}, "estimation 'cubic' is not one of auto"),
    ({'samples_per_segment': 2.5}, 'samples per segment must be an integer >= 1, got 2.5'),
    ({'samples_per_segment': True}, 'samples per segment must be an integer >= 1, got True'),
    ({'storage': 'zip'}, "storage 'zip' is not one of sqlite3, mcap"),
    ({'topic': None}, 'topic None is not a fully qualified'),
])
def test_process_bag_checks_its_arguments(tmp_path, kwargs, message):
    with pytest.raises(BagToolError, match=message.replace('(', r'\(')):
        process_bag(tmp_path / 'in', tmp_path / 'out', BagOptions.of(**kwargs))


def test_unknown_topic(tmp_path, capsys):
    source = _keyframe_bag(tmp_path / 'in', extra=[('/notes', STRING, [], [])])
    status, _, err = _run(capsys, source, tmp_path / 'out', '--topic', '/poses')
    assert status == 1
    assert err == (f'ERROR: topic /poses is not in {source}; its topics: /keyframes '
                   f'({POSE_ARRAY}), /notes ({STRING})\n')
    assert _listing(tmp_path) == ['in']


def test_unsupported_topic_type(tmp_path, capsys):
    source = _keyframe_bag(tmp_path / 'in', extra=[('/notes', STRING,
                                                   [(1, bags.string('a'))], [])])
    status, _, err = _run(capsys, source, tmp_path / 'out', '--topic', '/notes')
    assert status == 1
    assert err == (f'ERROR: topic /notes has type {STRING}; supported: {POSE_ARRAY}, '
                   f'{PATH} (keyframes) or geometry_msgs/msg/PoseStamped, '
                   'geometry_msgs/msg/PoseWithCovarianceStamped, nav_msgs/msg/Odometry, '
                   'geometry_msgs/msg/TransformStamped, tf2_msgs/msg/TFMessage (streams)\n')


def test_topic_with_two_types(tmp_path, capsys):
    source = _keyframe_bag(tmp_path / 'in', extra=[('/keyframes', PATH,
                                                   [(1, bags.path())], [])])
    status, _, err = _run(capsys, source, tmp_path / 'out')
    assert status == 1
    assert err.startswith(f'ERROR: topic /keyframes has type {POSE_ARRAY} and {PATH};')


def test_topic_without_messages_writes_nothing_and_exits_2(tmp_path, capsys):
    source = _keyframe_bag(tmp_path / 'in', messages=0)
    status, out, err = _run(capsys, source, tmp_path / 'out')
    assert status == bag_tool.EXIT_NOTHING_WRITTEN == 2
    assert out.startswith(f'could not write {tmp_path / "out"}: /keyframes')
    assert 'messages processed: 0, written: 0' in out
    assert err == (f'ERROR: no output message could be written to /trajectory; no output bag '
                   f'was left at {tmp_path / "out"}\n')
    assert _listing(tmp_path) == ['in']


def test_every_message_skipped_writes_nothing_and_exits_2(tmp_path, capsys):
    positions, quat_xyzw = bags.keyframes(6)
    source = bags.write_bag(tmp_path / 'in', [('/keyframes', POSE_ARRAY, [
        (1, cdr.numpy_to_pose_array(positions[:1], quat_xyzw[:1])), (2, b'\x00\x01')], [])])
    status, out, err = _run(capsys, source, tmp_path / 'out', '--copy-other-topics')
    assert status == 2
    assert 'messages processed: 2, written: 0, skipped: 2' in out
    assert 'skipped message 0 (t = 1 ns): positions must hold at least 2 keyframes' in out
    assert err.startswith('ERROR: no output message could be written')
    assert _listing(tmp_path) == ['in']
    with pytest.raises(NothingWrittenError) as caught:
        process_bag(source, tmp_path / 'again')
    assert caught.value.summary.skipped[1].index == 1
    assert _listing(tmp_path) == ['in']


class _Stop(Exception):
    pass


def _interrupt_after(count, error):
    def progress(done, total):
        if done == count:
            raise error
    return progress


@pytest.mark.parametrize('storage', ['sqlite3', 'mcap'])
@pytest.mark.parametrize('error', [KeyboardInterrupt, _Stop])
def test_interrupted_run_leaves_no_bag(tmp_path, storage, error):
    source = _keyframe_bag(tmp_path / 'in', messages=4)
    with pytest.raises(error):
        process_bag(source, tmp_path / 'out', BagOptions.of(storage=storage),
                    progress=_interrupt_after(2, error))
    assert _listing(tmp_path) == ['in']


def test_failing_conversion_leaves_no_bag(tmp_path, monkeypatch):
    source = _keyframe_bag(tmp_path / 'in', messages=3)
    encode = keyframe_messages.KeyframeMessage.trajectory
    calls = []

    def failing(*args):
        calls.append(args)
        if len(calls) == 2:
            raise MemoryError('out of memory in the middle')
        return encode(*args)

    monkeypatch.setattr(keyframe_messages.KeyframeMessage, 'trajectory', failing)
    with pytest.raises(MemoryError):
        process_bag(source, tmp_path / 'out')
    assert len(calls) == 2
    assert _listing(tmp_path) == ['in']


def test_a_failure_in_the_core_mid_run_leaves_no_bag(tmp_path, monkeypatch):
    source = _keyframe_bag(tmp_path / 'in', messages=5)
    monkeypatch.setattr(keyframe_topics, 'BATCH_MESSAGES', 2)
    solve = keyframe_topics.sample_motions
    calls = []

    def failing(*args, **kwargs):
        calls.append(len(args[0]))
        if len(calls) == 2:
            raise MemoryError('out of memory in the second batch')
        return solve(*args, **kwargs)

    monkeypatch.setattr(keyframe_topics, 'sample_motions', failing)
    with pytest.raises(MemoryError, match='in the second batch'):
        process_bag(source, tmp_path / 'out')
    # The first batch was converted and written, the second failed, the third never started.
    assert calls == [2, 2]
    assert _listing(tmp_path) == ['in']


def _mixed_bag(path):
    """Keyframes, undecodable and rejected keyframe messages and copied notes, interleaved."""
    positions, quat_xyzw = bags.keyframes(6)
    keyframes = [(STAMP + 10 * i, bags.pose_array(5 + i % 4, shift=0.25 * i)) for i in range(9)]
    keyframes[2] = (STAMP + 20, b'\x00\x01\x00\x00\x01')
    keyframes[3] = (STAMP + 30, cdr.numpy_to_pose_array(positions[:1], quat_xyzw[:1]))
    keyframes[7] = (STAMP + 70, b'\x00\x01')
    notes = [(STAMP + 10 * i + 5, bags.string('note %d' % i)) for i in (0, 2, 3, 4, 8)]
    notes += [(STAMP + 61, bags.string('x' * 300)), (STAMP + 62, bags.string('y'))]
    return bags.write_bag(path, [('/keyframes', POSE_ARRAY, keyframes, []),
                                 ('/notes', STRING, notes, [])])


def _outcome(summary):
    return (summary.processed, summary.written, summary.skipped, summary.output_poses,
            summary.perturbed_knots, summary.fallback_segments, summary.adjusted_messages,
            summary.warnings, summary.copied)


@pytest.mark.parametrize('limit', [('BATCH_MESSAGES', 1), ('BATCH_MESSAGES', 2),
                                   ('BATCH_MESSAGES', 3), ('BATCH_BYTES', 1),
                                   ('BATCH_BYTES', 400)])
def test_batches_give_the_bag_of_one_batch(tmp_path, monkeypatch, limit):
    source = _mixed_bag(tmp_path / 'in')
    (tmp_path / 'whole').mkdir()
    (tmp_path / 'batched').mkdir()
    whole = process_bag(source, tmp_path / 'whole' / 'out', BagOptions.of(copy_other_topics=True))
    assert _outcome(whole)[:3] == (9, 6, (
        SkippedMessage(2, STAMP + 20, whole.skipped[0].reason),
        SkippedMessage(3, STAMP + 30, 'positions must hold at least 2 keyframes, got 1'),
        SkippedMessage(7, STAMP + 70, whole.skipped[2].reason)))
    assert whole.skipped[0].reason.startswith('geometry_msgs/msg/PoseArray: truncated')
    assert whole.skipped[2].reason.startswith('geometry_msgs/msg/PoseArray: 2 bytes')
    monkeypatch.setattr(keyframe_topics, *limit)
    progress = []
    batched = process_bag(source, tmp_path / 'batched' / 'out',
                          BagOptions.of(copy_other_topics=True),
                          progress=lambda done, total: progress.append((done, total)))
    assert _outcome(batched) == _outcome(whole)
    assert progress == [(done, 16) for done in range(1, 17)]
    # The same messages written in the same order: the same files, byte for byte.
    for name in ('out.db3', 'metadata.yaml'):
        assert (tmp_path / 'batched' / 'out' / name).read_bytes() == \
            (tmp_path / 'whole' / 'out' / name).read_bytes()
    assert bags.read_bag(tmp_path / 'whole' / 'out')['/notes'][1] == \
        bags.read_bag(source)['/notes'][1]


def test_ctrl_c_in_the_cli(tmp_path, capsys, monkeypatch):
    source = _keyframe_bag(tmp_path / 'in')

    def interrupted(*args, **kwargs):
        raise KeyboardInterrupt

    monkeypatch.setattr(bag_tool_processing, 'process_bag', interrupted)
    status, _, err = _run(capsys, source, tmp_path / 'out')
    assert status == 130
    assert err == 'ERROR: interrupted (SIGINT); nothing was written\n'


def test_output_that_appears_while_writing_is_not_replaced(tmp_path):
    source = _keyframe_bag(tmp_path / 'in', messages=2)
    target = tmp_path / 'out'

    def create_target(done, total):
        if done == total:
            target.mkdir()

    with pytest.raises(BagToolError, match='appeared while writing; not overwriting it'):
        process_bag(source, target, progress=create_target)
    assert _listing(tmp_path) == ['in', 'out']
    assert _listing(target) == []


def test_write_failure_is_a_bag_tool_error(tmp_path, monkeypatch):
    source = _keyframe_bag(tmp_path / 'in', messages=2)

    def no_rename(src, dst):
        raise OSError(28, 'No space left on device')

    monkeypatch.setattr(bag_tool_processing.os, 'rename', no_rename)
    with pytest.raises(BagToolError, match=r'cannot write output bag .*out: the disk is full '
                                           r'\(\[Errno 28\] No space left on device\); '
                                           'nothing was written'):
        process_bag(source, tmp_path / 'out')
    assert _listing(tmp_path) == ['in']


def test_unwritable_output_directory(tmp_path, monkeypatch):
    source = _keyframe_bag(tmp_path / 'in', messages=1)

    def refuse(**kwargs):
        raise PermissionError(13, 'Permission denied')

    monkeypatch.setattr(staging.tempfile, 'mkdtemp', refuse)
    with pytest.raises(BagToolError, match=f'cannot write into {tmp_path}: .*Permission denied'):
        process_bag(source, tmp_path / 'out')


class _Terminal:
    """A stderr stand-in that says it is a terminal and records what is written."""

    def __init__(self):
        self.text = ''

    def isatty(self):
        return True

    def write(self, text):
        self.text += text

    def flush(self):
        pass


def test_progress_bar_only_on_a_terminal(tmp_path, capsys, monkeypatch):
    source = _keyframe_bag(tmp_path / 'in', messages=3)
    status, _, err = _run(capsys, source, tmp_path / 'quiet')
    assert (status, err) == (0, '')
    terminal = _Terminal()
    monkeypatch.setattr(bag_tool.sys, 'stderr', terminal)
    # No redraw between the first and the last message.
    monkeypatch.setattr(bag_tool, 'PROGRESS_PERIOD_S', float('inf'))
    assert bag_tool.main([str(source), str(tmp_path / 'loud')]) == 0
    assert terminal.text == ('\r[' + '#' * 10 + '.' * 20 + ']  33% 1/3 messages'
                             '\r[' + '#' * 30 + '] 100% 3/3 messages\n')


def test_progress_bar_is_redrawn_at_most_once_a_period():
    terminal = _Terminal()
    now = [100.0]
    line = bag_tool._ProgressLine(terminal, clock=lambda: now[0])
    for done, at in ((1, 100.0), (2, 100.05), (3, 100.11), (4, 100.12), (5, 100.13)):
        now[0] = at
        line(done, 5)
    # 1 is the first, 3 comes a period after 1, 5 is the last; 2 and 4 are throttled.
    drawn = [part.split()[-2] for part in terminal.text.split('\r')[1:]]
    assert drawn == ['1/5', '3/5', '5/5']


def test_progress_bar_ends_its_line_before_an_error(tmp_path, monkeypatch):
    source = _keyframe_bag(tmp_path / 'in', extra=[('/notes', STRING,
                                                   [(1, bags.string('a'))], [])])
    terminal = _Terminal()
    monkeypatch.setattr(bag_tool.sys, 'stderr', terminal)
    assert bag_tool.main([str(source), str(tmp_path / 'out'), '--copy-other-topics',
                          '--output-topic', '/notes']) == 1
    assert terminal.text.startswith('ERROR: output topic /notes')
    line = bag_tool._ProgressLine(terminal)
    line.end()
    assert terminal.text.endswith('copy\n')
    line(0, 0)
    assert terminal.text.endswith('] 100% 0/0 messages')


def test_main_reads_sys_argv(tmp_path, capsys, monkeypatch):
    source = _keyframe_bag(tmp_path / 'in', messages=1)
    monkeypatch.setattr(bag_tool.sys, 'argv', ['ratmotion_bag', str(source),
                                               str(tmp_path / 'out')])
    assert bag_tool.main() == 0
    assert Path(tmp_path / 'out' / 'metadata.yaml').is_file()
