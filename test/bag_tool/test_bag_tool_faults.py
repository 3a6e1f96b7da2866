# Copyright 2026 ratmotion_ros developers
#
# Licensed under the Apache License, Version 2.0 (the "License").

"""``ratmotion_bag`` under faults: each is one ``ERROR:`` line, and nothing is left behind."""

import errno
import os
from pathlib import Path
import random
import shutil
import signal
import sqlite3
import subprocess
import sys
import time

import bag_tool_bags as bags
from message_types import PATH
from message_types import POSE_ARRAY
from msg_adapters import cdr
from msg_adapters import Header
from msg_adapters.stamps import INT32_MAX
from msg_adapters.stamps import NS_PER_S
import numpy as np
import pytest
from ratmotion_ros.bag_tool import cli as bag_tool
from ratmotion_ros.bag_tool import keyframe_topics
from ratmotion_ros.bag_tool import processing as bag_tool_processing
from ratmotion_ros.bag_tool import staging
from ratmotion_ros.bag_tool.errors import BagToolError
from ratmotion_ros.bag_tool.options import BagOptions
from ratmotion_ros.bag_tool.processing import process_bag
from ratmotion_ros.limits import MAX_OUTPUT_BYTES
from rosbags.rosbag2 import Reader
from rosbags.rosbag2 import Writer

ROOT = Path(__file__).resolve().parents[2]
SUFFIXES = {'sqlite3': 'db3', 'mcap': 'mcap'}
# Generous: the machine may be loaded by other work.
TIMEOUT_S = 120.0
POLL_S = 0.005


def _run(capsys, *argv):
    status = bag_tool.main([str(arg) for arg in argv])
    out, err = capsys.readouterr()
    return status, out, err


def _keyframe_bag(path, storage='sqlite3', messages=3, poses=9):
    frames = [(10 ** 9 + i, bags.pose_array(poses, shift=0.01 * i)) for i in range(messages)]
    return bags.write_bag(path, [('/keyframes', POSE_ARRAY, frames, [])], storage)


def _assert_error(status, out, err, prefix):
    assert (status, out) == (1, '')
    assert err.startswith(f'ERROR: {prefix}')
    assert err.count('\n') == 1 and 'Traceback' not in err


def _tmpfs(mount_point, options):
    """Mount a tmpfs at ``mount_point``, yield it, unmount it; skip where mount fails."""
    mount_point.mkdir()
    if shutil.which('mount') is None:
        pytest.skip('no mount command')
    result = subprocess.run(['mount', '-t', 'tmpfs', '-o', options, 'tmpfs', str(mount_point)],
                            capture_output=True, text=True)
    if result.returncode != 0:
        pytest.skip(f'cannot mount a tmpfs here: {result.stderr.strip()}')
    yield mount_point
    subprocess.run(['umount', str(mount_point)], check=True)


@pytest.fixture
def small_disk(tmp_path):
    """Mount a 256 kB tmpfs (needs the right to mount)."""
    yield from _tmpfs(tmp_path / 'small', 'size=256k')


@pytest.fixture
def read_only_disk(tmp_path):
    """Mount a read-only tmpfs, refused even to root."""
    yield from _tmpfs(tmp_path / 'read_only', 'ro,size=64k')


# --- Output: full disk, read-only disk, names too long --------------------------------------


@pytest.mark.parametrize('storage', ['sqlite3', 'mcap'])
def test_a_full_disk_is_an_error_and_leaves_nothing(tmp_path, capsys, small_disk, storage):
    # 200 trajectories of 9 kB: far more than the disk holds.
    source = _keyframe_bag(tmp_path / 'in', messages=200)
    target = small_disk / 'out'
    status, out, err = _run(capsys, source, target, '--storage', storage)
    _assert_error(status, out, err, f'cannot write output bag {target}: the disk is full (')
    assert err.endswith('; nothing was written\n')
    assert os.listdir(small_disk) == []


