# Copyright 2026 ratmotion_ros developers
#
# Licensed under the Apache License, Version 2.0 (the "License").

"""
The README and the reference pages under doc/ against the code.

The README is short and links the reference pages, where the detailed text lives. In every
page, the fenced Python blocks run (in order, in one namespace per page, in a temporary
directory); every ``ratmotion_bag`` and ``ratmotion_report`` command of an indented code block
parses with the tool's own argument parser, and those on the shipped sample bags run; the
option, parameter, launch argument, executable, diagnostic and module names and defaults the
pages give are the code's; every relative link leads to a file and heading that exist.
"""

import os
from pathlib import Path
import re
import shlex
import xml.etree.ElementTree as ElementTree

from diagnostic_msgs.msg import DiagnosticStatus
import pytest
from ratmotion_ros.bag_tool import cli as bag_cli
from ratmotion_ros.bag_tool import options
from ratmotion_ros.core import ESTIMATIONS
from ratmotion_ros.core import SCHEMES
from ratmotion_ros.node import params
from ratmotion_ros.node.diagnostics import InputCounters
from ratmotion_ros.node.diagnostics import InputReport
from ratmotion_ros.streams.poses import STAMPS
from ratmotion_ros.streams.resample import DEFAULT_CHILD_FRAME
from ratmotion_ros.streams.resample import DEFAULT_MAX_GAP_S
from ratmotion_ros.tools import demo
from ratmotion_ros.tools import report
from rclpy.parameter import parameter_dict_from_yaml_file
from rclpy.parameter import parameter_value_to_python

ROOT = Path(__file__).resolve().parents[1]
README = (ROOT / 'README.md').read_text()
# The reference pages: where the README's detail lives.
PAGES = ('doc/python-api.md', 'doc/bag-tool.md', 'doc/node.md', 'doc/layout.md')
DOCS = {'README.md': README, **{page: (ROOT / page).read_text() for page in PAGES}}
BAG_TOOL, NODE, LAYOUT = DOCS['doc/bag-tool.md'], DOCS['doc/node.md'], DOCS['doc/layout.md']
# Fewest Python blocks each page must have: every one of them runs.
PYTHON_BLOCKS = {'README.md': 1, 'doc/python-api.md': 2, 'doc/bag-tool.md': 1}
# Every Markdown file whose relative links are checked.
MARKDOWN = ('README.md', 'bags/README.md', 'benchmarks/README.md', 'doc/design-notes.md',
            'doc/report.md', 'doc/theory.md') + PAGES
README_MAX_LINES = 300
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
    assert rows, header
    return rows


def _all_tool_calls(tool):
    """Return ``{page: argument lists}`` of the commands running ``tool`` in every page."""
    return {name: _tool_calls(text, tool) for name, text in DOCS.items()}


def _anchor(heading):
    """Return the anchor of a Markdown heading, as GitHub makes it."""
    return re.sub(r'[^\w\- ]', '', heading.strip().lower()).replace(' ', '-')


def _code(cell):
    """Return the text of a table cell without backticks, and without a remark in brackets."""
    return cell.split(' (')[0].strip('`')


def _exact(parser):
    """Return ``parser`` refusing abbreviated options: the README spells every option out."""
    parser.allow_abbrev = False
    return parser


def _bag_parser():
    return _exact(bag_cli._parser(SCHEMES, ESTIMATIONS, tuple(options.STORAGES),
                                  options.OUTPUT_TYPES, STAMPS, DEFAULT_MAX_GAP_S,
                                  DEFAULT_CHILD_FRAME))


def _options(parser):
    return {option: action for action in parser._actions for option in action.option_strings
            if option.startswith('--') and option != '--help'}


def test_readme_is_short_and_links_every_reference_page():
    assert len(README.splitlines()) <= README_MAX_LINES
    assert 'make demo' in README and 'make test' in README
    for page in PAGES + ('doc/theory.md', 'doc/design-notes.md', 'benchmarks/README.md'):
        assert f']({page})' in README, page


@pytest.mark.parametrize('name', MARKDOWN)
def test_relative_links_lead_to_files_and_headings(name):
    path = ROOT / name
    links = re.findall(r'\]\(([^)#\s]*)(?:#([^)\s]*))?\)', path.read_text())
    relative = [(target, anchor) for target, anchor in links
                if not re.match(r'[a-z]+:', target)]
    for target, anchor in relative:
        linked = (path.parent / target).resolve() if target else path
        assert linked.exists(), (name, target)
        if anchor:
            headings = re.findall(r'^#+ (.*)$', linked.read_text(), re.M)
            assert anchor in {_anchor(heading) for heading in headings}, (name, target, anchor)
    if name == 'README.md':
        # The pattern finds links: the README has a dozen.
        assert len(relative) >= len(PAGES), name


