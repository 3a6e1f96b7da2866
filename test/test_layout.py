# Copyright 2026 ratmotion_ros developers
#
# Licensed under the Apache License, Version 2.0 (the "License").

"""The front ends' imports: only the tools need matplotlib."""

import os
import subprocess
import sys

import pytest

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))


@pytest.mark.parametrize('module', ['ratmotion_ros.node.node', 'ratmotion_ros.bag_tool.cli',
                                    'ratmotion_ros.bag_tool.processing'])
def test_the_node_and_the_bag_tool_do_not_import_matplotlib(module):
    code = f'import sys, {module}; print("matplotlib" in sys.modules)'
    out = subprocess.run([sys.executable, '-c', code], cwd=ROOT, capture_output=True,
                         text=True, env=dict(os.environ, PYTHONPATH=ROOT), timeout=300)
    assert out.returncode == 0, out.stderr
    assert out.stdout == 'False\n'


def test_the_report_imports_matplotlib():
    code = 'import sys, ratmotion_ros.tools.report; print("matplotlib" in sys.modules)'
    out = subprocess.run([sys.executable, '-c', code], cwd=ROOT, capture_output=True,
                         text=True, env=dict(os.environ, PYTHONPATH=ROOT), timeout=300)
    assert out.returncode == 0, out.stderr
    assert out.stdout == 'True\n'
