"""
Numpy core of ratmotion_ros: rational spline motions through keyframes, no ROS needed.

Quaternions at this boundary are ``quat_xyzw`` (ROS and scipy order); internally the core
uses the paper's scalar-first ``quat_wxyz``.
"""

from .batch import interpolate_motions, sample_motions, SampledMotion
from .constants import ESTIMATIONS, SCHEMES
from .errors import MotionInputError
from .hermite_data import HermiteData
from .interpolate import interpolate_motion, sample_count
from .motion.report import MotionReport
from .motion.spline_motion import SplineMotion

__all__ = ['ESTIMATIONS', 'HermiteData', 'interpolate_motion', 'interpolate_motions',
           'MotionInputError', 'MotionReport', 'sample_count', 'sample_motions', 'SampledMotion',
           'SCHEMES', 'SplineMotion']
