# Copyright 2026 ratmotion_ros developers
#
# Licensed under the Apache License, Version 2.0 (the "License").

"""TF chains: edges per frame pair, the chain between two frames, and its composition."""

from msg_adapters import stream_decoders
from msg_adapters import stream_encoders
from msg_adapters.stream_data import TransformStream
import numpy as np
import pytest
from ratmotion_ros.core import interpolate_motion
from ratmotion_ros.core.maths.quaternion import inverse_rotated
from ratmotion_ros.core.maths.quaternion import quat_product
from ratmotion_ros.streams import tf_tree
from ratmotion_ros.streams.tf_tree import TfTreeError
from ratmotion_ros.streams.tf_tree import Transforms
from scipy.spatial.transform import Rotation

STAMP = 1_700_000_000 * 10 ** 9
NS = 10 ** 9
RNG = np.random.default_rng(20261215)
CAMERA = ((0.2, -0.05, 0.5), Rotation.from_euler('ZYX', [-90.0, 5.0, -95.0], degrees=True))


def _odom_base(seconds):
    """Give odom -> base_link: a circle of radius 2 m at 0.5 rad/s, heading along the circle."""
    angle = 0.5 * seconds
    positions = np.stack([2.0 * np.cos(angle), 2.0 * np.sin(angle), 0.1 + 0 * angle], axis=1)
    return positions, Rotation.from_euler('z', (angle + np.pi / 2.0)[:, None])


def _map_odom(seconds):
    """Give map -> odom: a slow drift in position and in 3D orientation."""
    positions = np.stack([1.0 + 0.1 * seconds, -0.05 * seconds, 0.02 * np.sin(seconds)], axis=1)
    return positions, Rotation.from_rotvec(np.outer(0.03 * seconds, [0.2, -0.3, 0.93]))


def _base_laser(seconds):
    """Give base_link -> laser: a lidar head spinning at 1 rev/s about its z, mounted tilted."""
    mount = Rotation.from_euler('x', 10.0, degrees=True)
    return (np.tile([0.1, 0.0, 0.3], (len(seconds), 1)),
            mount * Rotation.from_euler('z', 2.0 * np.pi * seconds[:, None]))


MOTIONS = {('map', 'odom'): (_map_odom, 10.0), ('odom', 'base_link'): (_odom_base, 50.0),
           ('base_link', 'laser'): (_base_laser, 20.0)}


def _matrices(positions, rotation):
    """4x4 homogeneous matrices ``(n, 4, 4)`` of poses."""
    matrices = np.tile(np.eye(4), (len(positions), 1, 1))
    matrices[:, :3, :3] = rotation.as_matrix()
    matrices[:, :3, 3] = positions
    return matrices


def _motion_matrices(pair, seconds):
    if pair == ('base_link', 'camera'):
        return _matrices(np.array([CAMERA[0]]), Rotation.concatenate([CAMERA[1]]))
    return _matrices(*MOTIONS[pair][0](seconds))


def _as_matrices(transforms):
    return _matrices(transforms.translations, Rotation.from_quat(transforms.quat_xyzw))


def _recorded(duration=4.0, pairs=tuple(MOTIONS)):
    """
    Return the /tf rows of the dynamic pairs at their rates, shuffled as a bag may hold them.

    Returns
    -------
    TransformStream
        The rows, in a random order.

    """
    stamps, parents, children, translations, quats = [], [], [], [], []
    for pair in pairs:
        motion, rate = MOTIONS[pair]
        seconds = np.arange(0.0, duration + 1e-9, 1.0 / rate)
        positions, rotation = motion(seconds)
        stamps.append(STAMP + np.round(seconds * NS).astype(np.int64))
        parents += [pair[0]] * len(seconds)
        children += [pair[1]] * len(seconds)
        translations.append(positions)
        quats.append(rotation.as_quat())
    order = RNG.permutation(len(parents))
    return TransformStream(np.concatenate(stamps)[order], [parents[i] for i in order],
                           [children[i] for i in order], np.concatenate(translations)[order],
                           np.concatenate(quats)[order])


