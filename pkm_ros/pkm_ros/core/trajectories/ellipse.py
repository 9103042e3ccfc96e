"""Seed 003 Test 2: an ellipse through the spherical workpiece (the obstruction), tool
normal to the sphere, with a contact hold for the steady force / deviation ratio.

Workpiece frame as in sphere_circle.py. The reference tool tip runs on the ellipse
    p_w(phi) = centre + (a cos phi, b sin phi, 0)        (a plane of constant Zw)
part of which lies inside the sphere (centre c_w, radius R): there the surface stops the tool
and the impedance yields (seed Fig. 8-13). The tool axis is -n with n the sphere's outward
normal through the reference point, n = (p_w - c_w) / |p_w - c_w|, mapped onto (theta, alpha)
by `normal_pose`. The path speed ramps from rest to ``feed_m_s``; at ``hold_angle_rad`` it
comes to rest for ``hold_s`` (in contact: the steady ratio needs at least 5 D/P of the slowest
axis, 5 x 12 / 15.42 = 3.9 s), then runs on to the end of ``revolutions``. None of the
geometry is in the seed: the experiment YAML states it as proposed.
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
from pkm_ros.core.trajectories.sphere_circle import (
    RestToRestFeed,
    normal_pose,
    path_reference,
)
from pkm_ros.core.types import Reference

QUADRATURE_POINTS = 256  # cells of the arc-length table, each integrated by Gauss-Legendre
GAUSS_NODES, GAUSS_WEIGHTS = np.polynomial.legendre.leggauss(8)


@dataclass(frozen=True)
class EllipseConfig:
    """The ellipse of Test 2 (SI; workpiece frame).

    Attributes:
        centre: Ellipse centre [m] (3).
        semi_axes: a along Xw, b along Yw [m] (2).
        sphere_centre: c_w [m] (3).
        sphere_radius: R [m].
        feed: Path speed at cruise [m/s].
        ramp_s: Duration of each speed ramp [s].
        revolutions: Turns of the ellipse.
        start_angle: phi at the start [rad].
        hold_angle: phi of the contact hold [rad], within the run.
        hold_s: Duration of the hold [s] (0: none).
        start_time_s: Rest at the start before the motion [s].
    """

    centre: np.ndarray
    semi_axes: np.ndarray
    sphere_centre: np.ndarray
    sphere_radius: float
    feed: float
    ramp_s: float
    revolutions: float
    start_angle: float
    hold_angle: float
    hold_s: float
    start_time_s: float


KEYS = ("centre_m", "semi_axes_m", "sphere_centre_m", "sphere_radius_m", "feed_m_s", "ramp_s",
        "revolutions", "start_angle_rad", "hold_angle_rad", "hold_s", "start_time_s")


def from_config(data: dict[str, Any], robot: Robot, where: str) -> Ellipse:
    """Build from ``{centre_m, semi_axes_m, sphere_centre_m, sphere_radius_m, feed_m_s, ramp_s,
    revolutions, start_angle_rad, hold_angle_rad, hold_s, start_time_s}``."""
    config = EllipseConfig(
        centre=per_joint(data, "centre_m", where, 3, minimum=None),
        semi_axes=per_joint(data, "semi_axes_m", where, 2),
        sphere_centre=per_joint(data, "sphere_centre_m", where, 3, minimum=None),
        sphere_radius=number(data, "sphere_radius_m", where, positive=True),
        feed=number(data, "feed_m_s", where, positive=True),
        ramp_s=number(data, "ramp_s", where, positive=True),
        revolutions=number(data, "revolutions", where, positive=True),
        start_angle=number(data, "start_angle_rad", where, default=0.0),
        hold_angle=number(data, "hold_angle_rad", where, default=0.0),
        hold_s=number(data, "hold_s", where, default=0.0),
        start_time_s=number(data, "start_time_s", where, default=0.0))
    if np.any(config.semi_axes <= 0.0):
        raise ConfigError(f"{where}.semi_axes_m: both must be > 0, got {config.semi_axes}")
    if config.hold_s < 0.0 or config.start_time_s < 0.0:
        raise ConfigError(f"{where}.hold_s: hold_s and start_time_s must be >= 0")
    turn = 2.0 * math.pi * config.revolutions
    if config.hold_s > 0.0 and not 0.0 < config.hold_angle - config.start_angle < turn:
        raise ConfigError(f"{where}.hold_angle_rad: must lie strictly inside the run "
                          f"(start_angle_rad, start_angle_rad + 2 pi revolutions)")
    return Ellipse(robot, config, where)


class Ellipse(ReferenceTrajectory):
    """The Test 2 reference: X(t) = normal_pose(p_w(phi(t)), n(phi(t)))."""

    def __init__(self, robot: Robot, config: EllipseConfig, where: str) -> None:
        self.robot = robot
        self.config = config
        self._pivot = np.asarray(robot.params.table_pivot_m, dtype=float)
        a, b = config.semi_axes
        self._step = 2.0 * math.pi / QUADRATURE_POINTS
        self._grid = np.linspace(0.0, 2.0 * math.pi, QUADRATURE_POINTS + 1)
        # node values by Gauss-Legendre per cell (exact to rounding for this smooth speed)
        half = 0.5 * self._step
        nodes = self._grid[:-1, None] + half * (1.0 + GAUSS_NODES)
        cells = half * (np.hypot(a * np.sin(nodes), b * np.cos(nodes)) @ GAUSS_WEIGHTS)
        self._arc_nodes = np.append(0.0, np.cumsum(cells))
        self.perimeter_m = float(self._arc_nodes[-1])
        total = self._arc_of(config.start_angle + 2.0 * math.pi * config.revolutions)
        start = self._arc_of(config.start_angle)
        if config.hold_s > 0.0:
            first = self._arc_of(config.hold_angle) - start
            lengths, dwells = [first, total - start - first], [config.hold_s, 0.0]
        else:
            lengths, dwells = [total - start], [0.0]
        self.feed = RestToRestFeed(lengths, dwells, config.feed, config.ramp_s,
                                   config.start_time_s, where)
        self._s0 = start
        self.duration_s = self.feed.end_s
        self.hold_window_s = ((self.feed.segments[0][0] + 2.0 * config.ramp_s
                               + self.feed.segments[0][2],
                               self.feed.segments[1][0]) if config.hold_s > 0.0 else None)
        for phi in np.linspace(0.0, 2.0 * math.pi, 73):
            try:
                robot.check_workspace(self.pose(phi)[0])
            except WorkspaceError as error:
                raise WorkspaceError(f"{where}.semi_axes_m: the ellipse leaves the workspace at "
                                     f"phi = {math.degrees(phi):.0f} deg: {error}") from None

    def _arc_within(self, phi: float) -> float:
        """Arc length from 0 to phi in [0, 2 pi] [m]: the node below plus 8-point
        Gauss-Legendre on the partial cell (exact to rounding for cells of 1.4 deg)."""
        a, b = self.config.semi_axes
        k = min(int(phi / self._step), QUADRATURE_POINTS - 1)
        lo = self._grid[k]
        half = 0.5 * (phi - lo)
        nodes = lo + half * (1.0 + GAUSS_NODES)
        speed = np.hypot(a * np.sin(nodes), b * np.cos(nodes))
        return float(self._arc_nodes[k] + half * (GAUSS_WEIGHTS @ speed))

    def _arc_of(self, phi: float) -> float:
        """Arc length from phi = 0 to phi [m] (whole turns added)."""
        turns, rest = divmod(phi, 2.0 * math.pi)
        return turns * self.perimeter_m + self._arc_within(rest)

    def _angle_of(self, s: float) -> float:
        """Inverse of `_arc_of` by Newton on the exact speed |p_w'(phi)| [rad]."""
        a, b = self.config.semi_axes
        turns, rest = divmod(s, self.perimeter_m)
        phi = float(np.interp(rest, self._arc_nodes, self._grid))
        for _ in range(4):
            residual = self._arc_within(min(max(phi, 0.0), 2.0 * math.pi)) - rest
            phi -= residual / math.hypot(a * math.sin(phi), b * math.cos(phi))
        return phi + 2.0 * math.pi * turns

    def pose(self, phi: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """X, dX/dphi, d2X/dphi2 at the ellipse angle phi [rad]."""
        a, b = self.config.semi_axes
        c, s = math.cos(phi), math.sin(phi)
        p = self.config.centre + np.array([a * c, b * s, 0.0])
        p1, p2 = np.array([-a * s, b * c, 0.0]), np.array([-a * c, -b * s, 0.0])
        u = p - self.config.sphere_centre
        length = float(np.linalg.norm(u))
        n = u / length
        n1 = (p1 - n * (n @ p1)) / length
        length1 = n @ p1
        n2 = (p2 - n1 * (n @ p1) - n * (n1 @ p1 + n @ p2)) / length - n1 * length1 / length
        return normal_pose(self._pivot, (p, p1, p2), (n, n1, n2))

    def start_pose(self) -> np.ndarray:
        return self.pose(self.config.start_angle)[0]

    def sample(self, t: float) -> Reference:
        """Reference at t [s]; at rest before the start, during the hold and after the end.

        phi(s) inverts the Gauss-Legendre arc length by Newton; phi_dot = s_dot / |p_w'| and
        phi_ddot by the chain rule, so position, velocity and acceleration are consistent.
        """
        s, s_dot, s_ddot = self.feed.sample(t)
        phi = self._angle_of(self._s0 + s)
        a, b = self.config.semi_axes
        c, sn = math.cos(phi), math.sin(phi)
        speed = math.hypot(a * sn, b * c)
        speed1 = (a * a - b * b) * sn * c / speed  # d|p'|/dphi
        phi_dot = s_dot / speed
        phi_ddot = (s_ddot - speed1 * phi_dot * phi_dot) / speed
        return path_reference(self.robot, self.pose(phi), phi_dot, phi_ddot)