@pytest.mark.parametrize('call', ['write', 'close'])
@pytest.mark.parametrize('error', [sqlite3.OperationalError('database or disk is full'),
                                   OSError(errno.ENOSPC, 'No space left on device')])
def test_an_injected_full_disk_is_an_error_and_leaves_nothing(tmp_path, capsys, monkeypatch,
                                                              call, error):
    source = _keyframe_bag(tmp_path / 'in', messages=3)
    calls = []
    original = getattr(Writer, call)

    def failing(*args):
        calls.append(args)
        if len(calls) == 2 or call == 'close':
            raise error
        return original(*args)

    monkeypatch.setattr(Writer, call, failing)
    status, out, err = _run(capsys, source, tmp_path / 'out')
    _assert_error(status, out, err, f'cannot write output bag {tmp_path / "out"}: the disk is '
                                    f'full ({error}); nothing was written')
    assert os.listdir(tmp_path) == ['in']


def test_a_read_only_directory_is_an_error(tmp_path, capsys, read_only_disk):
    source = _keyframe_bag(tmp_path / 'in')
    status, out, err = _run(capsys, source, read_only_disk / 'out')
    _assert_error(status, out, err, f'cannot write into {read_only_disk}: [Errno 30] ')
    assert os.listdir(read_only_disk) == []


@pytest.mark.parametrize('storage', ['sqlite3', 'mcap'])
def test_an_output_name_too_long_is_an_error_that_states_the_limit(tmp_path, capsys, storage):
    source = _keyframe_bag(tmp_path / 'in', messages=1)
    status, out, err = _run(capsys, source, tmp_path / ('x' * 300), '--storage', storage)
    _assert_error(status, out, err, f'output bag name {"x" * 40}... is 300 bytes long; in '
                                    f'{tmp_path} with {storage} storage it may have at most ')
    assert os.listdir(tmp_path) == ['in']
    # The longest name the message allows works; one byte more does not.
    longest = int(err.split('may have at most ')[1].split()[0])
    for length, status in ((longest + 1, 1), (longest, 0)):
        assert _run(capsys, source, tmp_path / ('y' * length), '--storage', storage)[0] == \
            status
    assert sorted(os.listdir(tmp_path)) == ['in', 'y' * longest]
    # And it reads back.
    assert 'written: 1' in _run(capsys, tmp_path / ('y' * longest), tmp_path / 'again',
                                '--topic', '/trajectory')[1]


def test_an_input_name_too_long_is_an_error(tmp_path, capsys):
    status, out, err = _run(capsys, tmp_path / ('x' * 300), tmp_path / 'out')
    _assert_error(status, out, err, f'cannot read input bag {tmp_path / ("x" * 300)}: ')
    assert 'File name too long' in err


# --- Input: damaged storage and metadata ------------------------------------------------------


def _damaged_copies(tmp_path, storage, count, seed):
    """Yield bag directories whose storage file is truncated or has bytes overwritten."""
    source = _keyframe_bag(tmp_path / 'in', storage, messages=20)
    storage_file = f'in.{SUFFIXES[storage]}'
    data = (source / storage_file).read_bytes()
    rng = random.Random(seed)
    for case in range(count):
        copy = tmp_path / f'damaged_{case}'
        shutil.copytree(source, copy)
        if case % 2 == 0:
            damaged = data[:rng.randrange(len(data))]
        else:
            damaged = bytearray(data)
            for _ in range(rng.choice([1, 4, 16])):
                damaged[rng.randrange(len(damaged))] = rng.randrange(256)
        (copy / storage_file).write_bytes(bytes(damaged))
        yield copy


