"""The ``ratmotion`` node: keyframe topics in, sampled motions and diagnostics out."""
