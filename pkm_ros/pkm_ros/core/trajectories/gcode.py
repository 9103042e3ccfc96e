"""G-code to a jerk-limited constant-feed task reference (seed 002 section 4, eq 47-54).

1. The program (``gcode_parser``: G0/G1 X Y Z A C F, G20/G21, G90/G91) gives points P_0 (the
   program zero, where the robot starts) .. P_n in machine coordinates [m, rad]. ``axes``
   maps each G-code letter to a task coordinate and ``origin`` is the task pose of the program
   zero: X_k = origin + P_k on the mapped coordinates.
2. Path space: Q = (translations [m], rho * rotations [m]) with rho =
   ``rotary_length_scale_m_per_rad``, so a move of A or C alone has a length rho |dA|. The
   path is the natural cubic spline (zero second derivative at both ends) through the X_k,
   eq 47-48, with MATLAB cscvn's centripetal breaks (eq 49): u_k+1 - u_k = |Q_k+1 - Q_k|^(1/2);
   its coefficients per piece are those of eq 50.
3. Arc length s(u) = integral |Q'(u)| du, by 10-point Gauss-Legendre on sub-intervals of each
   piece, refined until doubling them changes nothing above 1e-12 of the path. s -> u is a
   quintic Hermite per sub-interval (u, du/ds = 1/|Q'|, d2u/ds2 = -(Q'.Q'')/|Q'|^4 at its
   ends), refined until it matches the Newton inverse of s(u) at every sub-interval midpoint
   to 1e-12 of the path; ``sample`` only evaluates it.
4. s(t) is ``FeedProfile`` (eq 51-54): rest to rest, constant-jerk speed changes, the feed of
   each G1 (F) or G0 (``rapid_feed_m_s``) in between. Constant feed V is the seed's eq 47-50
   resampling: successive samples every Ts lie V Ts apart along the spline.
5. Derivatives by the chain rule on the spline, never by differencing samples:
       u_dot = s_dot / |Q'|,   u_ddot = (s_ddot - (Q'.Q'')/|Q'| u_dot^2) / |Q'|
       X_dot = X' u_dot,       X_ddot = X'' u_dot^2 + X' u_ddot
   ``acceleration_max_m_s2`` and ``jerk_max_m_s3`` bound the path's tangential acceleration
   and jerk (eq 51-54); the normal acceleration V^2 kappa comes from the spline's curvature.

Refused before any node starts: a point or spline sample outside the workspace or the
actuator strokes (naming the G-code line), an actuator speed above the robot's rating
(``plant.ratings.speed``), a zero-length move, a spline that nearly stops (a reversal), a
feed block too short to reach its feed.
"""

from __future__ import annotations

import bisect
import math
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
from scipy.interpolate import CubicSpline

from pkm_ros.core.config import check_keys, config_dir, number
from pkm_ros.core.errors import ConfigError, WorkspaceError
from pkm_ros.core.plant.assembly import speed_ratings
from pkm_ros.core.plots import save_figure
from pkm_ros.core.robots.base import Robot
from pkm_ros.core.trajectories.base import ReferenceTrajectory
from pkm_ros.core.trajectories.feed_profile import FeedBlock, FeedProfile
from pkm_ros.core.trajectories.gcode_parser import (
    AXES,
    LINEAR_AXES,
    GcodeProgram,
    parse_program,
    read_program,
)
from pkm_ros.core.types import Reference

TRANSLATION_NAMES = ("x", "y", "z")  # task coordinates in metres; every other one is an angle
KEYS = ("file", "program", "axes", "origin", "acceleration_max_m_s2", "jerk_max_m_s3",
        "rotary_length_scale_m_per_rad", "rapid_feed_m_s", "feed_override", "start_time_s")
FIELDS = ("type", *KEYS)
_GAUSS_X, _GAUSS_W = np.polynomial.legendre.leggauss(10)
_GAUSS_X = 0.5 * (_GAUSS_X + 1.0)  # nodes on [0, 1]
_GAUSS_W = 0.5 * _GAUSS_W
_RELATIVE_TOL = 1e-12  # arc length and s -> u accuracy, relative to the path length
_MAX_SUBINTERVALS = 1 << 14  # per spline piece


