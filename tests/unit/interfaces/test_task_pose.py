"""Task coordinates <-> position and quaternion (the truth-pose wire format)."""

from __future__ import annotations

import numpy as np
from numpy.testing import assert_allclose

from pkm_interfaces_py.task_pose import position_quaternion_to_task, task_to_position_quaternion

NAMES = ("x", "y", "z", "roll", "pitch", "yaw")


def test_round_trip_of_a_six_dof_pose() -> None:
    """A pose survives conversion to position + quaternion and back."""
    X = np.array([0.01, -0.02, 0.015, 0.1, -0.15, 0.3])
    position, quaternion = task_to_position_quaternion(NAMES, X)
    assert_allclose(np.linalg.norm(quaternion), 1.0, rtol=1e-12)
    assert_allclose(position_quaternion_to_task(NAMES, position, quaternion), X, atol=1e-12)


def test_quaternion_matches_zyx_euler_rotation() -> None:
    """The quaternion of (roll, pitch, yaw) is that of Rz(yaw) Ry(pitch) Rx(roll)."""
    from scipy.spatial.transform import Rotation

    angles = (0.2, -0.1, 0.4)
    _, quaternion = task_to_position_quaternion(("roll", "pitch", "yaw"), angles)
    expected = Rotation.from_euler("ZYX", angles[::-1]).as_quat()
    assert_allclose(np.abs(np.dot(quaternion, expected)), 1.0, rtol=1e-12)


def test_planar_pose_has_identity_orientation() -> None:
    """(x, y) only: z = 0 and the identity quaternion."""
    position, quaternion = task_to_position_quaternion(("x", "y"), (0.1, 0.07))
    assert position == (0.1, 0.07, 0.0)
    assert_allclose(quaternion, (0.0, 0.0, 0.0, 1.0))
