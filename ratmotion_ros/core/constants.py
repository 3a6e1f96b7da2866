"""Names and thresholds shared by the stages of the core."""

import numpy as np

SCHEMES = ('g2', 'g1', 'c2')
# How the derivatives not given are estimated (``estimation``); the first is the default.
ESTIMATIONS = ('auto', 'quartic', 'spline')
# Where the G1 scheme's inserted points come from (``g1_quartic``); the first is the default.
G1_INSERTED = ('auto', 'keyframes')

# Input limits (design notes, "Input limits"): past them, the finite arithmetic of estimation,
# solve and sampling overflows. Positions, and position derivatives times the span to their
# order (their size over one segment), at most this in absolute value:
MAX_POSITION = 1e150
# Quaternion derivatives over one segment, relative to the quaternion: ``|U| span / |q|`` and
# ``|V| span^2 / |q|`` at most this.
MAX_QUAT_RATE = 1e9
# ``times[-1] - times[0]`` at most this, and every gap between consecutive times at least
# ``MIN_TIME_GAP``...
MAX_TIME_SPAN = 1e30
MIN_TIME_GAP = 1e-30
# ...and at least this fraction of the time from ``GAP_NEIGHBOURS`` keyframes before the gap
# to as many after it (fewer at the ends): the fits and segments near a short gap see it.
MIN_GAP_RATIO = 1e-5
GAP_NEIGHBOURS = 3
# G1 shape parameters at most this: they scale the quaternion derivatives like a rate.
MAX_G1_PHI = 1e6
# Most poses one ``sample`` call can lay out (7 floats each) in an addressable array.
MAX_SAMPLES = np.iinfo(np.intp).max // (7 * 8)

# Quaternions shorter than this are taken for zero: no rotation can be read from them.
MIN_QUAT_NORM = 1e-12
# Consecutive keyframes at the same position (exactly) whose rotations have a dot product
# above this (q and -q alike) are the same pose: the motion pauses there (``pauses``). It is
# the dot product of two unit quaternions equal to rounding: below 1e-7 rad apart.
PAUSE_DOT = 1 - 1e-15
# Neighbouring rotations at least this far apart (rad) are reported: near 180 degrees the
# shorter way round is decided by noise, for any interpolator.
AMBIGUOUS_ANGLE = np.deg2rad(175.0)
# The angle is 2 arccos(dot): the dot products at most this are the ambiguous ones.
AMBIGUOUS_DOT = np.cos(AMBIGUOUS_ANGLE / 2.0)

# Conditioning of the linear systems of Theorems 2 and 5 (doc/theory.md, section 5), as
# ``gram_schmidt`` measures it: below this, a column's part orthogonal to the columns before
# it, relative to its length, marks the system degenerate. It lies between what consistent
# data on short segments and nearly planar rotations give (design notes).
DEGENERATE_RATIO = 1e-6
# Why a segment fell back from its scheme's own construction (``SegmentTable.fallback_reason``).
# Degenerate data (a rotation about one fixed axis, as every planar motion has) and a pause are
# the expected paths; front ends report them apart from the others.
DEGENERATE_FALLBACK = 'degenerate'
PAUSE_FALLBACK = 'pause'
SHAPE_FALLBACK = 'shape'
UNSOLVABLE_FALLBACK = 'unsolvable'
TIME_LAW_FALLBACK = 'time_law'
# Every reason, for counts.
FALLBACK_REASONS = (DEGENERATE_FALLBACK, PAUSE_FALLBACK, SHAPE_FALLBACK, UNSOLVABLE_FALLBACK,
                    TIME_LAW_FALLBACK)
