"""Seed 003 Test 1: a circle on a spherical workpiece with the tool normal to the surface.

Workpiece frame W (the table frame: origin on the table axis, Zw normal to the table; it
turns with alpha about x). The sphere (centre c_w, radius R) carries the circle of radius r
at the height where its horizontal radius is r:
    n(phi) = (sin b cos phi, sin b sin phi, cos b),  sin b = r / R       (outward normal)
    p_w(phi) = c_w + (R + standoff) n(phi)                              (tool tip)
The tool axis is -n (normal to the tangent plane, seed 003 section 2); with the H-4's tool
tilt theta about y_W and the table tilt alpha about x_W that needs
    R_x(alpha) n = (sin theta, 0, cos theta):  theta = asin(n_x),  alpha = atan2(n_y, n_z)
and the task pose is X = (pivot + R_x(alpha) p_w, theta, alpha). Both angles swing like Xw and
Yw (seed Fig. 5). Derivatives are analytic (chain rule on phi), never differenced.

Feed (seed 003: 27.3273 mm/s along the path): the path speed ramps from rest to ``feed`` with
the quintic smoothstep over ``ramp_s`` (continuous acceleration), cruises, ramps back to rest
(`RestToRestFeed`). The radius, sphere, feed profile and start are not in the seed: the
experiment YAML states them (proposed: r = 43.5 mm closes one circle in 10.0 s at the feed).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import numpy as np

from pkm_ros.core.config import number, per_joint
from pkm_ros.core.errors import ConfigError, WorkspaceError
from pkm_ros.core.robots.base import Robot
from pkm_ros.core.trajectories.base import ReferenceTrajectory
from pkm_ros.core.types import Reference


class RestToRestFeed:
    """Path length s(t) through segments that each start and end at rest, with dwells.

    Each segment of length L_i: speed V sigma(tau) over ramp_s (sigma the quintic smoothstep),
    V, then the mirror image; then a dwell. L_i >= V ramp_s is required (the ramps cover
    V ramp_s / 2 each).
    """

    def __init__(self, lengths_m: list[float], dwells_s: list[float], feed_m_s: float,
                 ramp_s: float, start_time_s: float, where: str) -> None:
        if not feed_m_s > 0.0 or not ramp_s > 0.0:
            raise ConfigError(f"{where}.feed_m_s: feed and ramp_s must be > 0")
        self.V, self.T = feed_m_s, ramp_s
        self.segments = []  # (t_start, length, cruise duration, s at start)
        t, s = start_time_s, 0.0
        for length, dwell in zip(lengths_m, dwells_s):
            if length < feed_m_s * ramp_s:
                raise ConfigError(f"{where}.ramp_s: a {1e3 * length:.4g} mm stretch is shorter "
                                  f"than the {1e3 * feed_m_s * ramp_s:.4g} mm the ramps need")
            cruise = length / feed_m_s - ramp_s
            self.segments.append((t, length, cruise, s))
            t += 2.0 * ramp_s + cruise + dwell
            s += length
        self.total_m = s
        self.end_s = t

    def sample(self, t: float) -> tuple[float, float, float]:
        """s [m], s_dot [m/s], s_ddot [m/s^2] at t [s]."""
        V, T = self.V, self.T
        for t0, length, cruise, s0 in self.segments:
            local = t - t0
            if local < 0.0:
                return s0, 0.0, 0.0
            moving = 2.0 * T + cruise
            if local >= moving:
                continue
            if local < T:
                s, v, a = _ramp(local / T, V, T)
                return s0 + s, v, a
            if local < T + cruise:
                return s0 + 0.5 * V * T + V * (local - T), V, 0.0
            s, v, a = _ramp((moving - local) / T, V, T)
            return s0 + length - s, v, -a
        return self.total_m, 0.0, 0.0


def _ramp(tau: float, V: float, T: float) -> tuple[float, float, float]:
    """Distance, speed and acceleration tau T into a ramp from rest to V (quintic speed)."""
    t2 = tau * tau
    t3 = t2 * tau
    speed = 10.0 * t3 - 15.0 * t3 * tau + 6.0 * t3 * t2
    distance = 2.5 * t2 * t2 - 3.0 * t3 * t2 + t3 * t3
    acceleration = 30.0 * t2 - 60.0 * t3 + 30.0 * t2 * t2
    return V * T * distance, V * speed, V * acceleration / T


def _rx(alpha: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """R_x(alpha) and its first and second derivatives in alpha."""
    c, s = math.cos(alpha), math.sin(alpha)
    R = np.array([[1.0, 0.0, 0.0], [0.0, c, -s], [0.0, s, c]])
    dR = np.array([[0.0, 0.0, 0.0], [0.0, -s, -c], [0.0, c, -s]])
    ddR = np.array([[0.0, 0.0, 0.0], [0.0, -c, s], [0.0, -s, -c]])
    return R, dR, ddR


def path_reference(robot: Robot, pose: tuple[np.ndarray, np.ndarray, np.ndarray],
                   phi_dot: float, phi_ddot: float) -> Reference:
    """The reference at one point of a path parametrised by an angle phi: ``pose`` is the task
    pose X(phi) with dX/dphi and d2X/dphi2; the chain rule gives X_dot and X_ddot, the robot's
    inverse kinematics the joint reference."""
    X, X1, X2 = pose
    X_dot = X1 * phi_dot
    X_ddot = X2 * phi_dot * phi_dot + X1 * phi_ddot
    q, q_dot, q_ddot = robot.joint_reference(X, X_dot, X_ddot)
    return Reference(position=q, velocity=q_dot, acceleration=q_ddot, task_position=X,
                     task_velocity=X_dot, task_acceleration=X_ddot)


def normal_pose(pivot: np.ndarray, p: tuple[np.ndarray, np.ndarray, np.ndarray],
                n: tuple[np.ndarray, np.ndarray, np.ndarray]
                ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Task pose X(phi) = (pivot + R_x(alpha) p_w, theta, alpha) with the tool along -n, and
    dX/dphi, d2X/dphi2, from the workpiece point p_w and normal n with their two phi
    derivatives (module docstring)."""
    (pw, pw1, pw2), (nv, n1, n2) = p, n
    nx, nx1, nx2 = nv[0], n1[0], n2[0]
    root = math.sqrt(1.0 - nx * nx)
    theta = math.asin(nx)
    theta1 = nx1 / root
    theta2 = nx2 / root + nx * nx1 * nx1 / root ** 3
    ny, nz, ny1, nz1, ny2, nz2 = nv[1], nv[2], n1[1], n1[2], n2[1], n2[2]
    num, den = nz * ny1 - ny * nz1, ny * ny + nz * nz
    alpha = math.atan2(ny, nz)
    alpha1 = num / den
    alpha2 = ((nz * ny2 - ny * nz2) * den - num * 2.0 * (ny * ny1 + nz * nz1)) / (den * den)
    R, dR, ddR = _rx(alpha)
    X, X1, X2 = np.empty(5), np.empty(5), np.empty(5)
    X[:3] = pivot + R @ pw
    X1[:3] = R @ pw1 + alpha1 * (dR @ pw)
    X2[:3] = (R @ pw2 + 2.0 * alpha1 * (dR @ pw1) + alpha2 * (dR @ pw)
              + alpha1 * alpha1 * (ddR @ pw))
    X[3:], X1[3:], X2[3:] = (theta, alpha), (theta1, alpha1), (theta2, alpha2)
    return X, X1, X2


