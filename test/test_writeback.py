"""Early writeback of a bag being written: started for its storage files, skipped elsewhere."""

import ctypes
import platform

import pytest
from ratmotion_ros.bag_tool import writeback


@pytest.mark.skipif(platform.system() != 'Linux', reason='sync_file_range is Linux only')
def test_writeback_starts_for_the_storage_files_only(tmp_path):
    for name in ('bag_0.db3', 'bag_1.mcap', 'metadata.yaml', 'bag_0.db3-journal'):
        (tmp_path / name).write_bytes(b'x' * 4096)
    assert writeback.start_writeback(tmp_path) == 2


def test_nothing_is_done_without_sync_file_range(tmp_path, monkeypatch):
    (tmp_path / 'bag_0.db3').write_bytes(b'x')
    monkeypatch.setattr(writeback, '_SYNC_FILE_RANGE', None)
    assert writeback.start_writeback(tmp_path) == 0


@pytest.mark.parametrize('error', [OSError, AttributeError, TypeError])
def test_a_c_library_without_sync_file_range_gives_none(monkeypatch, error):
    def cdll(name, use_errno):
        raise error('no such library or symbol')

    monkeypatch.setattr(ctypes, 'CDLL', cdll)
    assert writeback._sync_file_range() is None


def test_a_failed_call_is_not_counted(tmp_path, monkeypatch):
    (tmp_path / 'bag_0.db3').write_bytes(b'x')
    calls = []

    def refusing(fd, offset, length, flags):
        calls.append((offset, length, flags))
        return -1

    monkeypatch.setattr(writeback, '_SYNC_FILE_RANGE', refusing)
    assert writeback.start_writeback(tmp_path) == 0
    assert calls == [(0, 0, writeback.SYNC_FILE_RANGE_WRITE)]