def _static(rows=(('base_link', 'camera', CAMERA),)):
    return TransformStream(np.zeros(len(rows), np.int64), [parent for parent, _, _ in rows],
                           [child for _, child, _ in rows], [c[0] for _, _, c in rows],
                           [c[1].as_quat() for _, _, c in rows])


def _edges():
    return tf_tree.tf_edges(_recorded(), _static())


def _poses_at(chain, seconds):
    """Return the analytic transforms of the chain's dynamic edges at ``seconds``."""
    poses = []
    for edge in chain.dynamic_edges:
        positions, rotation = MOTIONS[edge.parent, edge.child][0](seconds)
        poses.append(Transforms(positions, rotation.as_quat()))
    return tuple(poses)


def _stream(rows):
    """Return a TransformStream of ``(stamp_ns, parent, child)`` rows, identity transforms."""
    return TransformStream([stamp for stamp, _, _ in rows], [parent for _, parent, _ in rows],
                           [child for _, _, child in rows], np.zeros((len(rows), 3)),
                           np.tile([0.0, 0.0, 0.0, 1.0], (len(rows), 1)))


def _pairs(chain):
    return [(step.edge.parent, step.edge.child, step.inverted) for step in chain.steps]


# Edges ---------------------------------------------------------------------------------------

def test_edges_hold_every_row_of_a_pair_sorted_by_stamp():
    recorded = _recorded()
    edges = tf_tree.tf_edges(recorded, _static())
    assert [(e.parent, e.child, e.static) for e in edges] == [
        ('base_link', 'laser', False), ('map', 'odom', False), ('odom', 'base_link', False),
        ('base_link', 'camera', True)]
    for edge in edges[:3]:
        motion, rate = MOTIONS[edge.parent, edge.child]
        seconds = np.arange(0.0, 4.0 + 1e-9, 1.0 / rate)
        np.testing.assert_array_equal(edge.stamps_ns,
                                      STAMP + np.round(seconds * NS).astype(np.int64))
        positions, rotation = motion(seconds)
        np.testing.assert_array_equal(edge.translations, positions)
        np.testing.assert_array_equal(edge.quat_xyzw, rotation.as_quat())
        # Every row's message: the rows of the pair in the shuffled stream.
        rows = recorded.message_indices[edge.message_indices]
        assert [recorded.child_frame_ids[i] for i in rows] == [edge.child] * len(seconds)
        assert not edge.stamps_ns.flags.writeable


def test_rows_of_one_stamp_keep_their_recorded_order():
    stream = TransformStream([5, 3, 5, 5], 'a', 'b', [[0, 0, 0], [1, 0, 0], [2, 0, 0], [3, 0, 0]],
                             np.tile([0.0, 0.0, 0.0, 1.0], (4, 1)), [7, 8, 9, 10])
    (edge,) = tf_tree.tf_edges(stream)
    np.testing.assert_array_equal(edge.stamps_ns, [3, 5, 5, 5])
    np.testing.assert_array_equal(edge.translations[:, 0], [1, 0, 2, 3])
    np.testing.assert_array_equal(edge.message_indices, [8, 7, 9, 10])


def test_edges_of_decoded_tf_messages():
    seconds = np.arange(0.0, 1.0, 0.1)
    positions, rotation = _odom_base(seconds)
    stamps = STAMP + np.round(seconds * NS).astype(np.int64)
    messages = stream_encoders.numpy_to_tf_message_batch(stamps, positions, rotation.as_quat(),
                                                         'odom', 'base_link')
    (edge,) = tf_tree.tf_edges(stream_decoders.tf_message_batch_to_numpy(messages))
    assert (edge.parent, edge.child, edge.static) == ('odom', 'base_link', False)
    np.testing.assert_array_equal(edge.stamps_ns, stamps)
    np.testing.assert_array_equal(edge.translations, positions)


