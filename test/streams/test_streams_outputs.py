# Copyright 2026 ratmotion_ros developers
#
# Licensed under the Apache License, Version 2.0 (the "License").

"""The stream layer's output types: what the samples become."""

import numpy as np
from ratmotion_ros.streams.outputs import body_twist
from scipy.spatial.transform import Rotation


def test_body_twist_is_the_inverse_rotation_of_the_world_twist():
    rng = np.random.default_rng(14)
    rotation = Rotation.from_rotvec(rng.uniform(-3, 3, (50, 3)))
    velocity, angular = rng.normal(size=(50, 3)), rng.normal(size=(50, 3))
    # Any quaternion length, either sign.
    quat_xyzw = rotation.as_quat() * rng.choice([-2.0, 0.5], (50, 1))
    linear_body, angular_body = body_twist(quat_xyzw, velocity, angular)
    np.testing.assert_allclose(linear_body, rotation.inv().apply(velocity), rtol=0, atol=1e-14)
    np.testing.assert_allclose(angular_body, rotation.inv().apply(angular), rtol=0, atol=1e-14)
