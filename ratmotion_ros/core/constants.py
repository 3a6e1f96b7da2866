"""Names and thresholds shared by the stages of the core."""

import numpy as np

SCHEMES = ('g2', 'g1', 'c2')
# How the derivatives not given are estimated (``estimation``); the first is the default.
ESTIMATIONS = ('auto', 'quartic', 'spline')
# Where the G1 scheme's inserted points come from (``g1_quartic``); the first is the default.
G1_INSERTED = ('auto', 'keyframes')

# Quaternions shorter than this are taken for zero: no rotation can be read from them.
MIN_QUAT_NORM = 1e-12
# Consecutive keyframes at the same position whose rotations have a dot product above this
# are the same keyframe twice.
IDENTICAL_DOT = 1 - 1e-15
# Neighbouring rotations at least this far apart (rad) are reported: near 180 degrees the
# shorter way round is decided by noise, for any interpolator.
AMBIGUOUS_ANGLE = np.deg2rad(175.0)
# The angle is 2 arccos(dot): the dot products at most this are the ambiguous ones.
AMBIGUOUS_DOT = np.cos(AMBIGUOUS_ANGLE / 2.0)

# Conditioning of the linear systems of Theorems 2 and 5 (SPEC section 5, ``gram_schmidt``):
# below this, a column's part orthogonal to the columns before it, relative to its length,
# marks the system degenerate. It lies between what consistent data on short segments and
# nearly planar rotations give (design notes).
DEGENERATE_RATIO = 1e-6