def test_a_static_edge_is_the_last_transform_of_its_pair_normalised():
    static = TransformStream([9, 4, 2], 'base_link', ['camera', 'camera', 'laser'],
                             [[1, 0, 0], [2, 0, 0], [3, 0, 0]],
                             [[0, 0, 0, 2], [0, 0, 3, 4], [0, 0, 0, 1]])
    camera, laser = tf_tree.tf_edges(_stream([]), static)
    assert (camera.child, camera.static, laser.child) == ('camera', True, 'laser')
    np.testing.assert_array_equal(camera.stamps_ns, [4])
    np.testing.assert_array_equal(camera.translations, [[2, 0, 0]])
    np.testing.assert_allclose(camera.quat_xyzw, [[0, 0, 0.6, 0.8]], rtol=0, atol=1e-15)
    np.testing.assert_array_equal(camera.message_indices, [1])


def test_no_transforms_give_no_edges():
    assert tf_tree.tf_edges(_stream([]), _stream([])) == ()


@pytest.mark.parametrize('translation, rotation', [
    ((0.0, 0.0, 0.0), (0.0, 0.0, 0.0, 0.0)),
    ((np.nan, 0.0, 0.0), (0.0, 0.0, 0.0, 1.0)),
    ((0.0, 0.0, 0.0), (np.inf, 0.0, 0.0, 1.0)),
])
def test_a_static_transform_must_be_finite_with_a_rotation(translation, rotation):
    static = TransformStream([0, 0], 'base_link', ['laser', 'camera'],
                             [(0.0, 0.0, 0.0), translation], [(0.0, 0.0, 0.0, 1.0), rotation],
                             [4, 6])
    with pytest.raises(TfTreeError, match=r"^static transform 'base_link' -> 'camera' \(message "
                                          r'6\) must have finite values and a nonzero rotation, '
                                          r'got translation \['):
        tf_tree.tf_edges(_stream([]), static)


@pytest.mark.parametrize('static, stamps, message', [
    (True, [1, 2], 'a static edge holds one transform, got 2'),
    (False, [], 'a dynamic edge holds at least one transform, got 0'),
    (False, [2, 1], 'stamps_ns must be non-decreasing'),
    (False, [[1]], r'stamps_ns must have shape \(M\), got \(1, 1\)'),
])
def test_edge_rejects(static, stamps, message):
    count = np.size(stamps)
    with pytest.raises(TfTreeError, match=f"^edge 'a' -> 'b': {message}$"):
        tf_tree.TfEdge('a', 'b', static, stamps, np.zeros((count, 3)), np.zeros((count, 4)),
                       np.zeros(count, np.int64))


def test_edge_rejects_rows_of_another_length():
    with pytest.raises(TfTreeError, match=r"^edge 'a' -> 'b': quat_xyzw must have shape "
                                          r'\(2, 4\), got \(2, 3\)$'):
        tf_tree.TfEdge('a', 'b', False, [1, 2], np.zeros((2, 3)), np.zeros((2, 3)), [0, 1])


# Chains --------------------------------------------------------------------------------------

@pytest.mark.parametrize('parent, child, steps', [
    ('map', 'camera', [('map', 'odom', False), ('odom', 'base_link', False),
                       ('base_link', 'camera', False)]),
    ('odom', 'base_link', [('odom', 'base_link', False)]),
    ('camera', 'map', [('base_link', 'camera', True), ('odom', 'base_link', True),
                       ('map', 'odom', True)]),
    ('camera', 'laser', [('base_link', 'camera', True), ('base_link', 'laser', False)]),
    ('laser', 'odom', [('base_link', 'laser', True), ('odom', 'base_link', True)]),
])
def test_chain_walks_up_to_the_nearest_common_ancestor(parent, child, steps):
    chain = tf_tree.find_chain(_edges(), parent, child)
    assert (chain.parent, chain.child) == (parent, child)
    assert _pairs(chain) == steps
    assert [(e.parent, e.child) for e in chain.dynamic_edges] == [
        (a, b) for a, b, _ in steps if (a, b) != ('base_link', 'camera')]


