"""
TF trees from ``/tf`` and ``/tf_static``: the chain of edges joining two frames, composed.

As tf2 defines it, the frames form a tree: every child frame has one parent, and the
transform of an edge ``parent -> child`` is the pose of the child in the parent frame (it maps
child coordinates into parent coordinates). The chain from PARENT to CHILD walks up from both
frames to their nearest common ancestor; the steps up from PARENT are edges inverted.

A dynamic edge (``/tf``) holds every recorded transform of its pair, for the caller to
interpolate; a static edge (``/tf_static``) holds one, the last recorded, as tf2's static
buffer keeps it. :func:`compose` multiplies the chain's transforms at n output stamps,
vectorised over the stamps. Quaternions are ``quat_xyzw``; no ROS module is needed.
"""

from dataclasses import dataclass

from msg_adapters.pose_data import set_checked
import numpy as np

from .errors import TfTreeError
from ..core.maths.quaternion import components
from ..core.maths.quaternion import product_components
from ..core.maths.quaternion import rotate_components


def _read_only(value, dtype, shape, name, owner):
    """Return a read-only copy of ``value`` of ``shape`` (``None``: any length)."""
    array = np.array(value, dtype=dtype)
    if array.ndim != len(shape) or any(
            want is not None and want != got for want, got in zip(shape, array.shape)):
        wanted = ', '.join('M' if want is None else str(want) for want in shape)
        raise TfTreeError(f'{owner}: {name} must have shape ({wanted}), got {array.shape}')
    array.setflags(write=False)
    return array


@dataclass(frozen=True, eq=False)
class TfEdge:
    """
    The transforms of one ``parent -> child`` pair.

    Attributes
    ----------
    parent, child : str
        The frames: each transform is the pose of ``child`` in ``parent``.
    static : bool
        From ``/tf_static``: one transform, valid at every stamp.
    stamps_ns : ndarray of int64, shape (M,)
        Header stamps, non-decreasing; M is 1 for a static edge.
    translations : ndarray, shape (M, 3)
        Translations (x, y, z).
    quat_xyzw : ndarray, shape (M, 4)
        Rotations (x, y, z, w): as recorded for a dynamic edge, normalised for a static one.
    message_indices : ndarray of int64, shape (M,)
        The message of every row in its stream (``TransformStream.message_indices``).

    """

    parent: str
    child: str
    static: bool
    stamps_ns: np.ndarray
    translations: np.ndarray
    quat_xyzw: np.ndarray
    message_indices: np.ndarray

    def __post_init__(self):
        """Check the shapes (one row if static) and copy the arrays read-only."""
        owner = f'edge {self.parent!r} -> {self.child!r}'
        stamps = _read_only(self.stamps_ns, np.int64, (None,), 'stamps_ns', owner)
        count = len(stamps)
        if (count != 1) if self.static else (count == 0):
            wanted = 'one transform' if self.static else 'at least one transform'
            raise TfTreeError(f'{owner}: a {self.kind} edge holds {wanted}, got {count}')
        if np.any(np.diff(stamps) < 0):
            raise TfTreeError(f'{owner}: stamps_ns must be non-decreasing')
        set_checked(self, 'stamps_ns', stamps)
        for name, dtype, width in (('translations', np.float64, 3), ('quat_xyzw', np.float64, 4),
                                   ('message_indices', np.int64, None)):
            shape = (count,) if width is None else (count, width)
            set_checked(self, name, _read_only(getattr(self, name), dtype, shape, name, owner))

    @property
    def kind(self):
        """Return ``'static'`` or ``'dynamic'``, for messages."""
        return 'static' if self.static else 'dynamic'


@dataclass(frozen=True)
class TfStep:
    """
    One edge of a chain, inverted when the chain walks it from child to parent.

    Attributes
    ----------
    edge : TfEdge
    inverted : bool

    """

    edge: TfEdge
    inverted: bool


@dataclass(frozen=True)
class TfChain:
    """
    The edges whose composition is the pose of ``child`` in ``parent``.

    Attributes
    ----------
    parent, child : str
        The frames joined.
    steps : tuple of TfStep
        From ``parent`` to ``child``: the transform is the product of the steps in order.

    """

    parent: str
    child: str
    steps: tuple

    @property
    def dynamic_edges(self):
        """Return the dynamic edges of the steps, in chain order (tuple of TfEdge)."""
        return tuple(step.edge for step in self.steps if not step.edge.static)


