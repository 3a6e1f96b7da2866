# Parameters of ratmotion_node; every one can be changed at runtime.
#   ros2 run ratmotion_ros ratmotion_node --ros-args \
#     --params-file $(ros2 pkg prefix ratmotion_ros)/share/ratmotion_ros/config/ratmotion.yaml
# `/**` applies them to the node under any name and namespace (`-r __ns:=/robot`, launch files);
# a plain `ratmotion:` key would match the node in the root namespace only.
/**:
  ros__parameters:
    # Interpolation scheme of the output motion ('g2').
    scheme: g2
    # Derivatives of the keyframes ('auto'): 'quartic' (local quartic fits, best on exact
    # smooth keyframes), 'spline' (C2 splines, best on recorded noisy keyframes) or 'auto'.
    estimation: auto
    # Samples per segment (>= 1): N + 1 keyframes give N * samples_per_segment + 1 poses
    # (scheme g1: twice N * samples_per_segment + 1, two segments per keyframe interval).
    samples_per_segment: 20
    # Also publish trajectory_path (nav_msgs/Path) for RViz.
    publish_path: true
    # History depth of the reliable, transient-local outputs (1..1000).
    qos_depth: 1
    # Inputs whose trajectory would be longer are rejected before computing (2..20000000).
    max_output_poses: 3000000
    # Inputs whose trajectory or trajectory_path message would be larger, in encoded bytes
    # (a Path repeats the frame_id in every pose), are rejected before computing (1024..2^30).
    max_output_bytes: 268435456
    # Also publish trajectory_timed (trajectory_msgs/MultiDOFJointTrajectory): poses,
    # velocities and accelerations uniform in time.
    publish_timed: true
    # Seconds between the points of trajectory_timed (finite, >= 1e-6); the last keyframe's
    # time is always a point. Write a float (0.01, not 1).
    sample_period: 0.01
    # Seconds between consecutive PoseArray keyframes, which carry no stamps (finite, >= 1e-6);
    # a Path's stamps give its times.
    keyframe_interval: 1.0
    # Joint name of trajectory_timed: the frame that moves in the header's frame.
    child_frame: base_link
