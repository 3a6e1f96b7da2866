"""G2 rational spline motions of degree 6 through rigid-body keyframes, with ROS 2 front ends."""