@pytest.mark.parametrize('parent, child', [
    ('map', 'camera'), ('camera', 'map'), ('camera', 'laser'), ('laser', 'map'),
    ('odom', 'camera'),
])
def test_compose_equals_the_product_of_homogeneous_matrices(parent, child):
    """Analytic edge transforms at 37 stamps, composed, against 4x4 matrices and inverses."""
    chain = tf_tree.find_chain(_edges(), parent, child)
    seconds = np.sort(RNG.uniform(0.0, 4.0, 37))
    composed = tf_tree.compose(chain, _poses_at(chain, seconds))
    want = np.tile(np.eye(4), (len(seconds), 1, 1))
    for step in chain.steps:
        matrices = _motion_matrices((step.edge.parent, step.edge.child), seconds)
        want = want @ (np.linalg.inv(matrices) if step.inverted else matrices)
    np.testing.assert_allclose(_as_matrices(composed), want, rtol=0, atol=1e-12)
    np.testing.assert_allclose(np.linalg.norm(composed.quat_xyzw, axis=1), 1.0, rtol=0,
                               atol=1e-15)


def test_inverted_chain_is_the_inverse_transform():
    edges = _edges()
    seconds = np.linspace(0.0, 4.0, 21)
    forward, backward = (tf_tree.find_chain(edges, *frames) for frames in
                         (('map', 'camera'), ('camera', 'map')))
    product = _as_matrices(tf_tree.compose(forward, _poses_at(forward, seconds))) @ \
        _as_matrices(tf_tree.compose(backward, _poses_at(backward, seconds)))
    np.testing.assert_allclose(product, np.tile(np.eye(4), (21, 1, 1)), rtol=0, atol=1e-12)


def test_edges_at_different_rates_interpolated_then_composed():
    """Interpolate map -> odom (10 Hz) and odom -> base_link (50 Hz), compose at 30 Hz."""
    edges = _edges()
    chain = tf_tree.find_chain(edges, 'map', 'camera')
    # Camera stamps at 30 Hz with jitter, some outside the edges' common span.
    stamps = STAMP + np.round(np.arange(-0.5, 4.5, 1 / 30) * NS).astype(np.int64) + \
        RNG.integers(-2_000_000, 2_000_000, 150)
    stamps = stamps[(stamps >= STAMP) & (stamps <= STAMP + 4 * NS)]
    assert stamps[0] >= STAMP and stamps[-1] <= STAMP + 4 * NS
    poses = []
    for edge in chain.dynamic_edges:
        times = (edge.stamps_ns - STAMP) / NS
        motion = interpolate_motion(edge.translations, edge.quat_xyzw, times=times)
        poses.append(Transforms(*motion.evaluate((stamps - STAMP) / NS)))
    composed = tf_tree.compose(chain, poses)
    seconds = (stamps - STAMP) / NS
    want = _motion_matrices(('map', 'odom'), seconds) @ \
        _motion_matrices(('odom', 'base_link'), seconds) @ \
        _motion_matrices(('base_link', 'camera'), seconds)
    np.testing.assert_allclose(_as_matrices(composed), want, rtol=0, atol=1e-6)


def _fitted(chain):
    """Interpolate every dynamic edge of the chain (knots in seconds after STAMP)."""
    return [interpolate_motion(edge.translations, edge.quat_xyzw,
                               times=(edge.stamps_ns - STAMP) / NS)
            for edge in chain.dynamic_edges]


def _angular_velocity(quat_xyzw, h):
    """World angular velocity at the middle rows from quaternions at ``t - h, t, t + h``."""
    dq = (quat_xyzw[2] - quat_xyzw[0]) / (2.0 * h)
    conjugate = quat_xyzw[1] * np.array([-1.0, -1.0, -1.0, 1.0])
    return 2.0 * quat_product(dq, conjugate)[:, :3]


