# Copyright 2026 ratmotion_ros developers
#
# Licensed under the Apache License, Version 2.0 (the "License").

"""Every benchmark runs in its ``--smoke`` size and prints its ratio lines, so none can rot."""

import os
from pathlib import Path
import re
import subprocess
import sys

import pytest
import ros_env

ROOT = Path(__file__).resolve().parent.parent
BENCHMARKS = ROOT / 'benchmarks'
# Generous: the node benchmark starts four node processes, on a machine that may be loaded.
TIMEOUT_S = 600
NUMBER = r'[0-9]+\.[0-9]+'
# Per script: the ratio lines its smoke run must print, each with how often.
RATIO_LINES = {
    'bench_core.py': [
        (rf'^\| 200 \| .* \({NUMBER}x\) \| .* \({NUMBER}x\) \| .* \({NUMBER}x\) \| .* '
         rf'\({NUMBER}x\) \| [0-9]+ B/kf \|$', 1),
        (r'^ratios: RotationSpline time / ours', 1)],
    'bench_fit_phases.py': [
        (rf'^N = 200: RotationSpline {NUMBER} ms, fit {NUMBER} ms \(ratio {NUMBER}x;', 1),
        # The rest of build_g2 is a difference of timings: below zero in a noisy smoke run.
        (rf'^\| [A-Za-z].* \| -?{NUMBER} \| -?{NUMBER} \|$', 5)],
    'bench_node.py': [
        (rf'^\| naive \(message objects\) \| (false|true) \| 1 \| .* \| {NUMBER}x \|$', 2)],
    'bench_bag_tool.py': [
        (rf'^ratmotion_bag / io baseline     = {NUMBER} \(floor: <= 2\)$', 1),
        (rf'^rosbags objects / ratmotion_bag = {NUMBER} \(floor: >= 5\)$', 1)],
    'bench_streams.py': [
        (rf'^ratmotion_bag / io baseline     = {NUMBER} \(floor: <= 3\)$', 1),
        (rf'^rosbags objects / ratmotion_bag = {NUMBER} \(floor: >= 5\)$', 1),
        (rf'^\| (io baseline|ratmotion_bag|rosbags objects) \| {NUMBER} \| {NUMBER} \| '
         rf'{NUMBER} \|$', 3)],
    'bench_live.py': [
        (rf'^\| (1000|3000) \| {NUMBER} \|$', 2),
        (rf'^per message at 3000 / at 1000 = {NUMBER} \(floor: <= 1.2\)$', 1)],
    'bench_stream_memory.py': [
        (rf'^\| 2000 \| {NUMBER} \| {NUMBER} \| -?{NUMBER} \| {NUMBER} \|$', 1),
        (rf'^ratmotion_bag peak / program = {NUMBER}$', 1)],
    'bench_bulk_write.py': [
        (rf'^\| 0 \| {NUMBER} \| {NUMBER} \| {NUMBER} \|$', 1),
        (rf'^median loop {NUMBER} s, bulk {NUMBER} s; median loop / bulk = {NUMBER}$', 1)],
    'bench_stream_write.py': [
        (rf'^\| 0 \| {NUMBER} \| {NUMBER} \| {NUMBER} \| {NUMBER} \|$', 1),
        (rf'^(one row, 65536|one row, chunk|rows, 65536|current): median {NUMBER} s$', 4),
        (rf'^median (one row, 65536|one row, chunk|rows, 65536) / current = {NUMBER}$', 3)],
}


def test_every_benchmark_has_a_smoke_check():
    assert sorted(path.name for path in BENCHMARKS.glob('*.py')) == sorted(RATIO_LINES)


@pytest.mark.parametrize('script', sorted(RATIO_LINES))
def test_benchmark_smoke_run(script):
    # DDS on loopback for the node benchmark (and harmless for the others).
    env = ros_env.loopback_env()
    env['PYTHONPATH'] = os.pathsep.join(filter(None, [str(ROOT), env.get('PYTHONPATH')]))
    result = subprocess.run([sys.executable, str(BENCHMARKS / script), '--smoke'], cwd=ROOT,
                            env=env, stdin=subprocess.DEVNULL, capture_output=True, text=True,
                            timeout=TIMEOUT_S)
    assert result.returncode == 0, result.stderr
    for pattern, count in RATIO_LINES[script]:
        found = re.findall(pattern, result.stdout, flags=re.MULTILINE)
        assert len(found) == count, f'{pattern!r} in:\n{result.stdout}'
