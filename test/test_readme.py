# Copyright 2026 ratmotion_ros developers
#
# Licensed under the Apache License, Version 2.0 (the "License").

"""
The README against the code: its snippets run, its commands parse, its tables hold.

Every fenced Python block runs (in order, in one namespace, in a temporary directory); every
``ratmotion_bag`` and ``ratmotion_report`` command of an indented code block parses with the
tool's own argument parser, and those on the shipped sample bags run; the option, parameter,
launch argument, executable and diagnostic names and defaults the README gives are the code's.
"""

import os
from pathlib import Path
import re
import shlex
import xml.etree.ElementTree as ElementTree

from diagnostic_msgs.msg import DiagnosticStatus
import pytest
from ratmotion_ros.bag_tool import cli as bag_cli
from ratmotion_ros.bag_tool import processing
from ratmotion_ros.bag_tool.stream_input import STAMPS
from ratmotion_ros.bag_tool.streams import DEFAULT_CHILD_FRAME
from ratmotion_ros.bag_tool.streams import DEFAULT_MAX_GAP_S
from ratmotion_ros.core import ESTIMATIONS
from ratmotion_ros.core import SCHEMES
from ratmotion_ros.node import params
from ratmotion_ros.node.diagnostics import InputCounters
from ratmotion_ros.node.diagnostics import InputReport
from ratmotion_ros.tools import demo
from ratmotion_ros.tools import report
from rclpy.parameter import parameter_dict_from_yaml_file
from rclpy.parameter import parameter_value_to_python

ROOT = Path(__file__).resolve().parents[1]
README = (ROOT / 'README.md').read_text()
# Options whose parser default is None, resolved later to these values.
RESOLVED_DEFAULTS = {'--max-gap': DEFAULT_MAX_GAP_S, '--child-frame': DEFAULT_CHILD_FRAME,
                     '--stamps': STAMPS[0]}
# Options whose default the table describes in words (it depends on the input).
DESCRIBED_DEFAULTS = ('--output-type',)


def _section(text, heading):
    """Return the body of the ``##`` section ``heading`` (up to the next ``##`` heading)."""
    start = text.index('\n## ' + heading + '\n')
    end = text.find('\n## ', start + 1)
    return text[start:] if end < 0 else text[start:end]


def _python_blocks(text):
    return re.findall(r'^```python\n(.*?)^```$', text, re.S | re.M)


def _commands(text):
    """Return the commands of the indented code blocks (words), continuation lines joined."""
    lines, fenced = [], False
    for line in text.splitlines():
        if line.startswith('```'):
            fenced = not fenced
        elif not fenced and line.startswith('    ') and line.strip():
            if lines and lines[-1].endswith('\\'):
                lines[-1] = lines[-1][:-1] + ' ' + line.strip()
            elif lines and line.strip().startswith('['):
                # A usage synopsis goes on without backslashes.
                lines[-1] += ' ' + line.strip()
            else:
                lines.append(line.strip())
    return [shlex.split(line, comments=True) for line in lines]


def _tool_calls(text, tool):
    """Return the argument lists of every command of ``text`` that runs ``tool``."""
    calls = []
    for words in _commands(text):
        if words[:3] == ['ros2', 'run', 'ratmotion_ros']:
            words = words[3:]
        if words and os.path.basename(words[0]) == tool:
            calls.append(words[1:])
    return calls


def _table(text, header):
    """Return the rows (cell texts) of the Markdown table whose first row is ``header``."""
    start = text.index(header + '\n')
    rows = []
    for line in text[start:].splitlines()[2:]:
        if not line.startswith('|'):
            break
        rows.append([cell.strip() for cell in line.strip('|').split('|')])
    return rows


def _code(cell):
    """Return the text of a table cell without backticks, and without a remark in brackets."""
    return cell.split(' (')[0].strip('`')


def _exact(parser):
    """Return ``parser`` refusing abbreviated options: the README spells every option out."""
    parser.allow_abbrev = False
    return parser


def _bag_parser():
    return _exact(bag_cli._parser(SCHEMES, ESTIMATIONS, tuple(processing.STORAGES),
                                  processing.OUTPUT_TYPES, STAMPS, DEFAULT_MAX_GAP_S,
                                  DEFAULT_CHILD_FRAME))