@pytest.mark.parametrize('parent, child', [
    ('map', 'camera'), ('camera', 'map'), ('laser', 'map'), ('camera', 'laser'),
    ('odom', 'base_link'), ('base_link', 'odom'),
])
def test_composed_kinematics_are_the_derivatives_of_the_composed_poses(parent, child):
    """Velocities and accelerations against central differences of the composed poses."""
    chain = tf_tree.find_chain(_edges(), parent, child)
    motions = _fitted(chain)
    seconds = np.sort(RNG.uniform(0.5, 3.5, 23))
    h = 2e-4

    def composed(at):
        return tf_tree.compose_kinematics(
            chain, [Transforms(*motion.evaluate(at)) for motion in motions],
            [motion.kinematics(at) for motion in motions])

    poses, rates = composed(seconds)
    np.testing.assert_allclose(poses.translations, tf_tree.compose(
        chain, [Transforms(*motion.evaluate(seconds)) for motion in motions]).translations,
        rtol=0, atol=1e-15)
    shifted = [composed(seconds + k * h)[0] for k in (-2, -1, 0, 1, 2)]
    positions = np.array([pose.translations for pose in shifted])
    quats = np.array([pose.quat_xyzw for pose in shifted])
    velocity = (positions[3] - positions[1]) / (2.0 * h)
    acceleration = (positions[3] - 2.0 * positions[2] + positions[1]) / h ** 2
    omega = _angular_velocity(quats[1:4], h)
    alpha = (_angular_velocity(quats[2:5], h) - _angular_velocity(quats[0:3], h)) / (2.0 * h)
    for got, want in ((rates.velocity, velocity), (rates.angular_velocity, omega),
                      (rates.acceleration, acceleration),
                      (rates.angular_acceleration, alpha)):
        np.testing.assert_allclose(got, want, rtol=0, atol=2e-5)
    assert max(np.abs(rates.velocity).max(), np.abs(rates.angular_velocity).max()) > 0.1


def test_compose_kinematics_needs_one_kinematics_per_dynamic_edge():
    chain = tf_tree.find_chain(_edges(), 'map', 'camera')
    poses = _poses_at(chain, np.linspace(0.0, 1.0, 3))
    with pytest.raises(TfTreeError, match=r'^compose_kinematics needs one kinematics \(velocity, '
                       r'angular_velocity, acceleration, angular_acceleration\) per dynamic '
                       r"edge of the chain, 2, got 1: \['Transforms'\]$"):
        tf_tree.compose_kinematics(chain, poses, poses[:1])


def test_static_edges_ahead_of_a_chain_are_not_checked():
    """A frame with two parents above PARENT is off the chain PARENT -> CHILD."""
    dynamic = _stream([(1, 'odom', 'base_link'), (1, 'map', 'odom'), (1, 'earth', 'odom')])
    chain = tf_tree.find_chain(tf_tree.tf_edges(dynamic), 'odom', 'base_link')
    assert _pairs(chain) == [('odom', 'base_link', False)]


# Chain errors --------------------------------------------------------------------------------

def _chain_error(dynamic, static, parent, child, message):
    edges = tf_tree.tf_edges(_stream(dynamic), _stream(static))
    with pytest.raises(TfTreeError, match=message):
        tf_tree.find_chain(edges, parent, child)


def test_chain_rejects_one_frame_for_both_ends():
    _chain_error([(1, 'a', 'b')], [], 'b', 'b', "^parent and child are the same frame 'b': "
                                                'no motion$')


@pytest.mark.parametrize('parent, child', [('map', 'kamera'), ('kamera', 'map')])
def test_chain_rejects_an_unknown_frame(parent, child):
    _chain_error([(1, 'map', 'odom')], [(0, 'odom', 'camera')], parent, child,
                 "^frame 'kamera' is in no transform; the frames are: 'camera', 'map', 'odom'$")


def test_chain_without_transforms_names_no_frames():
    _chain_error([], [], 'map', 'odom', "^frame 'map' is in no transform; the frames are: none$")


def test_chain_rejects_a_frame_with_two_parents():
    _chain_error([(1, 'map', 'odom'), (1, 'odom', 'base_link')], [(0, 'world', 'odom')],
                 'map', 'base_link',
                 r"^frame 'odom' has 2 parents, 'map' \(dynamic\), 'world' \(static\) \(on the "
                 r"way up from 'base_link'\): a TF tree gives every frame one parent$")


def test_chain_rejects_a_pair_both_static_and_dynamic():
    _chain_error([(1, 'map', 'odom'), (1, 'odom', 'base_link')], [(0, 'odom', 'base_link')],
                 'map', 'base_link',
                 "^the pair 'odom' -> 'base_link' is both static and dynamic: it must be in /tf "
                 'or in /tf_static, not both$')


