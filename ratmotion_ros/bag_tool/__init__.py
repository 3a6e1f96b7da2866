"""``ratmotion_bag``: keyframe messages of a rosbag2 bag in, sampled motions out."""
