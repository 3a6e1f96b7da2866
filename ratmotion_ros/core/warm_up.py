"""Compile the core's kernels ahead of use: numba compiles each one on its first call."""

import numpy as np

from .batch import sample_motions
from .constants import SCHEMES
from .interpolate import interpolate_motion
from .paper_example import pose


def compile_kernels():
    """
    Fit, sample and evaluate a small motion with every scheme, one and several at a time.

    Where the kernels are not cached yet (a new machine or a new install), this compiles
    every kernel the node, the bag tool and a fit use, which takes seconds; afterwards it
    loads them from numba's cache in a fraction of a second.
    """
    positions, quat_xyzw = pose(np.linspace(0.0, 8.0, 7))
    for scheme in SCHEMES:
        motion = interpolate_motion(positions, quat_xyzw, scheme=scheme)
        motion.sample(2)
        motion.evaluate([0.5])
        sample_motions([(positions, quat_xyzw, None)] * 2, 2, scheme=scheme)