@dataclass(frozen=True)
class GcodeConfig:
    """How a program becomes a task reference (the experiment's trajectory block).

    Attributes:
        axes: G-code letter -> task coordinate name (e.g. {"X": "x", "C": "theta_z"}).
        origin: Task pose of the program zero [m, rad]; the robot starts there.
        acceleration_max_m_s2: A of eq 52, path acceleration limit [m/s^2].
        jerk_max_m_s3: J of eq 51, path jerk limit [m/s^3].
        rotary_length_scale_m_per_rad: rho: path length per radian of A or C [m/rad]
            (None if the program moves no rotary axis).
        rapid_feed_m_s: Path speed of G0 moves [m/s] (None if the program has none).
        feed_override: Factor on every F of the program, as a CNC's feed override knob [1]
            (G0 moves keep ``rapid_feed_m_s``).
        start_time_s: Rest at the origin before the motion starts [s].
    """

    axes: dict[str, str]
    origin: np.ndarray
    acceleration_max_m_s2: float
    jerk_max_m_s3: float
    rotary_length_scale_m_per_rad: float | None = None
    rapid_feed_m_s: float | None = None
    feed_override: float = 1.0
    start_time_s: float = 0.0


def program_path(file: str) -> Path:
    """A ``trajectory.file`` as a path: absolute, or relative to the config directory."""
    path = Path(file)
    return path if path.is_absolute() else config_dir() / path


def from_config(data: dict[str, Any], robot: Robot, where: str) -> GcodeTrajectory:
    """Build from ``{file | program, axes, origin, acceleration_max_m_s2, jerk_max_m_s3,
    rotary_length_scale_m_per_rad, rapid_feed_m_s, feed_override, start_time_s}``.

    ``program`` (the text, embedded by the experiment loader so a bag is self-contained) wins
    over reading ``file``; ``file`` then only names the program in messages.
    """
    check_keys(data, FIELDS, where)
    file = data.get("file")
    if file is not None and (not isinstance(file, str) or not file):
        raise ConfigError(f"{where}.file: expected a G-code file path, got {file!r}")
    text = data.get("program")
    if text is None:
        if file is None:
            raise ConfigError(f"{where}.file: missing (a G-code file, absolute or relative to "
                              "the config directory)")
        text = read_program(str(program_path(file)), f"{where}.file")
    elif not isinstance(text, str):
        raise ConfigError(f"{where}.program: expected the G-code text, got {type(text).__name__}")
    name = str(program_path(file)) if file is not None else f"{where}.program"
    program = parse_program(text, name)
    used = program.axes_used
    config = GcodeConfig(
        axes=_axes(data, robot, where, program),
        origin=_origin(data, robot, where),
        acceleration_max_m_s2=number(data, "acceleration_max_m_s2", where, positive=True),
        jerk_max_m_s3=number(data, "jerk_max_m_s3", where, positive=True),
        rotary_length_scale_m_per_rad=_required_if(
            data, "rotary_length_scale_m_per_rad", where, any(a not in LINEAR_AXES for a in used),
            "the program moves a rotary axis (A or C)"),
        rapid_feed_m_s=_required_if(data, "rapid_feed_m_s", where,
                                    any(m.rapid for m in program.moves),
                                    "the program has G0 moves"),
        feed_override=number(data, "feed_override", where, default=1.0, positive=True),
        start_time_s=number(data, "start_time_s", where, default=0.0),
    )
    if config.start_time_s < 0.0:
        raise ConfigError(f"{where}.start_time_s: must be >= 0, got {config.start_time_s}")
    return GcodeTrajectory(robot, program, config)