@pytest.mark.parametrize('storage', ['sqlite3', 'mcap'])
def test_damaged_storage_is_an_error_or_skipped_messages_never_a_traceback(tmp_path, capsys,
                                                                           storage):
    outcomes = []
    for case, source in enumerate(_damaged_copies(tmp_path, storage, 60, seed=16)):
        target = tmp_path / f'out_{case}'
        status, out, err = _run(capsys, source, target)
        outcomes.append(status)
        if status == 1:
            _assert_error(status, out, err, f'cannot read input bag {source}: ')
            assert not target.exists()
        else:
            # Damage inside a message's bytes: the message is skipped, the run completes.
            assert (status, err) == (0, '')
            shutil.rmtree(target)
        assert not [name for name in os.listdir(tmp_path) if name.startswith('.')]
    assert outcomes.count(1) >= 20


@pytest.mark.parametrize('storage', ['sqlite3', 'mcap'])
def test_a_storage_text_that_is_not_utf8_is_an_error(tmp_path, capsys, storage):
    source = _keyframe_bag(tmp_path / 'in', storage)
    storage_file = source / f'in.{SUFFIXES[storage]}'
    text = b'std_msgs/Header header'
    data = storage_file.read_bytes()
    assert text in data
    storage_file.write_bytes(data.replace(text, b'\xff' + text[1:]))
    status, out, err = _run(capsys, source, tmp_path / 'out')
    _assert_error(status, out, err, f'cannot read input bag {source}: expected a rosbag2 bag, '
                                    'found damaged or truncated data (UnicodeDecodeError: ')
    assert os.listdir(tmp_path) == ['in']


@pytest.mark.parametrize('metadata', ['directory', 'missing', 'not utf-8', 'not yaml', 'empty',
                                      'a number', 'missing keys', 'version 99'])
def test_unreadable_metadata_is_an_error(tmp_path, capsys, metadata):
    source = _keyframe_bag(tmp_path / 'in')
    path = source / 'metadata.yaml'
    text = path.read_text()
    path.unlink()
    if metadata == 'directory':
        path.mkdir()
    elif metadata != 'missing':
        path.write_bytes({
            'not utf-8': b'\xff\xfe' + text.encode(),
            # Its parser's message spans lines: the error is still one line.
            'not yaml': b'rosbag2_bagfile_information: [',
            'empty': b'',
            'a number': b'42\n',
            'missing keys': b'rosbag2_bagfile_information:\n  version: 9\n',
            'version 99': text.replace('version: 9', 'version: 99').encode(),
        }[metadata])
    status, out, err = _run(capsys, source, tmp_path / 'out')
    _assert_error(status, out, err, f'cannot read input bag {source}: ')
    if metadata == 'missing':
        assert err.endswith('expected a rosbag2 bag directory, with a metadata.yaml, found '
                            'none\n')
    assert os.listdir(tmp_path) == ['in']


# --- Outputs the tool refuses: over the cap, not encodable ----------------------------------


def test_a_trajectory_over_the_cap_is_skipped_before_it_is_computed(tmp_path, capsys,
                                                                    monkeypatch):
    positions, quat_xyzw = bags.keyframes(9)
    stamps = 10 ** 9 * np.arange(1, 10)
    long_frame = cdr.numpy_to_path(positions, quat_xyzw, stamps, Header(1, 0, 'f' * 10_000))
    source = bags.write_bag(tmp_path / 'in', [('/keyframes', PATH, [
        (1, bags.path(9)), (2, long_frame), (3, bags.path(3))], [])])
    solved = []
    solve = keyframe_topics.sample_motions

    def counting(keyframes, *args, **kwargs):
        solved.extend(len(entry[0]) for entry in keyframes)
        return solve(keyframes, *args, **kwargs)

    monkeypatch.setattr(keyframe_topics, 'sample_motions', counting)
    # 161 poses with a 10 kB frame id in every pose: the real encoded size, over 1 MB.
    size = cdr.path_size(161, 'f' * 10_000)
    assert size > 10 ** 6 > cdr.path_size(161, 'map')
    status, out, err = _run(capsys, source, tmp_path / 'out', '--max-output-bytes', 10 ** 6)
    assert (status, err) == (0, '')
    assert ('skipped message 1 (t = 2 ns): its trajectory of 161 poses would take '
            f'{size} bytes; the output cap is 1000000 bytes (max output bytes)') in out
    assert 'written: 2, skipped: 1' in out
    assert solved == [9, 3]