@pytest.mark.parametrize('dynamic, message', [
    ([(1, 'b', 'c'), (1, 'c', 'b')], "'b' -> 'c' -> 'b'"),
    ([(1, 'b', 'b')], "'b' -> 'b'"),
])
def test_chain_rejects_a_cycle(dynamic, message):
    _chain_error(dynamic + [(1, 'x', 'y')], [], 'x', 'b',
                 f'^the edges {message} form a cycle: a TF tree has none$')


def test_chain_rejects_frames_in_separate_trees():
    _chain_error([(1, 'map', 'odom'), (1, 'odom', 'base_link'), (1, 'world', 'gps')],
                 [(0, 'base_link', 'camera')], 'gps', 'camera',
                 "^no chain joins 'gps' and 'camera': they are in separate trees, 'world' -> "
                 "'gps' and 'map' -> 'odom' -> 'base_link' -> 'camera'$")


@pytest.mark.parametrize('parent, child, path', [
    ('base_link', 'camera', "'base_link' -> 'camera'"),
    ('camera', 'laser', "'camera' -> 'base_link' -> 'laser'"),
])
def test_chain_rejects_static_edges_only(parent, child, path):
    _chain_error([(1, 'odom', 'base_link')],
                 [(0, 'base_link', 'camera'), (0, 'base_link', 'laser')], parent, child,
                 f'^the chain {path} holds static transforms only: a constant transform, no '
                 f'motion$')


# compose errors ------------------------------------------------------------------------------

def test_compose_needs_one_transforms_per_dynamic_edge():
    chain = tf_tree.find_chain(_edges(), 'map', 'camera')
    poses = _poses_at(chain, np.linspace(0.0, 1.0, 5))
    with pytest.raises(TfTreeError, match=r'^compose needs one Transforms per dynamic edge of '
                                          r"the chain, 2, got 1: \['Transforms'\]$"):
        tf_tree.compose(chain, poses[:1])
    with pytest.raises(TfTreeError, match=r"2, got 2: \['Transforms', 'tuple'\]$"):
        tf_tree.compose(chain, (poses[0], (poses[1].translations, poses[1].quat_xyzw)))


def test_compose_needs_transforms_of_one_length():
    chain = tf_tree.find_chain(_edges(), 'map', 'camera')
    poses = _poses_at(chain, np.linspace(0.0, 1.0, 5))
    shorter = Transforms(poses[1].translations[:4], poses[1].quat_xyzw[:4])
    with pytest.raises(TfTreeError, match=r'^the Transforms of the dynamic edges must have one '
                                          r'length, got \[5, 4\]$'):
        tf_tree.compose(chain, (poses[0], shorter))


def test_compose_of_no_stamps_is_empty():
    chain = tf_tree.find_chain(_edges(), 'camera', 'map')
    composed = tf_tree.compose(chain, _poses_at(chain, np.zeros(0)))
    assert composed.translations.shape == (0, 3) and composed.quat_xyzw.shape == (0, 4)


@pytest.mark.parametrize('translations, quat_xyzw, message', [
    (np.zeros((2, 2)), np.zeros((2, 4)), r'translations must have shape \(M, 3\), got \(2, 2\)'),
    (np.zeros((2, 3)), np.zeros((3, 4)), r'quat_xyzw must have shape \(2, 4\), got \(3, 4\)'),
])
def test_transforms_reject(translations, quat_xyzw, message):
    with pytest.raises(TfTreeError, match=f'^Transforms: {message}$'):
        Transforms(translations, quat_xyzw)


def test_quaternion_product_matches_scipy():
    a, b = Rotation.random(50, random_state=1), Rotation.random(50, random_state=2)
    product = quat_product(a.as_quat(), b.as_quat())
    np.testing.assert_allclose(Rotation.from_quat(product).as_matrix(), (a * b).as_matrix(),
                               rtol=0, atol=1e-14)
    one = quat_product(a.as_quat()[0], b.as_quat()[0])
    np.testing.assert_array_equal(one, product[0])


def test_inverse_rotated_is_the_transposed_rotation():
    rotations = Rotation.random(50, random_state=7)
    vectors = RNG.normal(size=(50, 3))
    np.testing.assert_allclose(inverse_rotated(rotations.as_quat(), vectors),
                               rotations.inv().apply(vectors), rtol=0, atol=1e-14)