@dataclass(frozen=True, eq=False)
class Transforms:
    """
    n rigid transforms: the poses of one frame in another at n stamps.

    Attributes
    ----------
    translations : ndarray, shape (n, 3)
    quat_xyzw : ndarray, shape (n, 4)
        Unit quaternions.

    """

    translations: np.ndarray
    quat_xyzw: np.ndarray

    def __post_init__(self):
        """Check matching shapes and copy the arrays read-only."""
        translations = _read_only(self.translations, np.float64, (None, 3), 'translations',
                                  'Transforms')
        count = len(translations)
        set_checked(self, 'translations', translations)
        set_checked(self, 'quat_xyzw', _read_only(self.quat_xyzw, np.float64, (count, 4),
                                                  'quat_xyzw', 'Transforms'))


def _pairs(stream):
    """
    Group a stream's rows by (parent, child).

    Returns
    -------
    parents, children : list of str
        The frames of every pair, in sorted order of the pairs.
    group : ndarray of intp, shape (M,)
        The pair of every row.

    """
    # References to the frame ids, not fixed-width copies: a width of the longest id would
    # make every row cost as much as it.
    parents = np.array(stream.frame_ids, dtype=object)
    children = np.array(stream.child_frame_ids, dtype=object)
    names, codes = np.unique(np.concatenate([parents, children]), return_inverse=True)
    count = len(parents)
    keys, group = np.unique(codes[:count] * len(names) + codes[count:], return_inverse=True)
    return (names[keys // len(names)].tolist(), names[keys % len(names)].tolist(),
            group.reshape(-1))


def _bounds(sorted_group, pairs):
    """Start of every pair's rows in rows sorted by pair, and the end: ``(pairs + 1,)``."""
    return np.searchsorted(sorted_group, np.arange(pairs + 1))


def _dynamic_edges(stream):
    parents, children, group = _pairs(stream)
    # lexsort is stable: rows of one pair and one stamp keep their recorded order.
    order = np.lexsort((stream.stamps_ns, group))
    bounds = _bounds(group[order], len(parents))
    edges = []
    for index, (parent, child) in enumerate(zip(parents, children)):
        rows = order[bounds[index]:bounds[index + 1]]
        edges.append(TfEdge(parent, child, False, stream.stamps_ns[rows],
                            stream.translations[rows], stream.quat_xyzw[rows],
                            stream.message_indices[rows]))
    return edges


def dynamic_edge(stream, row):
    """
    Return the dynamic edge of one transform of a stream: its pair, at one stamp.

    Enough to find a chain before all of its transforms are known (a live stream).

    Parameters
    ----------
    stream : TransformStream
        Decoded transforms.
    row : int
        The transform.

    Returns
    -------
    TfEdge

    """
    rows = slice(row, row + 1)
    return TfEdge(stream.frame_ids[row], stream.child_frame_ids[row], False,
                  stream.stamps_ns[rows], stream.translations[rows], stream.quat_xyzw[rows],
                  stream.message_indices[rows])


def static_edges(stream):
    """
    Return the static edges of ``/tf_static`` transforms: of every pair the last, normalised.

    Parameters
    ----------
    stream : TransformStream
        At least one transform.

    Returns
    -------
    list of TfEdge
        Sorted by (parent, child).

    Raises
    ------
    TfTreeError
        A kept transform with a non-finite value or a zero rotation.

    """
    parents, children, group = _pairs(stream)
    order = np.argsort(group, kind='stable')
    # The last row of every pair: the transform recorded last.
    rows = order[_bounds(group[order], len(parents))[1:] - 1]
    values = np.concatenate([stream.translations[rows], stream.quat_xyzw[rows]], axis=1)
    norms = np.linalg.norm(values[:, 3:], axis=1)
    bad = ~(np.isfinite(values).all(axis=1) & (norms > 0.0))
    if bad.any():
        index = int(np.flatnonzero(bad)[0])
        raise TfTreeError(
            f'static transform {parents[index]!r} -> {children[index]!r} (message '
            f'{stream.message_indices[rows[index]]}) must have finite values and a nonzero '
            f'rotation, got translation {values[index, :3].tolist()} and rotation '
            f'{values[index, 3:].tolist()}')
    quat_xyzw = values[:, 3:] / norms[:, None]
    return [TfEdge(parent, child, True, stream.stamps_ns[rows[i:i + 1]], values[i:i + 1, :3],
                   quat_xyzw[i:i + 1], stream.message_indices[rows[i:i + 1]])
            for i, (parent, child) in enumerate(zip(parents, children))]


def tf_edges(dynamic, static=None):
    """
    Group the transforms of ``/tf`` and ``/tf_static`` into one edge per frame pair.

    Parameters
    ----------
    dynamic : TransformStream
        The ``/tf`` transforms; every row of a pair is kept, sorted by stamp (stably: rows of
        equal stamps keep their order, for the caller's duplicate and conflict rules).
    static : TransformStream, optional
        The ``/tf_static`` transforms; of every pair the last row is kept, normalised.

    Returns
    -------
    tuple of TfEdge
        The dynamic edges, then the static ones, each sorted by (parent, child).

    Raises
    ------
    TfTreeError
        A kept static transform with a non-finite value or a zero rotation.

    """
    edges = _dynamic_edges(dynamic)
    if static is not None:
        edges += static_edges(static)
    return tuple(edges)


def _frames(path):
    return ' -> '.join(repr(frame) for frame in path)


def _walk_up(frame, parents_of, stop):
    """
    Walk up from ``frame`` to the first frame in ``stop``, or to the root.

    Returns
    -------
    path : list of str
        The frames from ``frame`` upwards, the last one in ``stop`` or the root.
    edges : list of TfEdge
        The edges walked: ``edges[i]`` is ``path[i + 1] -> path[i]``.

    Raises
    ------
    TfTreeError
        A frame on the way with two parents, or with one pair both static and dynamic, or a
        cycle.

    """
    path, edges = [frame], []
    while frame not in stop and frame in parents_of:
        incoming = parents_of[frame]
        if len(incoming) > 1:
            if len({edge.parent for edge in incoming}) == 1:
                raise TfTreeError(
                    f'the pair {incoming[0].parent!r} -> {frame!r} is both static and dynamic: '
                    f'it must be in /tf or in /tf_static, not both')
            listed = ', '.join(f'{edge.parent!r} ({edge.kind})' for edge in incoming)
            raise TfTreeError(f'frame {frame!r} has {len(incoming)} parents, {listed} (on the '
                              f'way up from {path[0]!r}): a TF tree gives every frame one '
                              f'parent')
        edge = incoming[0]
        frame = edge.parent
        if frame in path:
            cycle = path[path.index(frame):] + [frame]
            raise TfTreeError(f'the edges {_frames(cycle[::-1])} form a cycle: a TF tree has '
                              f'none')
        path.append(frame)
        edges.append(edge)
    return path, edges


def find_chain(edges, parent, child):
    """
    Find the chain of edges from ``parent`` to ``child``.

    The walk up from ``child`` stops at ``parent``; otherwise it goes to the root and the walk
    up from ``parent`` stops at the first frame on it, the nearest common ancestor. Only the
    frames walked are checked.

    Parameters
    ----------
    edges : sequence of TfEdge
        As :func:`tf_edges` returns them.
    parent, child : str
        The frames: the chain gives the pose of ``child`` in ``parent``.

    Returns
    -------
    TfChain
        Holding at least one dynamic edge.

    Raises
    ------
    TfTreeError
        ``parent`` equal to ``child``, a frame in no edge, a frame on the way with two
        parents, a pair both static and dynamic, a cycle, frames in two separate trees, or a
        chain of static edges only (a constant transform, no motion).

    """
    if parent == child:
        raise TfTreeError(f'parent and child are the same frame {parent!r}: no motion')
    parents_of = {}
    for edge in edges:
        parents_of.setdefault(edge.child, []).append(edge)
    frames = set(parents_of) | {edge.parent for edge in edges}
    for frame in (parent, child):
        if frame not in frames:
            known = ', '.join(map(repr, sorted(frames))) or 'none'
            raise TfTreeError(f'frame {frame!r} is in no transform; the frames are: {known}')
    down_path, down_edges = _walk_up(child, parents_of, {parent})
    up_path, up_edges = [parent], []
    if down_path[-1] != parent:
        up_path, up_edges = _walk_up(parent, parents_of, set(down_path))
        if up_path[-1] not in down_path:
            raise TfTreeError(
                f'no chain joins {parent!r} and {child!r}: they are in separate trees, '
                f'{_frames(up_path[::-1])} and {_frames(down_path[::-1])}')
        ancestor = down_path.index(up_path[-1])
        down_path, down_edges = down_path[:ancestor + 1], down_edges[:ancestor]
    steps = tuple([TfStep(edge, True) for edge in up_edges]
                  + [TfStep(edge, False) for edge in reversed(down_edges)])
    chain = TfChain(parent, child, steps)
    if not chain.dynamic_edges:
        raise TfTreeError(f'the chain {_frames(up_path + down_path[-2::-1])} holds static '
                          f'transforms only: a constant transform, no motion')
    return chain


@dataclass(frozen=True, eq=False)
class ChainKinematics:
    """
    Velocities and accelerations of a composed chain: of ``child`` in ``parent``, n stamps.

    Expressed in the parent frame, as the core's ``Kinematics`` of each edge is in its own.

    Attributes
    ----------
    velocity, acceleration : ndarray, shape (n, 3)
        Of the child frame's origin.
    angular_velocity, angular_acceleration : ndarray, shape (n, 3)
        Of the child frame.

    """

    velocity: np.ndarray
    angular_velocity: np.ndarray
    acceleration: np.ndarray
    angular_acceleration: np.ndarray


_KINEMATICS = ('velocity', 'angular_velocity', 'acceleration', 'angular_acceleration')


def _cross(a, b):
    """Cross products of vectors given as components ``(x, y, z)``, broadcast."""
    ax, ay, az = a
    bx, by, bz = b
    return (ay * bz - az * by, az * bx - ax * bz, ax * by - ay * bx)


def _add(*vectors):
    return tuple(sum(values) for values in zip(*vectors))


def _scale(factor, vector):
    return tuple(factor * value for value in vector)


def _inverse_rates(quat, translation, rates):
    """
    Return the rates of the inverse ``(R^T, -R^T t)`` of ``(R, t)``, in the child frame.

    ``omega' = -R^T omega``, ``v' = R^T (omega x t - v)``, ``alpha' = -R^T alpha`` and
    ``a' = R^T (alpha x t - omega x (omega x t) + 2 omega x v - a)``: the derivatives of
    ``R^T`` and ``-R^T t`` with ``dR/dt = [omega] R``.
    """
    v, omega, a, alpha = rates
    x, y, z, w = quat
    conjugate = (-x, -y, -z, w)
    omega_t = _cross(omega, translation)
    return (rotate_components(conjugate, _add(omega_t, _scale(-1.0, v))),
            _scale(-1.0, rotate_components(conjugate, omega)),
            rotate_components(conjugate, _add(_cross(alpha, translation),
                                              _scale(-1.0, _cross(omega, omega_t)),
                                              _scale(2.0, _cross(omega, v)), _scale(-1.0, a))),
            _scale(-1.0, rotate_components(conjugate, alpha)))


def _product_rates(quat_a, rates_a, translation_b, rates_b):
    """
    Return the rates of ``A B`` from those of ``A`` (in its parent) and ``B`` (in its own).

    With ``p = R_a t_b``: ``omega = omega_a + R_a omega_b``,
    ``v = v_a + omega_a x p + R_a v_b``, ``alpha = alpha_a + omega_a x R_a omega_b + R_a
    alpha_b`` and ``a = a_a + alpha_a x p + omega_a x (omega_a x p) + 2 omega_a x R_a v_b +
    R_a a_b``.
    """
    v_a, omega_a, a_a, alpha_a = rates_a
    v_b, omega_b, a_b, alpha_b = (rotate_components(quat_a, rate) for rate in rates_b)
    p = rotate_components(quat_a, translation_b)
    omega_p = _cross(omega_a, p)
    return (_add(v_a, omega_p, v_b), _add(omega_a, omega_b),
            _add(a_a, _cross(alpha_a, p), _cross(omega_a, omega_p),
                 _scale(2.0, _cross(omega_a, v_b)), a_b),
            _add(alpha_a, _cross(omega_a, omega_b), alpha_b))


def _checked(chain, dynamic_poses):
    dynamic_poses = tuple(dynamic_poses)
    edges = chain.dynamic_edges
    if len(dynamic_poses) != len(edges) or set(map(type, dynamic_poses)) - {Transforms}:
        raise TfTreeError(f'compose needs one Transforms per dynamic edge of the chain, '
                          f'{len(edges)}, got {len(dynamic_poses)}: '
                          f'{[type(poses).__name__ for poses in dynamic_poses]}')
    return dynamic_poses


def _fold(chain, dynamic_poses, dynamic_rates=None):
    """Multiply the chain's steps; with ``dynamic_rates``, carry their rates along too."""
    counts = [len(poses.translations) for poses in dynamic_poses]
    if dynamic_rates is not None:
        counts += [len(getattr(rates, name)) for rates in dynamic_rates for name in _KINEMATICS]
    if len(set(counts)) > 1:
        raise TfTreeError(f'the Transforms of the dynamic edges must have one length, got '
                          f'{counts}')
    pending = iter(dynamic_poses)
    pending_rates = iter(dynamic_rates or ())
    zero = (0.0, 0.0, 0.0)
    translation = quat = rates = None
    for step in chain.steps:
        transforms = step.edge if step.edge.static else next(pending)
        step_translation = components(transforms.translations)
        step_quat = components(transforms.quat_xyzw)
        step_rates = None
        if dynamic_rates is not None:
            edge_rates = None if step.edge.static else next(pending_rates)
            step_rates = (zero,) * 4 if edge_rates is None else tuple(
                components(np.asarray(getattr(edge_rates, name), dtype=float))
                for name in _KINEMATICS)
        if step.inverted:
            if step_rates is not None:
                step_rates = _inverse_rates(step_quat, step_translation, step_rates)
            x, y, z, w = step_quat
            step_quat = (-x, -y, -z, w)
            step_translation = tuple(-value for value in
                                     rotate_components(step_quat, step_translation))
        if quat is None:
            translation, quat, rates = step_translation, step_quat, step_rates
        else:
            if rates is not None:
                rates = _product_rates(quat, rates, step_translation, step_rates)
            translation = tuple(a + b for a, b in
                                zip(translation, rotate_components(quat, step_translation)))
            quat = product_components(quat, step_quat)
    norm = np.sqrt(sum(value * value for value in quat))
    count = counts[0] if counts else 1
    composed = Transforms(np.stack(np.broadcast_arrays(*translation, np.zeros(count)),
                                   axis=1)[:, :3],
                          np.stack([value / norm for value in quat], axis=1))
    if rates is None:
        return composed, None
    return composed, ChainKinematics(*(
        np.stack(np.broadcast_arrays(*rate, np.zeros(count)), axis=1)[:, :3]
        for rate in rates))


def compose(chain, dynamic_poses):
    """
    Compose the pose of ``chain.child`` in ``chain.parent`` at n stamps.

    Parameters
    ----------
    chain : TfChain
        The steps to multiply.
    dynamic_poses : sequence of Transforms
        One per dynamic edge of the chain, in ``chain.dynamic_edges`` order: the edge's
        transforms (unit quaternions) at the same n stamps.

    Returns
    -------
    Transforms
        n transforms; the static edges' transforms are the same at every stamp.

    Raises
    ------
    TfTreeError
        Not one Transforms per dynamic edge, or Transforms of different lengths.

    """
    return _fold(chain, _checked(chain, dynamic_poses))[0]


def compose_kinematics(chain, dynamic_poses, dynamic_kinematics):
    """
    Compose the pose of ``chain.child`` in ``chain.parent``, and its rates, at n stamps.

    The rates of every step are those of its transform (inverted for an inverted step: see
    ``_inverse_rates``); a static step's are zero. The product of two steps follows
    ``_product_rates``.

    Parameters
    ----------
    chain : TfChain
        The steps to multiply.
    dynamic_poses : sequence of Transforms
        As for :func:`compose`.
    dynamic_kinematics : sequence
        One per dynamic edge, in the same order: the edge's ``velocity``,
        ``angular_velocity``, ``acceleration`` and ``angular_acceleration`` ``(n, 3)`` in its
        parent frame (as the core's ``Kinematics``), at the same n stamps.

    Returns
    -------
    Transforms
    ChainKinematics
        In ``chain.parent``.

    Raises
    ------
    TfTreeError
        Not one Transforms and one kinematics per dynamic edge, or arrays of different
        lengths.

    """
    dynamic_poses = _checked(chain, dynamic_poses)
    dynamic_kinematics = tuple(dynamic_kinematics)
    if len(dynamic_kinematics) != len(dynamic_poses) or any(
            not all(hasattr(rates, name) for name in _KINEMATICS)
            for rates in dynamic_kinematics):
        raise TfTreeError(f'compose_kinematics needs one kinematics (velocity, angular_velocity, '
                          f'acceleration, angular_acceleration) per dynamic edge of the chain, '
                          f'{len(dynamic_poses)}, got {len(dynamic_kinematics)}: '
                          f'{[type(rates).__name__ for rates in dynamic_kinematics]}')
    return _fold(chain, dynamic_poses, dynamic_kinematics)