def test_the_default_cap_is_the_shared_limit(capsys):
    help_text = bag_tool._parser(('g2',), ('auto',), ('sqlite3',), ('path',), ('header',), 0.5,
                                 'base_link').format_help()
    assert f'({MAX_OUTPUT_BYTES})' in help_text


def test_runs_of_messages_are_solved_within_the_cap(tmp_path, monkeypatch):
    source = _keyframe_bag(tmp_path / 'in', messages=7)
    batches = []
    solve = keyframe_topics.sample_motions

    def counting(keyframes, *args, **kwargs):
        batches.append(len(keyframes))
        return solve(keyframes, *args, **kwargs)

    monkeypatch.setattr(keyframe_topics, 'sample_motions', counting)
    one = cdr.pose_array_size(161, 'world')
    summary = process_bag(source, tmp_path / 'out', BagOptions.of(max_output_bytes=3 * one))
    assert summary.written == 7
    # At most 3 trajectories' bytes per core call.
    assert batches == [3, 3, 1]


@pytest.mark.parametrize('scheme, written', [('g2', 3), ('g1', 0)])
def test_the_cap_counts_two_g1_segments_per_interval(tmp_path, capsys, scheme, written):
    source = _keyframe_bag(tmp_path / 'in')
    # 9 keyframes: 161 poses with g2, 321 with g1 (two segments per keyframe interval).
    cap = cdr.pose_array_size(161, 'world')
    status, out, err = _run(capsys, source, tmp_path / 'out', '--scheme', scheme,
                            '--max-output-bytes', cap)
    assert status == (0 if written else 2)
    assert f'written: {written}, skipped: {3 - written}' in out
    if not written:
        assert (f'its trajectory of 321 poses would take {cdr.pose_array_size(321, "world")} '
                f'bytes; the output cap is {cap} bytes') in out


@pytest.mark.parametrize('samples, cap', [(10 ** 30, MAX_OUTPUT_BYTES), (10, 600)])
def test_samples_per_segment_over_the_cap_is_an_argument_error(tmp_path, capsys, samples, cap):
    source = _keyframe_bag(tmp_path / 'in')
    status, out, err = _run(capsys, source, tmp_path / 'out', '--samples-per-segment', samples,
                            '--max-output-bytes', cap)
    smallest = cdr.pose_array_size(samples + 1, '')
    _assert_error(status, out, err, f'samples per segment {samples} is too large: a message of '
                                    f'just 2 keyframes would give {samples + 1} poses, '
                                    f'{smallest} bytes, and the output cap is {cap} bytes')
    assert os.listdir(tmp_path) == ['in']


@pytest.mark.parametrize('value', ['0', '-5', 'lots'])
def test_max_output_bytes_must_be_a_positive_integer(tmp_path, capsys, value):
    source = _keyframe_bag(tmp_path / 'in')
    status, out, err = _run(capsys, source, tmp_path / 'out', '--max-output-bytes', value)
    assert (status, out) == (1, '')
    assert 'ERROR: argument --max-output-bytes: expected an integer >= 1, got ' in err


@pytest.mark.parametrize('value', [0, 2.0, True, None])
def test_process_bag_checks_max_output_bytes(tmp_path, value):
    with pytest.raises(BagToolError,
                       match=f'max output bytes must be an integer >= 1, got {value!r}'):
        process_bag(tmp_path / 'in', tmp_path / 'out', BagOptions.of(max_output_bytes=value))


