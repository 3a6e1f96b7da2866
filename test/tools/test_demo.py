# Copyright 2026 ratmotion_ros developers
#
# Licensed under the Apache License, Version 2.0 (the "License").

"""The demo prints commands that a shell runs as printed, from where the demo was run."""

import os
from pathlib import Path
import shlex
import subprocess
import sys

from ratmotion_ros.tools import demo

ROOT = Path(__file__).resolve().parents[2]


def _run_demo(tmp_path, monkeypatch, capsys):
    output = tmp_path / 'demo_output'
    monkeypatch.setattr(demo, 'OUTPUT_DIR', output)
    monkeypatch.setattr(demo, 'OUTPUT_BAG', output / 'trajectory_bag')
    monkeypatch.setattr(demo, 'FIGURE', output / 'trajectories.png')
    assert demo.main([]) == 0
    lines = capsys.readouterr().out.splitlines()
    return lines, [line[2:] for line in lines[lines.index('Next, from this directory:') + 1:]]


def test_printed_commands_run_as_printed(tmp_path, monkeypatch, capsys):
    monkeypatch.chdir(tmp_path)
    lines, commands = _run_demo(tmp_path, monkeypatch, capsys)
    ran = shlex.split(lines[0][2:])
    assert os.access(ran[0], os.X_OK), lines[0]
    assert 'bag:    demo_output/trajectory_bag' in lines
    assert len(commands) == len(demo.NEXT_OUTPUTS)
    env = dict(os.environ)
    env.pop('PYTHONPATH', None)
    for line in commands:
        completed = subprocess.run(['/bin/sh', '-c', line], cwd=str(tmp_path), env=env,
                                   stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
                                   timeout=600)
        assert completed.returncode == 0, (line, completed.stderr)
    for name in demo.NEXT_OUTPUTS:
        assert (tmp_path / 'demo_output' / name).is_dir(), name
    # The next run removes their outputs, so that the same commands run again.
    assert _run_demo(tmp_path, monkeypatch, capsys)[1] == commands
    assert sorted(p.name for p in (tmp_path / 'demo_output').iterdir()) == [
        'trajectories.png', 'trajectory_bag']


def test_paths_are_spelled_relative_below_the_working_directory(monkeypatch):
    monkeypatch.chdir(ROOT)
    assert demo.shell_path(ROOT / 'bags' / 'sample_keyframes') == 'bags/sample_keyframes'
    monkeypatch.chdir(ROOT / 'bags')
    assert demo.shell_path(ROOT / 'bags' / 'sample_keyframes') == './sample_keyframes'
    assert demo.shell_path(ROOT / 'doc') == str(ROOT / 'doc')
    assert demo.shell_path('/tmp/a b') == "'/tmp/a b'"


def test_commands_fall_back_to_python_m(monkeypatch, tmp_path):
    monkeypatch.chdir(tmp_path)
    assert demo.command('ratmotion_bag', 'ratmotion_ros.bag_tool') == os.path.join(
        os.path.dirname(sys.executable), 'ratmotion_bag')
    assert (demo.command('no_such_script', 'ratmotion_ros.bag_tool')
            == f'{sys.executable} -m ratmotion_ros.bag_tool')
