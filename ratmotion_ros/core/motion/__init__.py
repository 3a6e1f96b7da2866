"""
The built motion: evaluation, sampling, velocities and the report of what was done.

``spline_motion`` is the ``SplineMotion`` the entry points return, with its
``MotionReport``; ``kinematics`` its velocities and accelerations.
"""
