"""The command's allocator setting: glibc's top pad, left alone where there is no mallopt."""

import ctypes
import platform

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
    assert allocator.keep_freed_memory(allocator.TOP_PAD_BYTES)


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


def test_the_command_sets_it_before_processing(monkeypatch, tmp_path):
    events = []
    monkeypatch.setattr(bag_tool, 'keep_freed_memory', lambda: events.append('allocator'))

    def process_bag(*args, **kwargs):
        events.append('process')
        raise bag_tool.BagToolError('stop here')

    monkeypatch.setattr(bag_tool, 'process_bag', process_bag)
    assert bag_tool.main([str(tmp_path / 'in'), str(tmp_path / 'out')]) == 1
    assert events == ['allocator', 'process']
