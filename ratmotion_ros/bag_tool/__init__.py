"""``ratmotion_bag``: keyframe messages or pose streams of a bag in, sampled motions out."""