@dataclass(frozen=True)
class SphereCircleConfig:
    """The circle of Test 1 (SI; workpiece frame).

    Attributes:
        sphere_centre: c_w [m] (3).
        sphere_radius: R [m].
        circle_radius: r [m], 0 < r < R.
        standoff: Tool tip above the surface along n [m] (0: on it).
        feed: Path speed at cruise [m/s].
        ramp_s: Duration of each speed ramp [s].
        revolutions: Turns of the circle.
        start_angle: phi at the start [rad].
        start_time_s: Rest at the start before the motion [s].
    """

    sphere_centre: np.ndarray
    sphere_radius: float
    circle_radius: float
    standoff: float
    feed: float
    ramp_s: float
    revolutions: float
    start_angle: float
    start_time_s: float


KEYS = ("sphere_centre_m", "sphere_radius_m", "circle_radius_m", "standoff_m", "feed_m_s",
        "ramp_s", "revolutions", "start_angle_rad", "start_time_s")


def from_config(data: dict[str, Any], robot: Robot, where: str) -> SphereCircle:
    """Build from ``{sphere_centre_m, sphere_radius_m, circle_radius_m, standoff_m, feed_m_s,
    ramp_s, revolutions, start_angle_rad, start_time_s}`` (names carry the units)."""
    config = SphereCircleConfig(
        sphere_centre=per_joint(data, "sphere_centre_m", where, 3, minimum=None),
        sphere_radius=number(data, "sphere_radius_m", where, positive=True),
        circle_radius=number(data, "circle_radius_m", where, positive=True),
        standoff=number(data, "standoff_m", where, default=0.0),
        feed=number(data, "feed_m_s", where, positive=True),
        ramp_s=number(data, "ramp_s", where, positive=True),
        revolutions=number(data, "revolutions", where, positive=True),
        start_angle=number(data, "start_angle_rad", where, default=0.0),
        start_time_s=number(data, "start_time_s", where, default=0.0))
    if not config.circle_radius < config.sphere_radius:
        raise ConfigError(f"{where}.circle_radius_m: must be below sphere_radius_m")
    if config.standoff < 0.0 or config.start_time_s < 0.0:
        raise ConfigError(f"{where}.standoff_m: standoff_m and start_time_s must be >= 0")
    return SphereCircle(robot, config, where)