@pytest.mark.parametrize('name', DOCS)
def test_python_blocks_run(name, tmp_path, monkeypatch):
    blocks = _python_blocks(DOCS[name])
    assert len(blocks) >= PYTHON_BLOCKS.get(name, 0)
    monkeypatch.chdir(tmp_path)
    (tmp_path / 'bags').symlink_to(ROOT / 'bags')
    namespace = {}
    for index, block in enumerate(blocks):
        exec(compile(block, f'{name}, python block {index}', 'exec'), namespace)


def test_bag_tool_commands_parse():
    calls = {name: [argv for argv in argvs if not any(word.startswith('[') for word in argv)]
             for name, argvs in _all_tool_calls('ratmotion_bag').items()}
    # The README gives a few examples; the tool's page, the details.
    assert len(calls['README.md']) >= 3 and len(calls['doc/bag-tool.md']) >= 4
    for argv in sum(calls.values(), []):
        _bag_parser().parse_args(argv)


def _sample_bag_calls():
    """Return ``(page, argv)`` of every ``ratmotion_bag`` command on the shipped sample bags."""
    return [(name, argv) for name, argvs in _all_tool_calls('ratmotion_bag').items()
            for argv in argvs if argv[0].startswith('bags/')]


def test_the_pages_run_the_tool_on_the_sample_bags():
    pages = {name for name, _ in _sample_bag_calls()}
    assert {'README.md', 'doc/bag-tool.md'} <= pages


@pytest.mark.parametrize('page, argv', _sample_bag_calls(),
                         ids=lambda value: value if isinstance(value, str) else value[1])
def test_bag_tool_commands_on_the_sample_bags_run(page, argv, tmp_path, monkeypatch, capsys):
    monkeypatch.chdir(tmp_path)
    (tmp_path / 'bags').symlink_to(ROOT / 'bags')
    assert bag_cli.main(argv) == 0, capsys.readouterr().err
    assert (tmp_path / argv[1]).is_dir()


def test_report_commands_parse():
    calls = sum(_all_tool_calls('ratmotion_report').values(), [])
    quoted = re.findall(r'`(ratmotion_report [^`]*)`', '\n'.join(DOCS.values()))
    calls += [shlex.split(text)[1:] for text in quoted if text != 'ratmotion_report DIR']
    assert len(calls) >= 2
    for argv in calls:
        _exact(report._parser()).parse_args(argv)


def test_bag_tool_synopsis_and_table_name_every_option_with_its_default():
    options = _options(_bag_parser())
    synopsis = {name: [argv for argv in argvs if any(word.startswith('[') for word in argv)]
                for name, argvs in _all_tool_calls('ratmotion_bag').items()}
    # One synopsis, on the tool's page.
    assert [name for name, found in synopsis.items() if found] == ['doc/bag-tool.md']
    (synopsis,) = synopsis['doc/bag-tool.md']
    assert {word.strip('[]') for word in synopsis if word.strip('[]').startswith('--')} == set(
        options)
    rows = _table(BAG_TOOL, '| argument | default | meaning |')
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
    rows = _table(NODE, '| parameter | default | range | meaning |')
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
    rows = _table(NODE, '| topic | type | direction |')
    source = (ROOT / 'ratmotion_ros' / 'node' / 'node.py').read_text()
    found = set(re.findall(r"'(/?[a-z_]+)'", source))
    assert len(rows) == 6
    for name, _, _ in rows:
        assert _code(name) in found, name


def test_diagnostic_values_are_the_nodes():
    paragraph = NODE[NODE.index('Its values:'):NODE.index('Index lists show')]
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

    def named(text):
        names = {os.path.basename(word) for words in _commands(text) for word in words}
        names = {name for name in names if name.startswith('ratmotion_')} - {'ratmotion_ros'}
        return names | set(re.findall(r'ros2 run ratmotion_ros (\w+)', text))

    assert {'ratmotion_bag', 'ratmotion_node', 'ratmotion_report'} <= named(README)
    for name, text in DOCS.items():
        assert named(text) <= installed, name


def test_table_1_is_the_measured_report():
    sentence = re.search(r'Table 1 is reproduced by .*?: ([-0-9.e, ]+) for', README, re.S).group(1)
    quoted = [float(value) for value in sentence.split(', ')]
    table = _table((ROOT / 'doc' / 'report.md').read_text(), '| h | distance (paper) | '
                   'distance (measured) | measured / paper | decay exponent (paper) | '
                   'decay exponent (measured) |')
    measured = [float(row[2]) for row in table]
    assert quoted == [float('%.2e' % value) for value in measured]


def test_layout_names_every_module():
    bullets = re.findall(r'^- `([\w/]+/)`: (.*?)(?=^- |\Z)', LAYOUT, re.S | re.M)
    folders = {folder: set(re.findall(r'`(\w+\.py)`', text)) for folder, text in bullets}
    # Every package of the source tree, subpackages included.
    packages = [init.parent for name in ('ratmotion_ros', 'msg_adapters')
                for init in ROOT.glob(f'{name}/**/__init__.py')]
    assert len(packages) > 6
    for folder in (f'{package.relative_to(ROOT).as_posix()}/' for package in packages):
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
