# Copyright 2026 ratmotion_ros developers
#
# Licensed under the Apache License, Version 2.0 (the "License").

"""After the warm-up, no public path compiles a kernel; a process that must compile says so."""

import json
import os
import subprocess
import sys

from ratmotion_ros.bag_tool import cli
from ratmotion_ros.core import warm_up

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(os.path.dirname(HERE))


WARM_UP = 'from ratmotion_ros.core.warm_up import compile_kernels; compile_kernels()'


def _python(*args, env=None):
    """Run the test's interpreter on ``args`` in a fresh process; return its stdout."""
    completed = subprocess.run([sys.executable, *args],
                               env=dict(os.environ, PYTHONPATH=ROOT, **(env or {})), cwd=ROOT,
                               stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
                               timeout=900)
    assert completed.returncode == 0, completed.stderr
    return completed.stdout


def test_no_public_path_compiles_after_the_warm_up():
    _python('-c', WARM_UP)
    # A fresh process, other data, every public path and the front ends' decoded messages.
    record = json.loads(_python(os.path.join(HERE, 'kernel_paths.py')))
    assert set(record) == set(warm_up.kernel_dispatchers())
    compiled = {name: seen['misses'] for name, seen in record.items() if seen['misses']}
    assert not compiled, 'compiled after the warm-up:\n' + json.dumps(compiled, indent=1)
    # Every kernel ran, from the cache: the paths reach all of them.
    assert all(seen['hits'] for seen in record.values()), record


def test_kernels_cached_tells_an_empty_cache(tmp_path):
    code = 'from ratmotion_ros.core.warm_up import kernels_cached; print(kernels_cached())'
    _python('-c', WARM_UP)
    assert _python('-c', code) == 'True\n'
    # numba's cache directory moved to an empty one: nothing is compiled for it yet.
    assert _python('-c', code, env={'NUMBA_CACHE_DIR': str(tmp_path)}) == 'False\n'


def test_kernel_dispatchers_leave_out_inlined_helpers():
    names = warm_up.kernel_dispatchers()
    assert 'ratmotion_ros.core.motion.sampling._sample_kernel' in names
    assert 'ratmotion_ros.core.kernels.dot4' not in names


def _fake_cache(monkeypatch, cached):
    calls = []
    monkeypatch.setattr(warm_up, 'kernels_cached', lambda: cached)
    monkeypatch.setattr(warm_up, 'compile_kernels', lambda: calls.append('compile'))
    return calls


def test_warm_up_says_it_compiles_before_compiling(monkeypatch):
    calls = _fake_cache(monkeypatch, cached=False)
    assert warm_up.warm_up(calls.append, preload=False)
    assert calls == [warm_up.COMPILE_NOTICE, 'compile']


def test_warm_up_with_a_cache_says_nothing(monkeypatch):
    calls = _fake_cache(monkeypatch, cached=True)
    assert not warm_up.warm_up(calls.append)
    assert calls == ['compile']
    calls.clear()
    assert not warm_up.warm_up(calls.append, preload=False)
    assert calls == []


def test_bag_tool_says_it_compiles_first(monkeypatch, tmp_path, capsys):
    _fake_cache(monkeypatch, cached=False)
    assert cli.main([str(tmp_path / 'missing'), str(tmp_path / 'out')]) == 1
    err = capsys.readouterr().err.splitlines()
    assert err[0] == warm_up.COMPILE_NOTICE
    assert err[1].startswith('ERROR: ')
