# Copyright 2026 ratmotion_ros developers
#
# Licensed under the Apache License, Version 2.0 (the "License").

"""Static types: the typed packages pass mypy (setup.cfg), and their public API is annotated."""

import ast
import os
import subprocess
import sys

import pytest

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
# The packages whose public functions, methods and dataclasses are annotated.
TYPED = ('ratmotion_ros/core', 'msg_adapters')


@pytest.mark.linter
def test_mypy(tmp_path):
    completed = subprocess.run(
        [sys.executable, '-m', 'mypy', '--cache-dir', str(tmp_path), *TYPED], cwd=ROOT,
        capture_output=True, text=True, timeout=600)
    assert completed.returncode == 0, completed.stdout + completed.stderr


def _unannotated(path):
    """Yield ``file:line name`` of every public function or method of ``path`` not annotated."""
    with open(path) as source:
        tree = ast.parse(source.read())

    def public(name):
        return not name.startswith('_') or name.startswith('__') and name.endswith('__')

    functions = [node for node in tree.body if isinstance(node, ast.FunctionDef)]
    for cls in (node for node in tree.body if isinstance(node, ast.ClassDef)):
        functions += [node for node in cls.body if isinstance(node, ast.FunctionDef)]
    for node in functions:
        args = node.args.posonlyargs + node.args.args + node.args.kwonlyargs
        args += [a for a in (node.args.vararg, node.args.kwarg) if a is not None]
        bare = [a for a in args if a.annotation is None and a.arg not in ('self', 'cls')]
        if public(node.name) and (bare or node.returns is None):
            yield f'{path}:{node.lineno} {node.name}'


@pytest.mark.linter
def test_public_functions_are_annotated():
    found = []
    for package in TYPED:
        for base, _, files in os.walk(os.path.join(ROOT, package)):
            for name in sorted(f for f in files if f.endswith('.py')):
                found += _unannotated(os.path.join(base, name))
    assert not found, 'not annotated:\n' + '\n'.join(found)
