"""A held task pose: constant reference at rest, and the refused poses."""

from __future__ import annotations

import pytest
from numpy.testing import assert_allclose

from pkm_ros.core.errors import ConfigError, WorkspaceError
from pkm_ros.core.robots import load_robot
from pkm_ros.core.trajectories import build_trajectory

ROBOT = load_robot("planar2dof")
# G of the mid-stroke actuators (79.5, 139.5) mm: x = 109.5 mm, y = 10 + sqrt(70^2 - 30^2) mm.
MID_STROKE = [0.1095, 0.0732455532033676]


def test_the_reference_is_the_pose_at_rest_at_every_time() -> None:
    """At any t: task pose = the pose, actuators at IK (79.5, 139.5) mm, all rates zero."""
    trajectory = build_trajectory({"type": "hold", "pose": MID_STROKE}, ROBOT)
    assert trajectory.duration_s == 0.0
    assert_allclose(trajectory.start_pose(), MID_STROKE, rtol=0.0, atol=0.0)
    for t in (0.0, 0.0123, 10.0):
        r = trajectory.sample(t)
        assert_allclose(r.task_position, MID_STROKE, rtol=0.0, atol=0.0)
        assert_allclose(r.position, [0.0795, 0.1395], rtol=0.0, atol=1e-15)
        for rate in (r.velocity, r.acceleration, r.task_velocity, r.task_acceleration):
            assert_allclose(rate, 0.0, rtol=0.0, atol=0.0)
    trajectory.validate(5e-4, 0.05)


def test_each_sample_is_a_new_object() -> None:
    """Writing into one sample's arrays leaves the next sample and the start pose unchanged."""
    trajectory = build_trajectory({"type": "hold", "pose": MID_STROKE}, ROBOT)
    first = trajectory.sample(0.0)
    for array in (first.position, first.velocity, first.acceleration, first.task_position,
                  first.task_velocity, first.task_acceleration):
        array += 1.0
    second = trajectory.sample(0.0005)
    assert_allclose(second.position, [0.0795, 0.1395], rtol=0.0, atol=1e-15)
    assert_allclose(second.velocity, 0.0, rtol=0.0, atol=0.0)
    assert_allclose(second.task_velocity, 0.0, rtol=0.0, atol=0.0)
    assert_allclose(second.task_acceleration, 0.0, rtol=0.0, atol=0.0)
    assert_allclose(trajectory.start_pose(), MID_STROKE, rtol=0.0, atol=0.0)


@pytest.mark.parametrize(("pose", "match"), [
    (None, r"trajectory\.pose: expected 2 values \(x, y\)"),
    ([0.1095], r"trajectory\.pose: expected 2 values"),
    ([[0.1095, 0.07]], r"trajectory\.pose: expected 2 values"),
    (["a", 0.07], r"trajectory\.pose: expected a pose"),
    ([0.1095, float("nan")], r"trajectory\.pose: values must be finite"),
])
def test_malformed_poses_are_refused(pose: object, match: str) -> None:
    """A missing, wrongly shaped, non-numeric or non-finite pose names trajectory.pose."""
    with pytest.raises(ConfigError, match=match):
        build_trajectory({"type": "hold", "pose": pose}, ROBOT)


def test_a_pose_outside_the_strokes_is_refused() -> None:
    """x = 140 mm needs d1 past its 99.5 mm stroke: WorkspaceError before any run."""
    with pytest.raises(WorkspaceError, match="d1"):
        build_trajectory({"type": "hold", "pose": [0.14, 0.0732455532033676]}, ROBOT)