def _axes(data: dict[str, Any], robot: Robot, where: str, program: GcodeProgram
          ) -> dict[str, str]:
    raw = data.get("axes")
    if not isinstance(raw, dict) or not raw:
        raise ConfigError(f"{where}.axes: missing or not a mapping of G-code letters to task "
                          f"coordinates ({', '.join(robot.task_names)}), e.g. {{X: x, Y: y}}")
    axes: dict[str, str] = {}
    for letter, task in raw.items():
        field = f"{where}.axes.{letter}"
        if letter not in AXES:
            raise ConfigError(f"{field}: not a G-code axis (expected one of {', '.join(AXES)})")
        if task not in robot.task_names:
            raise ConfigError(f"{field}: {task!r} is not a task coordinate of {robot.name} "
                              f"({', '.join(robot.task_names)})")
        if (letter in LINEAR_AXES) != (task in TRANSLATION_NAMES):
            kind = "a translation (x, y, z)" if letter in LINEAR_AXES else "a rotation"
            raise ConfigError(f"{field}: {letter} must map to {kind}, got {task!r}")
        if task in axes.values():
            raise ConfigError(f"{field}: {task!r} is already the image of another axis")
        axes[letter] = task
    for letter, (line, column) in program.axes_used.items():
        if letter not in axes:
            raise ConfigError(f"{program.name}:{line}:{column}: {letter}: axis not mapped by "
                              f"{where}.axes (mapped: {', '.join(axes)})")
    return axes


def _origin(data: dict[str, Any], robot: Robot, where: str) -> np.ndarray:
    raw = data.get("origin")
    n = len(robot.task_names)
    try:
        origin = np.array(raw, dtype=float)
    except (TypeError, ValueError):
        origin = np.zeros(0)
    if raw is None or origin.shape != (n,) or not np.all(np.isfinite(origin)):
        raise ConfigError(f"{where}.origin: expected the task pose of the program zero, {n} "
                          f"finite values ({', '.join(robot.task_names)}) [m, rad], got {raw!r}")
    return origin


def _required_if(data: dict[str, Any], key: str, where: str, needed: bool,
                 reason: str) -> float | None:
    if key in data:
        return number(data, key, where, positive=True)
    if needed:
        raise ConfigError(f"{where}.{key}: missing ({reason})")
    return None


def actuator_speed_limit(robot: Robot) -> tuple[np.ndarray, str] | None:
    """The actuators' speed ratings, in the unit of q_dot (rad/s or m/s, inf where unrated),
    and where they come from: the robot YAML's ``plant.ratings`` (one mapping or groups),
    whatever its policy (a program is planned within the ratings). None if the robot rates
    no speed.

    Raises:
        ConfigError: The ratings are malformed (as the plant would refuse them).
    """
    return speed_ratings(robot)