class SphereCircle(ReferenceTrajectory):
    """The Test 1 reference: X(t) = normal_pose(p_w(phi(t)), n(phi(t)))."""

    def __init__(self, robot: Robot, config: SphereCircleConfig, where: str) -> None:
        self.robot = robot
        self.config = config
        self.where = where
        self._pivot = np.asarray(robot.params.table_pivot_m, dtype=float)
        self._sin_b = config.circle_radius / config.sphere_radius
        self._cos_b = math.sqrt(1.0 - self._sin_b ** 2)
        self._rho = config.sphere_radius + config.standoff
        self._path_radius = self._rho * self._sin_b
        length = 2.0 * math.pi * config.revolutions * self._path_radius
        self.feed = RestToRestFeed([length], [0.0], config.feed, config.ramp_s,
                                   config.start_time_s, where)
        self.duration_s = self.feed.end_s
        for phi in np.linspace(0.0, 2.0 * math.pi, 73):
            try:
                robot.check_workspace(self.pose(config.start_angle + phi)[0])
            except WorkspaceError as error:
                raise WorkspaceError(f"{where}.circle_radius_m: the circle leaves the workspace "
                                     f"at phi = {math.degrees(phi):.0f} deg: {error}") from None

    def pose(self, phi: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """X, dX/dphi, d2X/dphi2 at the circle angle phi [rad]."""
        sb, cb, rho = self._sin_b, self._cos_b, self._rho
        c, s = math.cos(phi), math.sin(phi)
        n = np.array([sb * c, sb * s, cb])
        n1 = np.array([-sb * s, sb * c, 0.0])
        n2 = np.array([-sb * c, -sb * s, 0.0])
        centre = self.config.sphere_centre
        return normal_pose(self._pivot, (centre + rho * n, rho * n1, rho * n2), (n, n1, n2))

    def start_pose(self) -> np.ndarray:
        return self.pose(self.config.start_angle)[0]

    def sample(self, t: float) -> Reference:
        """Reference at t [s]; at rest before the start and after the end."""
        s, s_dot, s_ddot = self.feed.sample(t)
        r = self._path_radius
        phi = self.config.start_angle + s / r
        phi_dot, phi_ddot = s_dot / r, s_ddot / r
        return path_reference(self.robot, self.pose(phi), phi_dot, phi_ddot)
