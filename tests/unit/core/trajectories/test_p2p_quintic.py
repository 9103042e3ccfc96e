"""Rest-to-rest quintic point-to-point references."""

from __future__ import annotations

import numpy as np
import pytest
from numpy.testing import assert_allclose

from pkm_ros.core.errors import ConfigError, WorkspaceError
from pkm_ros.core.robots import load_robot
from pkm_ros.core.trajectories import build_trajectory
from pkm_ros.core.trajectories.p2p_quintic import quintic_blend

ROBOT = load_robot("planar2dof")
SEED_MOVE = {"type": "p2p_quintic", "waypoints": [[0.1095, 0.073246], [0.117, 0.074372]],
             "segment_duration_s": 0.07}


def test_blend_is_rest_to_rest() -> None:
    """s goes 0 -> 1 with zero velocity and acceleration at both ends."""
    assert quintic_blend(0.0) == (0.0, 0.0, 0.0)
    assert_allclose(quintic_blend(1.0 - 1e-12), (1.0, 0.0, 0.0), atol=1e-9)
    assert_allclose(quintic_blend(0.5), (0.5, 1.875, 0.0), atol=1e-12)


@pytest.mark.parametrize("interpolation", ["joint", "task"])
def test_velocity_and_acceleration_are_derivatives_of_position(interpolation: str) -> None:
    """q_dot and q_ddot match central differences of q, in joint and task interpolation."""
    trajectory = build_trajectory({**SEED_MOVE, "interpolation": interpolation}, ROBOT)
    h = 1e-6
    for t in np.linspace(0.005, 0.065, 7):
        r, plus, minus = trajectory.sample(t), trajectory.sample(t + h), trajectory.sample(t - h)
        assert_allclose(r.velocity, (plus.position - minus.position) / (2 * h), rtol=1e-5,
                        atol=1e-9)
        assert_allclose(r.acceleration, (plus.velocity - minus.velocity) / (2 * h), rtol=1e-4,
                        atol=1e-6)
        assert_allclose(r.task_velocity, (plus.task_position - minus.task_position) / (2 * h),
                        rtol=1e-5, atol=1e-9)


def test_joint_interpolation_reaches_the_papers_actuator_targets() -> None:
    """The joint profile ends at (89.5, 144.5) mm and the task reference at the destination."""
    trajectory = build_trajectory(SEED_MOVE, ROBOT)
    end = trajectory.sample(0.1)
    assert_allclose(end.position, [0.0895, 0.1445], atol=1e-6)
    assert_allclose(end.task_position, [0.117, 0.074372], atol=1e-12)
    assert_allclose(end.velocity, 0.0, atol=1e-15)


def test_sequence_with_dwell_holds_at_each_waypoint() -> None:
    """With a dwell the reference rests at the intermediate waypoint between segments."""
    data = {**SEED_MOVE, "waypoints": [[0.1095, 0.073246], [0.117, 0.074372], [0.105, 0.07]],
            "dwell_s": 0.02}
    trajectory = build_trajectory(data, ROBOT)
    assert trajectory.duration_s == pytest.approx(0.16)
    assert_allclose(trajectory.sample(0.08).task_position, [0.117, 0.074372], atol=1e-12)
    assert_allclose(trajectory.sample(0.2).task_position, [0.105, 0.07], atol=1e-12)


def test_waypoint_outside_the_workspace_is_refused() -> None:
    """A waypoint needing d1 beyond its stroke is refused before any sampling."""
    with pytest.raises(WorkspaceError, match="outside"):
        build_trajectory({**SEED_MOVE, "waypoints": [[0.1095, 0.073246], [0.09, 0.0735]]}, ROBOT)


def test_task_path_leaving_the_workspace_is_refused_by_validate() -> None:
    """validate() samples the run and names the first instant outside the strokes."""
    trajectory = build_trajectory(SEED_MOVE, ROBOT)
    trajectory.robot = ROBOT
    original = ROBOT.actuator_upper.copy()
    try:
        ROBOT.actuator_upper[0] = 0.085
        with pytest.raises(WorkspaceError, match="reference at t = "):
            trajectory.validate(5e-4, 0.1)
    finally:
        ROBOT.actuator_upper[:] = original


def test_malformed_waypoints_are_refused() -> None:
    """Waypoints of the wrong width or a missing duration are config errors."""
    with pytest.raises(ConfigError, match="waypoints"):
        build_trajectory({**SEED_MOVE, "waypoints": [[0.1, 0.07, 0.0], [0.1, 0.07, 0.0]]}, ROBOT)
    with pytest.raises(ConfigError, match="segment_duration_s: missing"):
        build_trajectory({"type": "p2p_quintic", "waypoints": SEED_MOVE["waypoints"]}, ROBOT)
    with pytest.raises(ConfigError, match="unknown trajectory type"):
        build_trajectory({"type": "spiral"}, ROBOT)
