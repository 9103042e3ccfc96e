"""Seed 003 paths on the H-4: the circle on the sphere (Test 1) and the ellipse (Test 2)."""

from __future__ import annotations

import math

import numpy as np
import pytest
from numpy.testing import assert_allclose
from scipy.integrate import quad

from pkm_ros.core.config import load_yaml, resolve
from pkm_ros.core.errors import ConfigError, WorkspaceError
from pkm_ros.core.experiment import load_experiment
from pkm_ros.core.robots import load_robot
from pkm_ros.core.trajectories import build_trajectory

ROBOT = load_robot("h4")
CIRCLE = load_experiment("h4_sphere_circle_id").trajectory
ELLIPSE = load_experiment("h4_ellipse_impedance").trajectory


def workpiece(X: np.ndarray) -> np.ndarray:
    """Tool tip in the workpiece frame: R_x(alpha)^T (p - pivot)."""
    c, s = math.cos(X[4]), math.sin(X[4])
    d = X[:3] - ROBOT.params.table_pivot_m
    return np.array([d[0], c * d[1] + s * d[2], -s * d[1] + c * d[2]])


def tool_axis_in_workpiece(X: np.ndarray) -> np.ndarray:
    """The tool axis d(theta) = (-sin theta, 0, -cos theta) in the workpiece frame."""
    d = np.array([-math.sin(X[3]), 0.0, -math.cos(X[3])])
    c, s = math.cos(X[4]), math.sin(X[4])
    return np.array([d[0], c * d[1] + s * d[2], -s * d[1] + c * d[2]])


def test_circle_lies_on_the_sphere_at_zw_116_mm_with_the_tool_normal() -> None:
    """Every sample: |p_w - c| = R, Zw = 116 mm, and the tool axis is minus the normal."""
    path = build_trajectory(CIRCLE, ROBOT)
    centre = np.array(CIRCLE["sphere_centre_m"])
    for t in np.linspace(0.0, path.duration_s, 57):
        X = path.sample(t).task_position
        p = workpiece(X)
        assert_allclose(np.linalg.norm(p - centre), 0.150, atol=1e-12)
        assert_allclose(p[2], 0.116, atol=2e-6)  # the centre is rounded to 1 um in the YAML
        assert_allclose(tool_axis_in_workpiece(X), -(p - centre) / 0.150, atol=1e-12)


def test_circle_runs_at_the_seed_feed_and_closes_in_10_s() -> None:
    """Tip speed on the workpiece is 27.3273 mm/s at cruise; one turn of r = 43.5 mm takes
    2 pi r / V + ramp = 10.0 + 0.5 s; the path ends where it started, at rest."""
    path = build_trajectory(CIRCLE, ROBOT)
    assert_allclose(path.duration_s, 0.2 + 2 * math.pi * 0.0435 / 0.0273273 + 0.5, rtol=1e-12)
    h = 1e-5
    t = 5.0
    speed = np.linalg.norm(workpiece(path.sample(t + h).task_position)
                           - workpiece(path.sample(t - h).task_position)) / (2 * h)
    assert_allclose(speed, 0.0273273, rtol=1e-6)
    end = path.sample(path.duration_s + 0.1)
    assert_allclose(end.task_position, path.start_pose(), atol=1e-12)
    assert_allclose(end.task_velocity, 0.0, atol=0.0)


@pytest.mark.parametrize("name", ["circle", "ellipse"])
def test_reference_rates_are_the_derivatives_of_the_pose(name: str) -> None:
    """X_dot and X_ddot equal central differences of X(t) (h = 1e-4 s) through ramps,
    cruise and the hold; the joint reference is IK of the pose."""
    path = build_trajectory(CIRCLE if name == "circle" else ELLIPSE, ROBOT)
    h = 1e-4
    for t in np.linspace(0.05, path.duration_s - 0.05, 41):
        r, before, after = path.sample(t), path.sample(t - h), path.sample(t + h)
        assert_allclose(r.task_velocity, (after.task_position - before.task_position) / (2 * h),
                        atol=2e-7)
        assert_allclose(r.task_acceleration, (after.task_position - 2 * r.task_position
                                              + before.task_position) / h ** 2, atol=2e-4)
        assert_allclose(r.position, ROBOT.ik(r.task_position), atol=1e-12)


def test_a_circle_that_leaves_the_workspace_is_refused_naming_the_radius() -> None:
    """A 140 mm circle needs 69 deg of tilt, beyond the 45 deg strokes."""
    with pytest.raises(WorkspaceError, match=r"trajectory\.circle_radius_m: the circle leaves"):
        build_trajectory({**CIRCLE, "circle_radius_m": 0.14}, ROBOT)
    with pytest.raises(ConfigError, match="circle_radius_m: must be below"):
        build_trajectory({**CIRCLE, "circle_radius_m": 0.2}, ROBOT)


def test_ellipse_perimeter_and_hold() -> None:
    """The arc-length table gives the perimeter of an independent quadrature; during the hold
    the reference rests at the hold angle's pose."""
    path = build_trajectory(ELLIPSE, ROBOT)
    a, b = ELLIPSE["semi_axes_m"]
    exact = quad(lambda p: math.hypot(a * math.sin(p), b * math.cos(p)), 0, 2 * math.pi,
                 epsabs=1e-14)[0]
    assert_allclose(path.perimeter_m, exact, rtol=1e-13)
    start, end = path.hold_window_s
    assert end - start == pytest.approx(ELLIPSE["hold_s"], rel=1e-12)
    for t in (start + 1e-6, 0.5 * (start + end), end - 1e-6):
        r = path.sample(t)
        assert_allclose(r.task_velocity, 0.0, atol=1e-12)
        assert_allclose(r.task_position, path.pose(ELLIPSE["hold_angle_rad"])[0], atol=1e-9)


def test_ellipse_dips_into_the_sphere_and_leaves_it() -> None:
    """Part of the reference tip-centre path lies inside the contact surface (R + r_t of the
    h4_workpiece contact) by about 11 mm, part outside; the start is outside (the plant refuses
    a start inside) and the hold is 4 mm deep."""
    path = build_trajectory(ELLIPSE, ROBOT)
    contact = load_yaml(resolve("robots", "h4_workpiece"))["plant"]["environment"]["contacts"][0]
    centre = np.array(contact["centre"]["value"])
    reach = contact["radius"]["value"] + contact["tool_radius"]["value"]
    assert_allclose(centre, ELLIPSE["sphere_centre_m"], atol=0.0)

    def depth(X: np.ndarray) -> float:
        return reach - float(np.linalg.norm(workpiece(X) - centre))

    depths = [depth(path.pose(phi)[0]) for phi in np.linspace(0, 2 * math.pi, 361)]
    assert 10e-3 < max(depths) < 12e-3 and min(depths) < -2e-3
    assert depth(path.start_pose()) < -3e-3
    assert 4e-3 < depth(path.pose(ELLIPSE["hold_angle_rad"])[0]) < 4.5e-3