def test_stamps_past_int32_seconds_are_a_skipped_message(tmp_path, capsys):
    positions, quat_xyzw = bags.keyframes(3)
    # The last pose at the last representable nanosecond: samples round past it.
    last = INT32_MAX * NS_PER_S + NS_PER_S - 1
    late = cdr.numpy_to_path(positions, quat_xyzw, np.array([0, last // 2, last]),
                             Header(0, 0, 'map'))
    source = bags.write_bag(tmp_path / 'in', [('/keyframes', PATH, [
        (1, late), (2, bags.path(4))], [])])
    status, out, err = _run(capsys, source, tmp_path / 'out')
    assert (status, err) == (0, '')
    assert 'written: 1, skipped: 1' in out
    assert 'skipped message 0 (t = 1 ns): its trajectory cannot be encoded: stamps_ns must ' \
           'fit an int32 sec field' in out
    assert [t for t, _ in bags.read_bag(tmp_path / 'out')['/trajectory'][1]] == [2]


# --- Stale staging directories ----------------------------------------------------------------


def _dead_pid():
    process = subprocess.Popen([sys.executable, '-c', ''])
    process.wait()
    return process.pid


def test_stale_staging_of_dead_processes_is_removed_and_reported(tmp_path, capsys):
    source = _keyframe_bag(tmp_path / 'in', messages=1)
    dead = _dead_pid()
    stale = tmp_path / f'.ratmotion_bag.{dead}.abcd_123.partial'
    (stale / 'old').mkdir(parents=True)
    (stale / 'old' / 'old.db3').write_bytes(b'half a bag')
    empty = tmp_path / f'.ratmotion_bag.{dead}.zzzzzzzz.partial'
    empty.mkdir()
    kept = {
        # A live process (this one) may still be writing.
        f'.ratmotion_bag.{os.getpid()}.abcdefgh.partial': ['live'],
        # Holding something else than one bag directory: not the tool's.
        f'.ratmotion_bag.{dead}.aaaaaaaa.partial': ['one', 'two'],
        # Not a staging name.
        f'.ratmotion_bag.{dead}.abc.partial': ['odd'],
        f'.other_tool.{dead}.abcdefgh.partial': ['odd'],
    }
    for name, children in kept.items():
        for child in children:
            (tmp_path / name / child).mkdir(parents=True)
    (tmp_path / f'.ratmotion_bag.{dead}.bbbbbbbb.partial').write_text('a file')
    (tmp_path / f'.ratmotion_bag.{dead}.cccccccc.partial').mkdir()
    (tmp_path / f'.ratmotion_bag.{dead}.cccccccc.partial' / 'notes.txt').write_text('mine')
    status, out, err = _run(capsys, source, tmp_path / 'out')
    assert status == 0 and 'wrote' in out
    assert err == (f'removed {stale}: staging directory of process {dead}, which no longer '
                   f'runs\nremoved {empty}: staging directory of process {dead}, which no '
                   'longer runs\n')
    assert sorted(os.listdir(tmp_path)) == sorted([
        'in', 'out', f'.ratmotion_bag.{dead}.bbbbbbbb.partial',
        f'.ratmotion_bag.{dead}.cccccccc.partial', *kept])


def test_no_stale_staging_when_the_output_directory_is_missing(tmp_path):
    assert staging.remove_stale_staging(tmp_path / 'missing' / 'out') == ()


def test_an_entry_that_cannot_be_examined_is_left_alone(tmp_path, monkeypatch):
    stale = tmp_path / f'.ratmotion_bag.{_dead_pid()}.abcdefgh.partial'
    stale.mkdir()

    def refuse(entry):
        raise PermissionError(13, 'Permission denied', str(entry))

    monkeypatch.setattr(staging, '_stale_staging_pid', refuse)
    assert staging.remove_stale_staging(tmp_path / 'out') == ()
    assert stale.is_dir()


def test_staging_directories_carry_the_pid(tmp_path):
    source = _keyframe_bag(tmp_path / 'in', messages=2)
    seen = []

    def look(done, total):
        seen.extend(name for name in os.listdir(tmp_path) if name.endswith('.partial'))

    process_bag(source, tmp_path / 'out', progress=look)
    assert seen and all(name.startswith(f'.ratmotion_bag.{os.getpid()}.') for name in seen)
    assert staging._STAGING.fullmatch(seen[0])


# --- A reader that closes stdout early ------------------------------------------------------


@pytest.mark.parametrize('messages, status', [(3, 0), (0, bag_tool.EXIT_NOTHING_WRITTEN)])
def test_a_closed_stdout_loses_the_summary_not_the_run(tmp_path, messages, status):
    # As `ratmotion_bag IN OUT | head -0`: the pipe is closed before the summary is written.
    source = _keyframe_bag(tmp_path / 'in', messages=messages)
    read_end, write_end = os.pipe()
    os.close(read_end)
    try:
        result = subprocess.run(
            [sys.executable, '-m', 'ratmotion_ros.bag_tool', str(source),
             str(tmp_path / 'out')], cwd=ROOT, stdin=subprocess.DEVNULL, stdout=write_end,
            stderr=subprocess.PIPE, text=True, timeout=TIMEOUT_S)
    finally:
        os.close(write_end)
    assert result.returncode == status
    assert 'Traceback' not in result.stderr and 'BrokenPipe' not in result.stderr
    if status == 0:
        assert result.stderr == ''
        with Reader(tmp_path / 'out') as reader:
            assert reader.message_count == messages
    else:
        assert result.stderr.startswith('ERROR: no output message could be written')
        assert not (tmp_path / 'out').exists()


# --- Signals, in a process of its own ----------------------------------------------------------


def _start_tool(source, target, *options):
    return subprocess.Popen(
        [sys.executable, '-m', 'ratmotion_ros.bag_tool', str(source), str(target),
         *map(str, options)],
        cwd=ROOT, stdin=subprocess.DEVNULL, stdout=subprocess.PIPE, stderr=subprocess.PIPE,
        text=True, preexec_fn=_default_stop_signals)


def _default_stop_signals():
    # A test run started in the background inherits SIGINT ignored, and the tool keeps an
    # ignored signal ignored: the child starts from the default dispositions instead.
    for signum in (signal.SIGINT, signal.SIGTERM):
        signal.signal(signum, signal.SIG_DFL)


def _wait_for(process, condition, what):
    deadline = time.monotonic() + TIMEOUT_S
    while not condition():
        if process.poll() is not None:
            raise AssertionError(f'the tool exited with {process.returncode} before {what}: '
                                 f'{process.stderr.read()}')
        if time.monotonic() > deadline:
            process.kill()
            raise AssertionError(f'no {what} within {TIMEOUT_S} s')
        time.sleep(POLL_S)


def _catches(pid, signum):
    """Whether process ``pid`` has a handler for ``signum`` (its SigCgt mask in /proc)."""
    try:
        status = Path(f'/proc/{pid}/status').read_text()
    except OSError:
        return False
    mask = next(line.split()[1] for line in status.splitlines() if line.startswith('SigCgt:'))
    return bool(int(mask, 16) >> (signum - 1) & 1)


def _staging_bytes(directory):
    return sum(path.stat().st_size for path in directory.glob('.*.partial/*/*.*')
               if path.suffix in ('.db3', '.mcap'))


def _assert_stopped(process, signum, status, what, directory):
    """Send ``signum``; assert the exit status, the one ERROR line, and nothing left."""
    process.send_signal(signum)
    out, err = process.communicate(timeout=TIMEOUT_S)
    assert (process.returncode, out) == (status, '')
    assert err == f'ERROR: {what}; nothing was written\n'
    assert os.listdir(directory) == ['in']


def _big_bag(path, storage):
    # Trajectories of 218 kB each, 300 MB in all: the run is far from done at 4 MB.
    return _keyframe_bag(path, storage, messages=1500, poses=40)


needs_proc = pytest.mark.skipif(not Path('/proc/self/status').exists(),
                                reason='needs /proc to see the handlers installed')


@needs_proc
@pytest.mark.parametrize('signum, status, what', [
    (signal.SIGTERM, 143, 'terminated (SIGTERM)'),
    (signal.SIGINT, 130, 'interrupted (SIGINT)')])
def test_a_signal_at_start_up(tmp_path, signum, status, what):
    source = _keyframe_bag(tmp_path / 'in', messages=2)
    process = _start_tool(source, tmp_path / 'out')
    # The handlers are installed first thing, before the core and rosbags are imported.
    _wait_for(process, lambda: _catches(process.pid, signal.SIGTERM), 'signal handlers')
    _assert_stopped(process, signum, status, what, tmp_path)


@needs_proc
@pytest.mark.parametrize('signum, status, what, storage', [
    (signal.SIGTERM, 143, 'terminated (SIGTERM)', 'sqlite3'),
    (signal.SIGTERM, 143, 'terminated (SIGTERM)', 'mcap'),
    (signal.SIGINT, 130, 'interrupted (SIGINT)', 'sqlite3')])
def test_a_signal_mid_computation_removes_the_staging(tmp_path, signum, status, what, storage):
    source = _big_bag(tmp_path / 'in', storage)
    process = _start_tool(source, tmp_path / 'out', '--samples-per-segment', 100,
                          '--storage', storage)
    _wait_for(process, lambda: _staging_bytes(tmp_path) > 4 << 20, 'output being written')
    _assert_stopped(process, signum, status, what, tmp_path)


@needs_proc
def test_staging_left_by_sigkill_is_removed_by_the_next_run(tmp_path, capsys):
    source = _big_bag(tmp_path / 'in', 'sqlite3')
    process = _start_tool(source, tmp_path / 'killed', '--samples-per-segment', 100)
    _wait_for(process, lambda: _staging_bytes(tmp_path) > 4 << 20, 'output being written')
    process.kill()
    process.communicate(timeout=TIMEOUT_S)
    [staging] = [name for name in os.listdir(tmp_path) if name.endswith('.partial')]
    assert staging.startswith(f'.ratmotion_bag.{process.pid}.')
    small = _keyframe_bag(tmp_path / 'small', messages=1)
    status, out, err = _run(capsys, small, tmp_path / 'out')
    assert status == 0
    assert err == (f'removed {tmp_path / staging}: staging directory of process '
                   f'{process.pid}, which no longer runs\n')
    assert sorted(os.listdir(tmp_path)) == ['in', 'out', 'small']


def test_the_handlers_are_restored_and_an_ignored_signal_stays_ignored(tmp_path, capsys,
                                                                       monkeypatch):
    source = _keyframe_bag(tmp_path / 'in', messages=1)
    # SIGINT handled (whatever this test process inherited), SIGTERM ignored.
    inherited = signal.signal(signal.SIGINT, signal.default_int_handler)
    before = signal.getsignal(signal.SIGINT)
    previous = signal.signal(signal.SIGTERM, signal.SIG_IGN)
    seen = []

    def look(*args, **kwargs):
        seen.append((signal.getsignal(signal.SIGINT), signal.getsignal(signal.SIGTERM)))
        raise BagToolError('stop here')

    monkeypatch.setattr(bag_tool_processing, 'process_bag', look)
    try:
        assert _run(capsys, source, tmp_path / 'out')[0] == 1
        assert seen == [(bag_tool._on_signal, signal.SIG_IGN)]
        assert signal.getsignal(signal.SIGINT) is before
        assert signal.getsignal(signal.SIGTERM) is signal.SIG_IGN
    finally:
        signal.signal(signal.SIGTERM, previous)
        signal.signal(signal.SIGINT, inherited)