def _options(parser):
    return {option: action for action in parser._actions for option in action.option_strings
            if option.startswith('--') and option != '--help'}


def test_python_blocks_run(tmp_path, monkeypatch):
    blocks = _python_blocks(README)
    assert len(blocks) >= 2
    monkeypatch.chdir(tmp_path)
    (tmp_path / 'bags').symlink_to(ROOT / 'bags')
    namespace = {}
    for index, block in enumerate(blocks):
        exec(compile(block, f'README.md, python block {index}', 'exec'), namespace)


def test_bag_tool_commands_parse():
    calls = [argv for argv in _tool_calls(README, 'ratmotion_bag')
             if not any(word.startswith('[') for word in argv)]
    assert len(calls) >= 5
    for argv in calls:
        _bag_parser().parse_args(argv)


@pytest.mark.parametrize('argv', [
    argv for argv in _tool_calls(README, 'ratmotion_bag') if argv[0].startswith('bags/')],
    ids=lambda argv: argv[1])
def test_bag_tool_commands_on_the_sample_bags_run(argv, tmp_path, monkeypatch, capsys):
    monkeypatch.chdir(tmp_path)
    (tmp_path / 'bags').symlink_to(ROOT / 'bags')
    assert bag_cli.main(argv) == 0, capsys.readouterr().err
    assert (tmp_path / argv[1]).is_dir()


def test_report_commands_parse():
    calls = _tool_calls(README, 'ratmotion_report')
    calls += [shlex.split(text)[1:] for text in re.findall(r'`(ratmotion_report [^`]*)`', README)
              if text != 'ratmotion_report DIR']
    assert len(calls) >= 2
    for argv in calls:
        _exact(report._parser()).parse_args(argv)


def test_bag_tool_synopsis_and_table_name_every_option_with_its_default():
    options = _options(_bag_parser())
    synopsis = [argv for argv in _tool_calls(README, 'ratmotion_bag')
                if any(word.startswith('[') for word in argv)]
    assert len(synopsis) == 1
    assert {word.strip('[]') for word in synopsis[0] if word.strip('[]').startswith('--')} == set(
        options)
    rows = _table(README, '| argument | default | meaning |')
    documented = {_code(name): _code(default) for name, default, _ in rows}
    assert documented.pop('INPUT_BAG') == documented.pop('OUTPUT_BAG') == ''
    assert set(documented) == set(options)
    for option, action in options.items():
        if option in DESCRIBED_DEFAULTS:
            continue
        default = RESOLVED_DEFAULTS.get(option, action.default)
        expected = {None: '', False: 'off'}.get(default, default)
        assert documented[option] == str(expected), option


def _parameter_value(text):
    """Return a default of the README's table as the Python value of the parameter."""
    if text in ('true', 'false'):
        return text == 'true'
    if re.fullmatch(r'-?\d+', text):
        return int(text)
    if re.fullmatch(r'-?[\d.]+(e-?\d+)?', text):
        return float(text)
    return text


def _integer(text):
    """Return the integer that a range end of the README spells: ``1000`` or ``2^30``."""
    base, _, exponent = text.partition('^')
    return int(base) ** int(exponent or 1)


def test_node_parameters_match_the_node_and_the_parameter_file():
    rows = _table(_section(README, 'The ROS 2 node'), '| parameter | default | range | meaning |')
    documented = {_code(name): (_code(default), limits) for name, default, limits, _ in rows}
    assert list(documented) == list(params.DESCRIPTORS)
    defaults = params.NodeSettings()
    # The parameter file as rclpy reads it for the node (its key is `/**`).
    file_values = {name: parameter_value_to_python(parameter.value) for name, parameter in
                   parameter_dict_from_yaml_file(str(ROOT / 'config' / 'ratmotion.yaml'),
                                                 use_wildcard=True).items()}
    assert set(file_values) == set(params.DESCRIPTORS)
    for name, (default, limits) in documented.items():
        value = _parameter_value(default)
        assert value == getattr(defaults, name), name
        assert type(value) is type(getattr(defaults, name)), name
        assert file_values[name] == value and type(file_values[name]) is type(value), name
        integer_range = params.DESCRIPTORS[name].integer_range
        if integer_range:
            low, high = map(_integer, limits.split('..'))
            assert (low, high) == (integer_range[0].from_value, integer_range[0].to_value), name


