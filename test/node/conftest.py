# Copyright 2026 ratmotion_ros developers
#
# Licensed under the Apache License, Version 2.0 (the "License").

"""
The node tests' fixtures: one ratmotion node process per module, and the module's probe.

A module sets the node's parameters in ``NODE_PARAMETERS`` (name to value), on top of the
installed parameter file, as ``ros2 run ... --ros-args -p name:=value`` sets them.
"""

from node_client import Probe
from node_client import TIMEOUT
import pytest
import ros_env


@pytest.fixture(scope='module')
def node_process(request, node_env, colcon_install, tmp_path_factory):
    """Start the node from the colcon install for the module; check it stops cleanly."""
    parameters = getattr(request.module, 'NODE_PARAMETERS', {})
    arguments = ['--params-file', ros_env.installed_params_file(colcon_install)]
    for name, value in parameters.items():
        arguments += ['-p', f'{name}:={value}']
    process = ros_env.start_ratmotion_node(
        node_env, tmp_path_factory.mktemp(request.module.__name__.rsplit('.', 1)[-1]),
        arguments)
    yield process
    assert process.stop() == 0, process.log_text()


@pytest.fixture(scope='module')
def probe(node_process):
    """Return the module's probe node, its endpoints matched and a first answer received."""
    context = ros_env.init_rclpy()
    probe = Probe(context, node_process)
    assert probe.parameters.wait_for_services(timeout_sec=TIMEOUT)
    probe.handshake()
    yield probe
    probe.close()
    context.try_shutdown()
