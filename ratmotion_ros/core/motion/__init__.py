"""
The built motion: evaluation, sampling, velocities and the report of what was done.

``spline_motion`` is the ``SplineMotion`` the entry points return, evaluated at any
parameters; ``sampling`` its dense samples, for one motion or many built together;
``kinematics`` its velocities and accelerations; ``report`` its ``MotionReport``.
"""