class GcodeTrajectory(ReferenceTrajectory):
    """Natural cubic spline through a G-code program, run at constant feed with
    constant-jerk speed changes (module docstring, seed 002 eq 47-54).

    Attributes:
        program: The parsed program.
        config: The mapping and limits.
        points: Task poses of the program zero and of every move, (n + 1, n_task) [m, rad].
        breaks: Centripetal spline breaks u_k (eq 49), (n + 1,).
        piece_length_m: Arc length of each spline piece [m].
        length_m: Arc length of the whole path [m].
        weight: Path-space scale per task coordinate: 1 for x, y, z, rho for angles.
        profile_blocks: Stretches of path at one feed.
        profile: s(t) (eq 51-54).
    """

    def __init__(self, robot: Robot, program: GcodeProgram, config: GcodeConfig) -> None:
        self.robot = robot
        self.program = program
        self.config = config
        names = robot.task_names
        index = {letter: names.index(task) for letter, task in config.axes.items()}
        targets = np.array([m.target for m in program.moves])
        points = np.tile(config.origin, (len(program.moves) + 1, 1))
        for letter, j in index.items():
            points[1:, j] += targets[:, AXES.index(letter)]
        self.points = points
        rho = config.rotary_length_scale_m_per_rad or 1.0
        self.weight = np.array([1.0 if n in TRANSLATION_NAMES else rho for n in names])
        self._check_points()
        chords = np.linalg.norm(np.diff(points, axis=0) * self.weight, axis=1)
        for move, chord in zip(program.moves, chords):
            if not chord > 0.0:
                raise ConfigError(f"{self._line(move.line)}: move: zero-length move (the "
                                  "same point as the one before)")
        self.breaks = np.concatenate([[0.0], np.cumsum(np.sqrt(chords))])
        spline = CubicSpline(self.breaks, points, axis=0, bc_type="natural")
        self._c = np.ascontiguousarray(np.transpose(spline.c, (1, 0, 2)))  # (piece, 4, task)
        self._c1 = self._c[:, :3] * np.array([3.0, 2.0, 1.0])[None, :, None]  # X' coefficients
        self._c2 = self._c[:, :2] * np.array([6.0, 2.0])[None, :, None]  # X'' coefficients
        self._c_both = np.concatenate([self._c, self._c * self.weight], axis=2)  # task, path
        self._build_arc_length()
        self.profile_blocks = self._feed_blocks()
        self.profile = FeedProfile(self.profile_blocks, config.acceleration_max_m_s2,
                                   config.jerk_max_m_s3)
        self.start_time_s = config.start_time_s
        self.duration_s = config.start_time_s + self.profile.duration_s
        self._speed_limit = actuator_speed_limit(robot)

    # -- construction ---------------------------------------------------------------------
    def _line(self, line: int) -> str:
        return f"{self.program.name}:{line}"

    def _check_points(self) -> None:
        """Every programmed point (and the origin) must be reachable."""
        try:
            self.robot.check_workspace(self.points[0])
        except WorkspaceError as error:
            raise WorkspaceError(f"trajectory.origin (the program zero): {error}") from None
        for move, point in zip(self.program.moves, self.points[1:]):
            try:
                self.robot.check_workspace(point)
            except WorkspaceError as error:
                raise WorkspaceError(f"{self._line(move.line)}: move: {error}") from None

    def _speed(self, piece: int, tau: np.ndarray) -> np.ndarray:
        """|Q'(u)| = ds/du at local parameters ``tau`` of ``piece`` (vectorised)."""
        a, b, c = self._c1[piece]
        d = ((a[None, :] * tau[:, None] + b) * tau[:, None] + c) * self.weight
        return np.sqrt(np.einsum("ij,ij->i", d, d))

    def _lengths(self, piece: int, lo: np.ndarray, hi: np.ndarray) -> np.ndarray:
        """integral_lo^hi |Q'| du per sub-interval, 10-point Gauss-Legendre."""
        h = hi - lo
        tau = (lo[:, None] + h[:, None] * _GAUSS_X[None, :]).ravel()
        return (self._speed(piece, tau).reshape(len(lo), -1) @ _GAUSS_W) * h

    def _build_arc_length(self) -> None:
        """Arc length per piece and the s -> u quintic Hermite tables (module doc, step 3)."""
        chords = np.linalg.norm(np.diff(self.points, axis=0) * self.weight, axis=1)
        tol = _RELATIVE_TOL * float(np.sum(chords))
        self._s_nodes: list[float] = []
        self._pieces: list[int] = []
        self._hermite: list[tuple[float, ...]] = []
        lengths = []
        s0 = 0.0
        for piece, span in enumerate(np.diff(self.breaks)):
            if self._minimum_speed(piece, float(span)) < 1e-3 * chords[piece] / span:
                raise ConfigError(
                    f"{self._line(self.program.moves[piece].line)}: move: the spline into this "
                    "point nearly stops (the path reverses on itself); constant feed cannot "
                    "follow it (add a point off the line, so that the path turns)")
            s_local, tables = self._refine(piece, float(span), tol)
            self._s_nodes += [s0 + float(v) for v in s_local[:-1]]
            self._pieces += [piece] * len(tables)
            self._hermite += tables
            lengths.append(float(s_local[-1]))
            s0 += float(s_local[-1])
        self.piece_length_m = np.array(lengths)
        self.length_m = s0

    def _minimum_speed(self, piece: int, span: float) -> float:
        """min |Q'| over the piece: at its ends or where d|Q'|^2/du (a cubic) vanishes."""
        a, b, c = self._c1[piece] * self.weight
        square = np.polynomial.Polynomial(0.0)
        for k in range(len(a)):
            p = np.polynomial.Polynomial((c[k], b[k], a[k]))
            square += p * p
        roots = square.deriv().roots()
        candidates = [0.0, span, *(r.real for r in roots if abs(r.imag) < 1e-12 * span
                                   and 0.0 < r.real < span)]
        return math.sqrt(max(min(square(t) for t in candidates), 0.0))

    def _arc_derivatives(self, piece: int, tau: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """du/ds = 1/|Q'| and d2u/ds2 = -(Q'.Q'') / |Q'|^4 at ``tau``."""
        a, b, c = self._c1[piece]
        e, f = self._c2[piece]
        t = tau[:, None]
        d1 = ((a * t + b) * t + c) * self.weight
        d2 = (e * t + f) * self.weight
        speed = np.sqrt(np.einsum("ij,ij->i", d1, d1))
        return 1.0 / speed, -np.einsum("ij,ij->i", d1, d2) / speed ** 4

    def _refine(self, piece: int, span: float, tol: float
                ) -> tuple[np.ndarray, list[tuple[float, ...]]]:
        """s at the sub-interval nodes of ``piece`` and their Hermite tables, the sub-intervals
        halved until the arc length and the Hermite inverse are both accurate to ``tol``."""
        m = 4
        while True:
            nodes = np.linspace(0.0, span, m + 1)
            middle = 0.5 * (nodes[:-1] + nodes[1:])
            parts = self._lengths(piece, nodes[:-1], nodes[1:])
            left = self._lengths(piece, nodes[:-1], middle)
            right = self._lengths(piece, middle, nodes[1:])
            du, d2u = self._arc_derivatives(piece, nodes)
            tables = [_quintic_hermite(float(parts[j]), float(nodes[j]), float(nodes[j + 1]),
                                       float(du[j]), float(du[j + 1]), float(d2u[j]),
                                       float(d2u[j + 1])) for j in range(m)]
            # position error of the inverse at the midpoints: |du| * |Q'| there
            miss = max(abs(_horner(table, float(left[j])) - float(middle[j]))
                       for j, table in enumerate(tables))
            speed_max = float(np.max(1.0 / du))
            if (float(np.max(np.abs(left + right - parts))) <= tol / m
                    and miss * speed_max <= tol):
                return np.concatenate([[0.0], np.cumsum(parts)]), tables
            if m >= _MAX_SUBINTERVALS:
                raise ConfigError(
                    f"{self._line(self.program.moves[piece].line)}: move: the arc length of the "
                    "spline into this point does not converge")
            m *= 2

    def _feed_blocks(self) -> list[FeedBlock]:
        """Consecutive pieces with the same feed, as FeedProfile blocks."""
        config = self.config
        blocks: list[FeedBlock] = []
        s = 0.0
        for move, length in zip(self.program.moves, self.piece_length_m):
            feed = config.rapid_feed_m_s if move.rapid else move.feed_m_s
            assert feed is not None  # the parser and from_config guarantee it
            if not move.rapid:
                feed *= config.feed_override
            if blocks and blocks[-1].feed_m_s == feed:
                last = blocks[-1]
                blocks[-1] = FeedBlock(last.s_begin_m, s + length, feed, last.where, last.label)
            else:
                label = "rapid_feed_m_s (G0)" if move.rapid else "F"
                blocks.append(FeedBlock(s, s + length, feed, self._line(move.line), label))
            s += length
        return blocks

    # -- sampling -------------------------------------------------------------------------
    def parameter(self, s: float) -> tuple[int, float]:
        """Spline piece and local parameter tau = u - u_piece at arc length s [m]."""
        j = max(bisect.bisect_right(self._s_nodes, s) - 1, 0)
        return self._pieces[j], _horner(self._hermite[j], s - self._s_nodes[j])

    def piece_at(self, t: float) -> int:
        """Index of the move being run at time t [s] (0-based into ``program.moves``)."""
        s = self.profile.state(t - self.start_time_s)[0]
        return self.parameter(s)[0]

    def curve(self, s: float) -> np.ndarray:
        """The spline at arc length s [m]: rows X, dX/du, d2X/du2 (u: the cscvn parameter),
        then the same three in path space (scaled by ``weight``), shape (3, 2 n_task)."""
        piece, tau = self.parameter(s)
        t2 = tau * tau
        powers = np.array(((t2 * tau, t2, tau, 1.0), (3.0 * t2, 2.0 * tau, 1.0, 0.0),
                           (6.0 * tau, 2.0, 0.0, 0.0)))
        return powers @ self._c_both[piece]

    def task_sample(self, t: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """X, X_dot, X_ddot at t [s] (task units), by the chain rule (module doc, step 5)."""
        s, s_dot, s_ddot, _ = self.profile.state(t - self.start_time_s)
        rows = self.curve(s)
        n = len(self.weight)
        X, d1, d2, q1, q2 = rows[0, :n], rows[1, :n], rows[2, :n], rows[1, n:], rows[2, n:]
        speed = math.sqrt(float(q1 @ q1))
        u_dot = s_dot / speed
        u_ddot = (s_ddot - float(q1 @ q2) / speed * u_dot * u_dot) / speed
        return X, d1 * u_dot, d2 * (u_dot * u_dot) + d1 * u_ddot

    def start_pose(self) -> np.ndarray:
        """The origin (program zero), where the robot rests until ``start_time_s``."""
        return self.points[0].copy()

    def sample(self, t: float) -> Reference:
        """Task reference and its joint image at t [s] (a new object)."""
        X, X_dot, X_ddot = self.task_sample(t)
        q, q_dot, q_ddot = self.robot.joint_reference(X, X_dot, X_ddot)
        return Reference(position=q, velocity=q_dot, acceleration=q_ddot,
                         task_position=X, task_velocity=X_dot, task_acceleration=X_ddot)

    def check_reference(self, t: float, reference: Reference) -> None:
        """The strokes (as every trajectory), plus |q_dot| against the actuators' rated speed
        where the robot has one; errors name the G-code line being run."""
        super().check_reference(t, reference)
        if self._speed_limit is None:
            return
        limit, source = self._speed_limit
        fast = np.abs(reference.velocity) > limit
        if np.any(fast):
            i = int(np.argmax(fast))
            raise WorkspaceError(
                f"{self.describe_time(t)}: the feed needs {self.robot.actuator_names[i]} at "
                f"{abs(reference.velocity[i]):.6g}, above its rated speed "
                f"{limit[i]:.6g} ({source}); lower F")

    def describe_time(self, t: float) -> str:
        """The G-code line being run at ``t``, and the time."""
        line = self.program.moves[self.piece_at(t)].line
        return f"{self._line(line)}: reference at t = {t:.6f} s"


def _quintic_hermite(h: float, u0: float, u1: float, d0: float, d1: float, e0: float,
                     e1: float) -> tuple[float, ...]:
    """(1/h, a0 .. a5): u(sigma) = sum a_k (sigma/h)^k, sigma = s - s0 in [0, h], is the
    quintic with u, du/ds, d2u/ds2 equal to (u0, d0, e0) at 0 and (u1, d1, e1) at h."""
    a0, a1, a2 = u0, h * d0, 0.5 * h * h * e0
    D = u1 - a0 - a1 - a2
    D1 = h * d1 - a1 - 2.0 * a2
    D2 = h * h * e1 - 2.0 * a2
    a3 = 10.0 * D - 4.0 * D1 + 0.5 * D2
    a4 = -15.0 * D + 7.0 * D1 - D2
    a5 = 6.0 * D - 3.0 * D1 + 0.5 * D2
    return (1.0 / h, a0, a1, a2, a3, a4, a5)


def _horner(table: tuple[float, ...], sigma: float) -> float:
    """u at sigma = s - s0 from a `_quintic_hermite` table."""
    x = sigma * table[0]
    return table[1] + x * (table[2] + x * (table[3] + x * (table[4] + x * (table[5]
                                                                        + x * table[6]))))


@dataclass
class PathSamples:
    """A G-code reference sampled at the control period over its motion (``pkm path``).

    Attributes:
        t_s: Sample times [s].
        s_m, s_dot_m_s, s_ddot_m_s2, jerk_m_s3: Path length and its derivatives (eq 51-54).
        X, X_dot, X_ddot: Task pose, velocity, acceleration per sample [m, rad, ...].
        q_dot: Actuator velocities per sample [rad/s or m/s].
    """

    t_s: np.ndarray
    s_m: np.ndarray
    s_dot_m_s: np.ndarray
    s_ddot_m_s2: np.ndarray
    jerk_m_s3: np.ndarray
    X: np.ndarray
    X_dot: np.ndarray
    X_ddot: np.ndarray
    q_dot: np.ndarray


def sample_path(trajectory: GcodeTrajectory, period_s: float) -> PathSamples:
    """Every control instant k Ts from the start of the motion to its end."""
    t = np.arange(math.ceil(trajectory.duration_s / period_s) + 1) * period_s
    profile = np.array([trajectory.profile.state(v - trajectory.start_time_s) for v in t])
    references = [trajectory.sample(float(v)) for v in t]
    return PathSamples(
        t, profile[:, 0], profile[:, 1], profile[:, 2], profile[:, 3],
        np.array([r.task_position for r in references]),
        np.array([r.task_velocity for r in references]),
        np.array([r.task_acceleration for r in references]),
        np.array([r.velocity for r in references]))


def path_summary(trajectory: GcodeTrajectory, samples: PathSamples,
                 period_s: float) -> dict[str, Any]:
    """Figures of a sampled G-code reference (all SI, see the README's G-code section).

    ``cruise_spacing_error_m`` is the largest |chord - V Ts| between successive samples that
    are both in a constant-feed phase, the chord measured in path space (eq 47-50).
    """
    names = trajectory.robot.task_names
    linear = [i for i, n in enumerate(names) if n in TRANSLATION_NAMES]
    weight = trajectory.weight
    feeds = sorted({b.feed_m_s for b in trajectory.profile_blocks})
    cruise = (samples.s_ddot_m_s2 == 0.0) & (samples.jerk_m_s3 == 0.0) \
        & (samples.s_dot_m_s > 0.0)
    pairs = cruise[:-1] & cruise[1:]
    chords = np.linalg.norm(np.diff(samples.X, axis=0) * weight, axis=1)
    spacing = np.abs(chords - samples.s_dot_m_s[:-1] * period_s)[pairs]
    summary: dict[str, Any] = {
        "program": trajectory.program.name,
        "points": len(trajectory.program.moves) + 1,
        "length_m": trajectory.length_m,
        "motion_s": trajectory.profile.duration_s,
        "start_time_s": trajectory.start_time_s,
        "end_s": trajectory.duration_s,
        "period_s": period_s,
        "feeds_m_s": feeds,
        "max_path_speed_m_s": float(np.max(samples.s_dot_m_s)),
        "max_path_acceleration_m_s2": float(np.max(np.abs(samples.s_ddot_m_s2))),
        "max_path_jerk_m_s3": float(np.max(np.abs(samples.jerk_m_s3))),
        "acceleration_max_m_s2": trajectory.config.acceleration_max_m_s2,
        "jerk_max_m_s3": trajectory.config.jerk_max_m_s3,
        "max_tool_speed_m_s": float(np.max(np.linalg.norm(samples.X_dot[:, linear], axis=1))),
        "max_tool_acceleration_m_s2": float(np.max(np.linalg.norm(samples.X_ddot[:, linear],
                                                                  axis=1))),
        "cruise_samples": int(np.count_nonzero(cruise)),
        "cruise_spacing_error_m": float(np.max(spacing)) if spacing.size else 0.0,
        "max_actuator_speed": {n: float(v) for n, v in zip(
            trajectory.robot.actuator_names, np.max(np.abs(samples.q_dot), axis=0))},
    }
    limit = actuator_speed_limit(trajectory.robot)
    summary["actuator_speed_limit"] = None if limit is None else {
        "values": [float(v) for v in limit[0]], "source": limit[1]}
    return summary


def path_figure(trajectory: GcodeTrajectory, samples: PathSamples, path: Path,
                title: str) -> None:
    """The resampled path with the G-code points; path speed, acceleration and jerk over time
    against their limits; the task coordinates and the actuator speeds over time."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    names = trajectory.robot.task_names
    linear = [i for i, n in enumerate(names) if n in TRANSLATION_NAMES]
    rotary = [i for i, n in enumerate(names) if n not in TRANSLATION_NAMES]
    config, t = trajectory.config, samples.t_s
    point_times = np.interp(np.concatenate([[0.0], np.cumsum(trajectory.piece_length_m)]),
                            samples.s_m, t)
    fig = plt.figure(figsize=(16, 9))
    origin = trajectory.points[0]
    if len(linear) >= 3:
        ax = fig.add_subplot(2, 3, 1, projection="3d")
        i, j, k = linear[:3]
        ax.plot(*((samples.X[:, n] - origin[n]) * 1e3 for n in (i, j, k)), lw=1.0,
                label="resampled path")
        ax.scatter(*((trajectory.points[:, n] - origin[n]) * 1e3 for n in (i, j, k)),
                   color="C3", s=18, label="G-code points")
        ax.set(xlabel=f"{names[i]} [mm]", ylabel=f"{names[j]} [mm]", zlabel=f"{names[k]} [mm]")
    else:
        ax = fig.add_subplot(2, 3, 1)
        i, j = (linear + linear)[:2] if linear else (0, 0)
        ax.plot((samples.X[:, i] - origin[i]) * 1e3, (samples.X[:, j] - origin[j]) * 1e3,
                lw=1.0, label="resampled path")
        ax.plot((trajectory.points[:, i] - origin[i]) * 1e3,
                (trajectory.points[:, j] - origin[j]) * 1e3, "o", color="C3", ms=4,
                label="G-code points")
        ax.set(xlabel=f"{names[i]} [mm]", ylabel=f"{names[j]} [mm]", aspect="equal")
    ax.set_title("path from the origin (program zero)")
    ax.legend(fontsize=8)
    ax = fig.add_subplot(2, 3, 2)
    for n in linear:
        ax.plot(t, (samples.X[:, n] - origin[n]) * 1e3, label=f"{names[n]} [mm]")
    for n in rotary:
        ax.plot(t, np.rad2deg(samples.X[:, n] - origin[n]), "--", label=f"{names[n]} [deg]")
    ax.plot(point_times, np.zeros_like(point_times), "|", color="C3", ms=10,
            label="G-code points")
    ax.set(title="task coordinates from the origin", xlabel="t [s]")
    ax.legend(fontsize=8)
    ax = fig.add_subplot(2, 3, 3)
    ax.plot(t, samples.s_dot_m_s * 1e3, label="path speed ds/dt")
    ax.plot(t, np.linalg.norm(samples.X_dot[:, linear], axis=1) * 1e3, ":",
            label="tool speed |v_xyz|")
    for feed in sorted({b.feed_m_s for b in trajectory.profile_blocks}):
        ax.axhline(feed * 1e3, color="grey", lw=0.8, ls="--")
    ax.set(title="speed (feed levels dashed)", xlabel="t [s]", ylabel="[mm/s]")
    ax.legend(fontsize=8)
    ax = fig.add_subplot(2, 3, 4)
    ax.plot(t, samples.s_ddot_m_s2, label="path d2s/dt2")
    ax.plot(t, np.linalg.norm(samples.X_ddot[:, linear], axis=1), ":",
            label="tool |a_xyz| (with normal)")
    for sign in (1.0, -1.0):
        ax.axhline(sign * config.acceleration_max_m_s2, color="k", lw=0.8, ls="--")
    ax.set(title="acceleration (+-acceleration_max dashed)", xlabel="t [s]",
           ylabel="[m/s^2]")
    ax.legend(fontsize=8)
    ax = fig.add_subplot(2, 3, 5)
    ax.plot(t, samples.jerk_m_s3, drawstyle="steps-post")
    for sign in (1.0, -1.0):
        ax.axhline(sign * config.jerk_max_m_s3, color="k", lw=0.8, ls="--")
    ax.set(title="path jerk d3s/dt3 (eq 51; +-jerk_max dashed)", xlabel="t [s]",
           ylabel="[m/s^3]")
    ax = fig.add_subplot(2, 3, 6)
    limit = actuator_speed_limit(trajectory.robot)
    scale = 100.0 / limit[0] if limit is not None else np.ones(trajectory.robot.n_actuators)
    for n, name in enumerate(trajectory.robot.actuator_names):
        ax.plot(t, np.abs(samples.q_dot[:, n]) * scale[n], label=name)
    ax.set(title="actuator speed |q_dot|" + (f" ({limit[1]} = 100 %)" if limit else ""),
           xlabel="t [s]", ylabel="[% of the limit]" if limit else "[rad/s or m/s]")
    ax.legend(fontsize=8)
    save_figure(fig, path, title)
