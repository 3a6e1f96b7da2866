# Copyright 2026 ratmotion_ros developers
#
# Licensed under the Apache License, Version 2.0 (the "License").

"""
The installed launch files start the installed node with the installed parameter file.

``launch`` is not on PyPI, so the files are parsed here (ast for the Python one, an XML parser
for the other) rather than run; the node is then started as they start it, under a namespace.
"""

import ast
import os
import xml.etree.ElementTree as ElementTree

from rclpy.parameter_client import AsyncParameterClient
import ros_env

ARGUMENTS = {'namespace': '', 'params_file': None, 'scheme': 'g2'}


def _share(install):
    return os.path.join(install, 'ratmotion_ros', 'share', 'ratmotion_ros')


def _calls(tree, name):
    """Return every call of ``name(...)`` in ``tree``, as ``ast.Call`` nodes."""
    return [node for node in ast.walk(tree) if isinstance(node, ast.Call)
            and isinstance(node.func, ast.Name) and node.func.id == name]


def _keywords(call):
    return {keyword.arg: keyword.value for keyword in call.keywords}


def _configuration(node):
    """Return the argument name of a ``LaunchConfiguration('name')`` node."""
    assert isinstance(node, ast.Call) and node.func.id == 'LaunchConfiguration', ast.dump(node)
    return ast.literal_eval(node.args[0])


def _python_path(node, install):
    """Resolve ``PathJoinSubstitution([FindPackageShare('ratmotion_ros'), ...])``."""
    assert node.func.id == 'PathJoinSubstitution', ast.dump(node)
    package, *parts = node.args[0].elts
    assert package.func.id == 'FindPackageShare'
    assert ast.literal_eval(package.args[0]) == 'ratmotion_ros'
    return os.path.join(_share(install), *map(ast.literal_eval, parts))


def test_python_launch_file_runs_the_installed_node_and_parameter_file(colcon_install):
    path = os.path.join(_share(colcon_install), 'launch', 'ratmotion.launch.py')
    with open(path) as source:
        tree = ast.parse(source.read())
    declared = {ast.literal_eval(call.args[0]): _keywords(call)['default_value']
                for call in _calls(tree, 'DeclareLaunchArgument')}
    assert sorted(declared) == sorted(ARGUMENTS)
    for name, default in ARGUMENTS.items():
        if default is not None:
            assert ast.literal_eval(declared[name]) == default
    assert (_python_path(declared['params_file'], colcon_install)
            == ros_env.installed_params_file(colcon_install))
    (node,) = _calls(tree, 'Node')
    node = _keywords(node)
    env = ros_env.installed_env(colcon_install)
    assert ros_env.ros2_run_path(ast.literal_eval(node['package']),
                                 ast.literal_eval(node['executable']), env)
    assert ast.literal_eval(node['name']) == 'ratmotion'
    assert _configuration(node['namespace']) == 'namespace'
    params_file, overrides = node['parameters'].elts
    assert _configuration(params_file) == 'params_file'
    assert [ast.literal_eval(key) for key in overrides.keys] == ['scheme']
    assert _configuration(overrides.values[0]) == 'scheme'


def test_xml_launch_file_runs_the_installed_node_and_parameter_file(colcon_install):
    root = ElementTree.parse(os.path.join(_share(colcon_install), 'launch',
                                          'ratmotion.launch.xml')).getroot()
    declared = {arg.get('name'): arg.get('default') for arg in root.iter('arg')}
    assert sorted(declared) == sorted(ARGUMENTS)
    for name, default in ARGUMENTS.items():
        if default is not None:
            assert declared[name] == default
    prefix = '$(find-pkg-share ratmotion_ros)/'
    assert declared['params_file'].startswith(prefix)
    assert (os.path.join(_share(colcon_install), declared['params_file'][len(prefix):])
            == ros_env.installed_params_file(colcon_install))
    (node,) = root.iter('node')
    env = ros_env.installed_env(colcon_install)
    assert ros_env.ros2_run_path(node.get('pkg'), node.get('exec'), env)
    assert node.get('name') == 'ratmotion'
    assert node.get('namespace') == '$(var namespace)'
    params_file, scheme = node.iter('param')
    assert params_file.attrib == {'from': '$(var params_file)'}
    assert scheme.attrib == {'name': 'scheme', 'value': '$(var scheme)'}


def test_shipped_parameter_file_applies_under_any_namespace(colcon_install):
    with open(ros_env.installed_params_file(colcon_install)) as params:
        keys = [line for line in params if line.strip() and not line.startswith(('#', ' '))]
    assert keys == ['/**:\n']


def test_node_started_as_the_launch_files_start_it_applies_the_file(colcon_install,
                                                                    node_env, tmp_path):
    # The shipped file with other values, so that the node's defaults cannot pass for them.
    with open(ros_env.installed_params_file(colcon_install)) as params:
        text = params.read()
    for old, new in (('samples_per_segment: 20', 'samples_per_segment: 7'),
                     ('qos_depth: 1', 'qos_depth: 3')):
        assert old in text
        text = text.replace(old, new)
    params_file = tmp_path / 'params.yaml'
    params_file.write_text(text)
    # What the launch files make of namespace:=/robot params_file:=... scheme:=c2.
    process = ros_env.start_ratmotion_node(node_env, tmp_path, [
        '-r', '__node:=ratmotion', '-r', '__ns:=/robot', '--params-file', str(params_file),
        '-p', 'scheme:=c2'])
    context = ros_env.init_rclpy()
    try:
        node, executor = ros_env.probe_node(context, 'launch_probe')
        client = AsyncParameterClient(node, '/robot/ratmotion')
        assert client.wait_for_services(timeout_sec=60.0), process.log_text()
        future = client.get_parameters(['scheme', 'samples_per_segment', 'qos_depth'])
        assert ros_env.spin_until(executor, future.done, 30.0, process), process.log_text()
        values = [value.string_value or value.integer_value
                  for value in future.result().values]
        executor.shutdown()
        node.destroy_node()
    finally:
        context.try_shutdown()
        code = process.stop()
    assert values == ['c2', 7, 3]
    assert code == 0, process.log_text()