def test_node_topics_are_the_nodes():
    rows = _table(_section(README, 'The ROS 2 node'), '| topic | type | direction |')
    source = (ROOT / 'ratmotion_ros' / 'node' / 'node.py').read_text()
    found = set(re.findall(r"'(/?[a-z_]+)'", source))
    assert len(rows) == 6
    for name, _, _ in rows:
        assert _code(name) in found, name


def test_diagnostic_values_are_the_nodes():
    paragraph = README[README.index('Its values:'):README.index('Index lists show')]
    documented = set(re.findall(r'`([^`]+)`', paragraph))
    counters = InputCounters('keyframes')
    counters.record(InputReport(4, segments=3), 0.0)
    status = counters.status('ratmotion: keyframes', '/ratmotion', 1.0)
    assert status.level == DiagnosticStatus.OK
    assert documented == {value.key for value in status.values}


def test_launch_arguments_are_the_launch_files():
    section = _section(README, 'With ROS 2 Jazzy installed the usual way')
    documented = dict(re.findall(r'`(\w+):=([^`]*)`', section))
    python_launch = (ROOT / 'launch' / 'ratmotion.launch.py').read_text()
    declared_py = dict(re.findall(
        r"DeclareLaunchArgument\(\s*'(\w+)',\s*default_value='?([^',]*)", python_launch))
    root = ElementTree.parse(ROOT / 'launch' / 'ratmotion.launch.xml').getroot()
    declared_xml = {arg.get('name'): arg.get('default') for arg in root.iter('arg')}
    assert set(documented) == set(declared_py) == set(declared_xml)
    scheme_default = re.search(r'`scheme:=[^`]*` \(default `(\w+)`\)', section).group(1)
    assert scheme_default == declared_py['scheme'] == declared_xml['scheme']


def test_executables_are_the_packages():
    setup = (ROOT / 'setup.py').read_text()
    installed = set(re.findall(r"'(\w+) = ratmotion_ros", setup))
    named = set()
    for words in _commands(README):
        for word in words:
            name = os.path.basename(word)
            if name.startswith('ratmotion_') and name not in ('ratmotion_ros',):
                named.add(name)
    named |= set(re.findall(r'ros2 run ratmotion_ros (\w+)', README))
    assert named and named <= installed
    assert {'ratmotion_bag', 'ratmotion_node', 'ratmotion_report'} <= named


def test_table_1_is_the_measured_report():
    sentence = re.search(r'Table 1 is reproduced by .*?: ([-0-9.e, ]+) for', README, re.S).group(1)
    quoted = [float(value) for value in sentence.split(', ')]
    table = _table((ROOT / 'doc' / 'report.md').read_text(), '| h | distance (paper) | '
                   'distance (measured) | measured / paper | decay exponent (paper) | '
                   'decay exponent (measured) |')
    measured = [float(row[2]) for row in table]
    assert quoted == [float('%.2e' % value) for value in measured]


def test_layout_names_every_module():
    bullets = re.findall(r'^- `([\w/]+/)`: (.*?)(?=^- |\Z)',
                         _section(README, 'Layout'), re.S | re.M)
    folders = {folder: set(re.findall(r'`(\w+\.py)`', text)) for folder, text in bullets}
    for folder in ('ratmotion_ros/', 'ratmotion_ros/core/', 'ratmotion_ros/node/',
                   'ratmotion_ros/bag_tool/', 'ratmotion_ros/tools/', 'msg_adapters/'):
        modules = {path.name for path in (ROOT / folder).glob('*.py')} - {
            '__init__.py', '__main__.py'}
        assert folders[folder] == modules, folder


def test_the_demo_does_what_the_readme_says():
    ran, figure = re.search(r'Runs `([^`]+)`\s+and draws `([^`]+)`',
                            _section(README, 'The demo: `make demo`')).groups()
    words = shlex.split(ran)
    assert words[0] == '.venv/bin/ratmotion_bag'
    assert words[1:] == [str(demo.INPUT_BAG.relative_to(ROOT)),
                         str(demo.OUTPUT_BAG.relative_to(ROOT)), '--copy-other-topics']
    assert figure == str(demo.FIGURE.relative_to(ROOT))
