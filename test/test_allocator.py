"""The opt-in allocator setting: glibc's top pad, left alone where there is no mallopt."""

import ctypes
import platform
import subprocess
import sys

import bag_tool_bags as bags
import pytest
from ratmotion_ros.bag_tool import allocator
from ratmotion_ros.bag_tool import cli as bag_tool


class _Mallopt:
    """A C function that records its calls and returns ``result``."""

    def __init__(self, result):
        self.calls = []
        self.result = result

    def __call__(self, param, value):
        self.calls.append((param, value))
        return self.result


class _Libc:
    def __init__(self, result):
        self.mallopt = _Mallopt(result)


@pytest.mark.skipif(platform.libc_ver()[0] != 'glibc', reason='mallopt is glibc only')
def test_glibc_takes_the_setting():
    # In a process of its own: the setting would outlive the test in this one.
    result = subprocess.run(
        [sys.executable, '-c', 'from ratmotion_ros.bag_tool.allocator import '
         'keep_freed_memory; print(keep_freed_memory())'],
        capture_output=True, text=True, check=True)
    assert result.stdout == 'True\n'


@pytest.mark.parametrize('result, taken', [(1, True), (0, False)])
def test_the_top_pad_is_set_and_a_refusal_reported(monkeypatch, result, taken):
    libc = _Libc(result)
    monkeypatch.setattr(ctypes, 'CDLL', lambda name: libc)
    assert allocator.keep_freed_memory(1 << 20) is taken
    assert libc.mallopt.calls == [(allocator.M_TOP_PAD, 1 << 20)]


@pytest.mark.parametrize('error', [OSError, AttributeError, TypeError])
def test_a_c_library_without_mallopt_is_left_alone(monkeypatch, error):
    def cdll(name):
        raise error('no such library or symbol')

    monkeypatch.setattr(ctypes, 'CDLL', cdll)
    assert allocator.keep_freed_memory() is False


def test_the_command_leaves_the_allocator_alone(monkeypatch, tmp_path, capsys):
    source = bags.write_bag(tmp_path / 'in', [('/keyframes', bags.POSE_ARRAY,
                                               [(1, bags.pose_array())], [])])
    libc = _Libc(1)
    monkeypatch.setattr(ctypes, 'CDLL', lambda *args, **kwargs: libc)
    assert bag_tool.main([str(source), str(tmp_path / 'out')]) == 0
    assert libc.mallopt.calls == []
