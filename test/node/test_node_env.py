# Copyright 2026 ratmotion_ros developers
#
# Licensed under the Apache License, Version 2.0 (the "License").

"""No ROS process of the tests starts unless its DDS traffic stays on loopback."""

import os
import subprocess

import pytest
import ros_env

LOOPBACK_ONLY = ros_env.PROFILE


def _profile(tmp_path, udp_addresses=('127.0.0.1',), builtin='false', kind='UDPv4'):
    whitelist = ''.join('<address>%s</address>' % a for a in udp_addresses)
    path = tmp_path / 'profile.xml'
    path.write_text(
        '<profiles xmlns="http://www.eprosima.com/XMLSchemas/fastRTPS_Profiles">'
        '<transport_descriptors><transport_descriptor><transport_id>u</transport_id>'
        '<type>%s</type><interfaceWhiteList>%s</interfaceWhiteList>'
        '</transport_descriptor></transport_descriptors>'
        '<participant profile_name="p" is_default_profile="true"><rtps>'
        '<userTransports><transport_id>u</transport_id></userTransports>'
        '<useBuiltinTransports>%s</useBuiltinTransports></rtps></participant></profiles>'
        % (kind, whitelist, builtin))
    return str(path)


def test_the_loopback_env_passes():
    env = ros_env.loopback_env({'ROS_LOCALHOST_ONLY': '1', 'ROS_STATIC_PEERS': '10.0.0.1',
                                'RMW_IMPLEMENTATION': 'rmw_cyclonedds_cpp'})
    ros_env.check_loopback_env(env)
    assert env['ROS_AUTOMATIC_DISCOVERY_RANGE'] == 'LOCALHOST'
    assert env['FASTRTPS_DEFAULT_PROFILES_FILE'] == LOOPBACK_ONLY
    assert 'ROS_LOCALHOST_ONLY' not in env and 'ROS_STATIC_PEERS' not in env


def test_the_shipped_profile_whitelists_loopback_and_shared_memory():
    text = open(LOOPBACK_ONLY).read()
    assert '<address>127.0.0.1</address>' in text
    assert '<type>SHM</type>' in text
    assert ros_env._profile_problem(LOOPBACK_ONLY) is None


def test_the_domain_id_is_allowed_and_follows_the_pid():
    ids = {ros_env.run_domain_id(pid) for pid in range(1000)}
    assert ids == set(ros_env.ALLOWED_DOMAIN_IDS)
    assert ros_env.run_domain_id() == ros_env.run_domain_id(os.getpid())


@pytest.mark.parametrize('change, problem', [
    ({'ROS_AUTOMATIC_DISCOVERY_RANGE': None}, 'ROS_AUTOMATIC_DISCOVERY_RANGE'),
    ({'ROS_AUTOMATIC_DISCOVERY_RANGE': 'SUBNET'}, 'ROS_AUTOMATIC_DISCOVERY_RANGE'),
    ({'ROS_DOMAIN_ID': None}, 'ROS_DOMAIN_ID'),
    ({'ROS_DOMAIN_ID': '150'}, 'ROS_DOMAIN_ID'),
    ({'ROS_DOMAIN_ID': 'seven'}, 'ROS_DOMAIN_ID'),
    ({'FASTRTPS_DEFAULT_PROFILES_FILE': None}, 'FASTRTPS_DEFAULT_PROFILES_FILE'),
    ({'FASTRTPS_DEFAULT_PROFILES_FILE': '/nonexistent/profile.xml'}, 'cannot read'),
    ({'ROS_LOCALHOST_ONLY': '1'}, 'ROS_LOCALHOST_ONLY'),
    ({'ROS_STATIC_PEERS': '192.168.1.2'}, 'ROS_STATIC_PEERS'),
    ({'ROS_DISCOVERY_SERVER': '127.0.0.1:11811'}, 'ROS_DISCOVERY_SERVER'),
    ({'RMW_IMPLEMENTATION': 'rmw_cyclonedds_cpp'}, 'RMW_IMPLEMENTATION'),
])
def test_a_node_does_not_start_without_the_loopback_env(monkeypatch, change, problem):
    env = ros_env.loopback_env()
    for name, value in change.items():
        if value is None:
            del env[name]
        else:
            env[name] = value

    def no_process(*args, **kwargs):
        raise AssertionError('a process was started')

    monkeypatch.setattr(subprocess, 'Popen', no_process)
    with pytest.raises(ros_env.LoopbackEnvError, match=problem):
        ros_env.RosProcess('ratmotion_ros', 'ratmotion_node', env)


@pytest.mark.parametrize('addresses, builtin, problem', [
    (('192.0.2.2',), 'false', 'whitelist only 127.0.0.1'),
    (('127.0.0.1', '0.0.0.0'), 'false', 'whitelist only 127.0.0.1'),
    ((), 'false', 'whitelist only 127.0.0.1'),
    (('127.0.0.1',), 'true', 'useBuiltinTransports'),
])
def test_a_profile_that_leaves_loopback_is_refused(tmp_path, addresses, builtin, problem):
    env = ros_env.loopback_env()
    env['FASTRTPS_DEFAULT_PROFILES_FILE'] = _profile(tmp_path, addresses, builtin)
    with pytest.raises(ros_env.LoopbackEnvError, match=problem):
        ros_env.check_loopback_env(env)


def test_a_profile_with_another_transport_is_refused(tmp_path):
    env = ros_env.loopback_env()
    env['FASTRTPS_DEFAULT_PROFILES_FILE'] = _profile(tmp_path, kind='TCPv4')
    with pytest.raises(ros_env.LoopbackEnvError, match='only use UDPv4 and SHM.*TCPv4'):
        ros_env.check_loopback_env(env)


def test_a_profile_with_loopback_only_is_accepted(tmp_path):
    env = ros_env.loopback_env()
    env['FASTRTPS_DEFAULT_PROFILES_FILE'] = _profile(tmp_path)
    ros_env.check_loopback_env(env)


def test_a_malformed_profile_is_refused(tmp_path):
    env = ros_env.loopback_env()
    path = tmp_path / 'broken.xml'
    path.write_text('<profiles>')
    env['FASTRTPS_DEFAULT_PROFILES_FILE'] = str(path)
    with pytest.raises(ros_env.LoopbackEnvError, match='cannot read'):
        ros_env.check_loopback_env(env)


def test_rclpy_is_not_initialised_without_the_loopback_env(monkeypatch):
    monkeypatch.delenv('ROS_AUTOMATIC_DISCOVERY_RANGE')
    with pytest.raises(ros_env.LoopbackEnvError):
        ros_env.init_rclpy()


def test_the_test_process_itself_has_the_loopback_env():
    ros_env.check_loopback_env(os.environ)
