"""The plant's fallback when its controller fails: a command watchdog and the robot's safe
action, stated in the robot YAML's ``safe_action`` section.

`CommandWatchdog` trips when no fresh command has arrived for ``watchdog_timeout``, or a
command is non-finite or outside the actuators' range, and stays tripped; from then on the
plant takes its command from `SafeAction` to the end of the run. The safe action uses what
a drive has, the encoder reading and the robot's own model, never the plant's truth.

    safe_action:
      kind: hold_position | zero_command
      reason: why this action is safe for this robot (text)
      watchdog_timeout: {value, unit: s, source}
      gravity_compensation: true | false          # hold_position only (default false)
      gains:                                      # hold_position only: one mapping, or
        kp: {value, unit: N/m | N*m/rad, source}  # groups [{actuators: [...], kp, kd}]
        kd: {value, unit: N*s/m | N*m*s/rad, source}
        velocity_filter_tau: {value, unit: s, source}   # optional, default 0 (none)

Laws, per actuator, at sample t_k with the encoder position q_k:
    zero_command:   u = 0                      (0 N, 0 N*m or 0 V)
    hold_position:  u = sat(G(q_h) + Kp (q_h - q_k) - Kd v_k)
        q_h   the encoder position latched at the trip
        G     the robot model's gravity term (0 without gravity_compensation)
        v_k   the drive's velocity if it reports one, else (q_k - q_k-1) / (t_k - t_k-1);
              with tau > 0 low-passed exactly for a held input:
              v_k <- v_k-1 + (1 - exp(-(t_k - t_k-1) / tau)) (v_k - v_k-1)
        sat   clip to the actuators' limits (effort_limit)
Gravity is compensated at the latched position q_h, not at q_k: PD plus this constant term
holds q_h asymptotically when Kp exceeds the gravity stiffness |dG/dq| (PD with desired
gravity compensation, Tomei, IEEE Trans. Robot. Autom. 1991), costs one forward kinematics
per trip instead of one per sample, and sends no encoder quantisation through the model.
hold_position needs an effort command: on a voltage-driven robot the gains would act through
the motor's electrics, which this law does not model.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

from pkm_ros.core.config import check_keys, physical, physical_per_joint
from pkm_ros.core.errors import ConfigError, PkmError
from pkm_ros.core.plant.actuators import ACTUATOR_TYPES
from pkm_ros.core.plant.assembly import actuator_groups_of
from pkm_ros.core.plant.dc_motor import dc_motor_from_mapping
from pkm_ros.core.robots.base import Robot
from pkm_ros.core.types import Measurement

KINDS = ("hold_position", "zero_command")
SAFE_ACTION_KEYS = ("kind", "reason", "watchdog_timeout", "gravity_compensation", "gains")
GAIN_KEYS = ("kp", "kd", "velocity_filter_tau")
# actuator coordinate unit -> (kp unit, kd unit)
GAIN_UNITS = {"m": ("N/m", "N*s/m"), "rad": ("N*m/rad", "N*m*s/rad")}


@dataclass(frozen=True, eq=False)
class SafeActionConfig:
    """A robot's safe action and watchdog, read once from its YAML ``safe_action``.

    Attributes:
        kind: ``hold_position`` or ``zero_command``.
        reason: Why this action is safe for the robot (its source text).
        watchdog_timeout_s: Longest age of the applied command before the watchdog trips [s].
        kp: Stiffness per actuator [N/m or N*m/rad] (zeros for zero_command).
        kd: Damping per actuator [N*s/m or N*m*s/rad] (zeros for zero_command).
        velocity_filter_tau_s: Velocity low-pass time constant per actuator [s] (0: none).
        gravity_compensation: Add the robot model's gravity term at the latched position.
    """

    kind: str
    reason: str
    watchdog_timeout_s: float
    kp: np.ndarray
    kd: np.ndarray
    velocity_filter_tau_s: np.ndarray
    gravity_compensation: bool = False

    def __post_init__(self) -> None:
        if self.kind not in KINDS:
            raise ConfigError(f"safe_action.kind: expected one of {', '.join(KINDS)}, got "
                              f"{self.kind!r}")
        if not self.reason.strip():
            raise ConfigError("safe_action.reason: say why the action is safe for the robot")
        if not (math.isfinite(self.watchdog_timeout_s) and self.watchdog_timeout_s > 0.0):
            raise ConfigError(f"safe_action.watchdog_timeout: must be finite and > 0 s, got "
                              f"{self.watchdog_timeout_s}")
        arrays = {"kp": self.kp, "kd": self.kd, "velocity_filter_tau": self.velocity_filter_tau_s}
        for key, values in arrays.items():
            if values.shape != self.kp.shape or not np.all(np.isfinite(values)) or \
                    np.any(values < 0.0):
                raise ConfigError(f"safe_action.gains.{key}: expected {self.kp.size} finite "
                                  f"values >= 0, got {values}")
        if self.kind == "zero_command" and (np.any(self.kp) or np.any(self.kd) or
                                            self.gravity_compensation):
            raise ConfigError("safe_action: zero_command takes no gains and no gravity "
                              "compensation")
        if self.kind == "hold_position" and not np.all(self.kp > 0.0):
            raise ConfigError(f"safe_action.gains.kp: hold_position needs kp > 0 on every "
                              f"actuator, got {self.kp}")


def safe_action_from_mapping(data: Any, where: str, robot: Robot) -> SafeActionConfig:
    """Read a robot YAML's ``safe_action`` section (module docstring) for ``robot``.

    Raises:
        ConfigError: An unknown key, a physical value without its unit or source, gains of the
            wrong unit or missing for hold_position, gravity compensation the robot's model
            cannot give, or hold_position on a robot not commanded in effort.
    """
    if not isinstance(data, dict):
        raise ConfigError(f"{where}: expected a mapping")
    check_keys(data, SAFE_ACTION_KEYS, where)
    kind = data.get("kind")
    if kind not in KINDS:
        raise ConfigError(f"{where}.kind: expected one of {', '.join(KINDS)}, got {kind!r}")
    reason = data.get("reason")
    if not isinstance(reason, str) or not reason.strip():
        raise ConfigError(f"{where}.reason: say why the action is safe for the robot")
    timeout_s = physical(data, "watchdog_timeout", "s", where, positive=True)
    compensate = data.get("gravity_compensation", False)
    if not isinstance(compensate, bool):
        raise ConfigError(f"{where}.gravity_compensation: expected true or false, got "
                          f"{compensate!r}")
    n = robot.n_actuators
    kp, kd, tau = np.zeros(n), np.zeros(n), np.zeros(n)
    if kind == "zero_command":
        for key in ("gains", "gravity_compensation"):
            if key in data:
                raise ConfigError(f"{where}.{key}: zero_command takes none")
    else:
        if robot.command_kind != "effort":
            raise ConfigError(f"{where}.kind: hold_position needs an effort command, "
                              f"{robot.name} is commanded in {robot.command_kind}")
        if "gains" not in data:
            raise ConfigError(f"{where}.gains: missing (hold_position needs kp and kd)")
        for entry, here, indices in actuator_groups_of(data["gains"], f"{where}.gains",
                                                       robot.actuator_names):
            check_keys(entry, GAIN_KEYS, here)
            units = {robot.actuator_units[i] for i in indices}
            if len(units) != 1:
                raise ConfigError(f"{here}: one gains group per unit, got {sorted(units)} "
                                  "(list groups with their actuators)")
            kp_unit, kd_unit = GAIN_UNITS[units.pop()]
            kp[indices] = physical_per_joint(entry, "kp", kp_unit, here, indices.size)
            kd[indices] = physical_per_joint(entry, "kd", kd_unit, here, indices.size)
            tau[indices] = physical_per_joint(entry, "velocity_filter_tau", "s", here,
                                              indices.size, default=0.0)
        if compensate and gravity_term(robot) is None:
            raise ConfigError(f"{where}.gravity_compensation: {robot.name}'s model has no "
                              "gravity term")
    return SafeActionConfig(kind, reason, timeout_s, kp, kd, tau, compensate)


def gravity_term(robot: Robot) -> Callable[[np.ndarray], np.ndarray] | None:
    """G(q): the actuator effort with which the robot's own (paper) model holds it at rest at
    actuator position q [N or N*m], or None if that model has no gravity term (the planar
    stage lies in a horizontal plane; the Stewart model gives leg forces, not its voltages).

    VELOCE: G(q) of seed 004 eq 3. H-4: eq 1 at rest, J_m^-T (G_x + J_m^T G_a), and 0 on the
    table, which seed 003 leaves without a model. ARROW: eq 22 at rest, the minimum-norm
    slider forces J_m (J_m^T J_m)^-1 (-m_P g), and 0 on the turntable (eq 24: springs cancel
    its gravity).
    """
    from pkm_ros.core.robots.arrow import Arrow
    from pkm_ros.core.robots.h4 import H4
    from pkm_ros.core.robots.veloce import Veloce

    if isinstance(robot, Veloce):
        return robot.gravity
    if isinstance(robot, H4):
        def h4_gravity(q: np.ndarray) -> np.ndarray:
            X = robot.fk(q)
            return np.append(robot.inverse_dynamics_task(X, np.zeros(5), np.zeros(5)), 0.0)
        return h4_gravity
    if isinstance(robot, Arrow):
        def arrow_gravity(q: np.ndarray) -> np.ndarray:
            return robot.inverse_dynamics_task(robot.fk(q), np.zeros(5), np.zeros(5))
        return arrow_gravity
    return None


def command_limits(robot: Robot) -> tuple[np.ndarray, np.ndarray]:
    """The command range the actuators of the robot's ``plant.actuators`` accept: +-effort_limit
    [N or N*m] for an effort source, +-supply_voltage [V] for a DC motor's drive.

    Raises:
        ConfigError: A malformed actuator section (its own readers' messages).
    """
    where = f"{robot.name}.plant.actuators"
    if "actuators" not in robot.plant_section:
        raise ConfigError(f"{where}: missing")
    upper = np.empty(robot.n_actuators)
    for entry, here, indices in actuator_groups_of(robot.plant_section["actuators"], where,
                                                   robot.actuator_names):
        kind = entry.get("type")
        if kind not in ACTUATOR_TYPES:
            raise ConfigError(f"{here}.type: expected one of {', '.join(ACTUATOR_TYPES)}, got "
                              f"{kind!r}")
        if kind == "dc_motor_ball_screw":
            upper[indices] = dc_motor_from_mapping(entry, here).supply_voltage_v
        else:
            upper[indices] = physical_per_joint(entry, "effort_limit", ACTUATOR_TYPES[kind][2],
                                                here, indices.size)
    return -upper, upper


class CommandWatchdog:
    """Trips on the first bad command and stays tripped.

    A command is bad if any entry is non-finite, if it lies outside [lower, upper], or if it
    is older than ``timeout_s`` (no fresh command since; a NaN age counts as stale). The
    controllers saturate at the actuators' limits, so a command at the limit is in range.

    Attributes:
        timeout_s: Longest accepted command age [s].
        lower: Lowest accepted command per actuator [N, N*m or V].
        upper: Highest accepted command per actuator [N, N*m or V].
        reason: Why it tripped ("" while not tripped).
        tripped_at_s: Time of the trip [s] (None while not tripped).
    """

    def __init__(self, timeout_s: float, lower: np.ndarray, upper: np.ndarray,
                 names: Sequence[str] | None = None, units: Sequence[str] | None = None) -> None:
        """Args:
            timeout_s: Longest accepted command age [s], finite and > 0.
            lower: Lowest accepted command per actuator; -inf for none.
            upper: Highest accepted command per actuator, > lower; +inf for none.
            names: Actuator names for the messages (default ``u0``, ``u1``, ...).
            units: Command unit per actuator for the messages (default none).

        Raises:
            ConfigError: A timeout <= 0 or not finite, limits of different lengths, NaN, or
                not lower < upper.
        """
        if not (math.isfinite(timeout_s) and timeout_s > 0.0):
            raise ConfigError(f"watchdog timeout must be finite and > 0 s, got {timeout_s}")
        lower = np.atleast_1d(np.asarray(lower, dtype=float))
        upper = np.atleast_1d(np.asarray(upper, dtype=float))
        if lower.shape != upper.shape or lower.ndim != 1:
            raise ConfigError(f"watchdog limits: lower and upper differ in shape "
                              f"({lower.shape} and {upper.shape})")
        if not np.all(lower < upper):  # also refuses NaN
            raise ConfigError(f"watchdog limits: need lower < upper on every actuator, got "
                              f"lower {lower}, upper {upper}")
        n = lower.size
        self.timeout_s = float(timeout_s)
        self.lower, self.upper = lower, upper
        self._names = tuple(names) if names is not None else tuple(f"u{i}" for i in range(n))
        self._units = tuple(f" {u}" for u in units) if units is not None else ("",) * n
        if len(self._names) != n or len(self._units) != n:
            raise ConfigError(f"watchdog: {n} limits but {len(self._names)} names and "
                              f"{len(self._units)} units")
        self.reason = ""
        self.tripped_at_s: float | None = None

    @classmethod
    def for_robot(cls, robot: Robot, timeout_s: float | None = None,
                  check_range: bool = True) -> CommandWatchdog:
        """The watchdog of the robot's ``safe_action`` on its actuators' command range.

        Args:
            robot: The robot.
            timeout_s: Longest accepted command age [s]; None: the robot YAML's.
            check_range: Trip on a command outside the actuators' range; False for a plant
                whose drives clip such a command (the nodes' plant, as in lockstep).

        Raises:
            ConfigError: The robot YAML has no ``safe_action`` section, or a bad timeout.
        """
        config = _robot_config(robot)
        lower, upper = command_limits(robot)
        if not check_range:
            lower, upper = np.full(lower.size, -np.inf), np.full(upper.size, np.inf)
        return cls(config.watchdog_timeout_s if timeout_s is None else timeout_s, lower, upper,
                   robot.actuator_names, robot.command_units)

    @property
    def tripped(self) -> bool:
        """True from the first bad command on."""
        return self.tripped_at_s is not None

    def reset(self) -> None:
        """Untrip, for a new run."""
        self.reason = ""
        self.tripped_at_s = None

    def check(self, t_s: float, command: np.ndarray, command_age_s: float) -> str:
        """Why the command may not be applied at ``t_s``, or "" if it may; once tripped, the
        first reason on every later call.

        Args:
            t_s: Present time [s].
            command: The command the plant would apply [N, N*m or V].
            command_age_s: Time since that command was produced [s].
        """
        if self.tripped:
            return self.reason
        reason = self._problem(np.asarray(command, dtype=float), command_age_s)
        if reason:
            self.reason = f"t = {t_s:.6f} s: {reason}"
            self.tripped_at_s = float(t_s)
        return self.reason

    def _problem(self, command: np.ndarray, age_s: float) -> str:
        if command.shape != self.lower.shape:
            return f"command has shape {command.shape}, expected {self.lower.shape}"
        finite = np.isfinite(command)
        if not np.all(finite):
            i = int(np.argmin(finite))
            return f"non-finite command {self._names[i]} = {command[i]}"
        outside = (command < self.lower) | (command > self.upper)
        if np.any(outside):
            i = int(np.argmax(outside))
            unit = self._units[i]
            return (f"command {self._names[i]} = {command[i]:.6g}{unit} out of range "
                    f"[{self.lower[i]:.6g}, {self.upper[i]:.6g}]{unit}")
        if not age_s <= self.timeout_s:
            return (f"stale command: no fresh command for {age_s:.6g} s (timeout "
                    f"{self.timeout_s:.6g} s)")
        return ""


@dataclass
class _Latch:
    """What the hold keeps from the trip on: the position, the model's gravity term there,
    the last sample and the velocity estimate."""

    position: np.ndarray  # q_h [m or rad]
    gravity: np.ndarray  # G(q_h) [N or N*m]
    previous: np.ndarray  # q_k-1 [m or rad]
    previous_t_s: float  # t_k-1 [s]
    velocity: np.ndarray  # v_k-1 [m/s or rad/s]


class SafeAction:
    """The command the plant applies once its watchdog has tripped (module docstring)."""

    def __init__(self, robot: Robot, config: SafeActionConfig | None = None) -> None:
        """Args:
            robot: The robot (its actuator limits, its model's gravity term).
            config: The action; default the robot's own (``robot.safe_action``).

        Raises:
            ConfigError: No config and no ``safe_action`` in the robot YAML, a config for
                another number of actuators, or gravity compensation without a model term.
        """
        self.config = config if config is not None else _robot_config(robot)
        n = robot.n_actuators
        if self.config.kp.size != n:
            raise ConfigError(f"safe_action: {self.config.kp.size} gains for {robot.name}'s "
                              f"{n} actuators")
        self.lower, self.upper = command_limits(robot)
        self._gravity = gravity_term(robot) if self.config.gravity_compensation else None
        if self.config.gravity_compensation and self._gravity is None:
            raise ConfigError(f"safe_action.gravity_compensation: {robot.name}'s model has no "
                              "gravity term")
        self._latch: _Latch | None = None
        self._u = np.zeros(n)
        self._filtered = self.config.velocity_filter_tau_s > 0.0
        self._tau_s = self.config.velocity_filter_tau_s[self._filtered]
        self._blend = np.ones(n)  # 1: the unfiltered actuators take the raw estimate

    @property
    def gravity_feedforward(self) -> np.ndarray | None:
        """G(q_h) [N or N*m] added to every hold command (None before `reset`)."""
        return None if self._latch is None else self._latch.gravity.copy()

    def reset(self, t_s: float, measurement: Measurement) -> None:
        """Latch the hold at the trip: q_h = the encoder position at ``t_s`` and G(q_h).

        Raises:
            PkmError: A non-finite encoder position (nothing safe to hold), or the model's
                forward kinematics failing at it (WorkspaceError).
        """
        q = np.array(measurement.position, dtype=float)
        if not np.all(np.isfinite(q)):
            raise PkmError(f"safe action: cannot latch the non-finite encoder position {q}")
        gravity = self._gravity(q) if self._gravity is not None else np.zeros(q.size)
        self._latch = _Latch(q, np.asarray(gravity, dtype=float), q.copy(), float(t_s),
                             np.zeros(q.size))

    def command(self, t_s: float, measurement: Measurement) -> np.ndarray:
        """The actuator command for [t_s, next sample) [N, N*m or V] (a view reused every call).

        Raises:
            PkmError: hold_position called before `reset` latched the hold (zero_command
                needs no latch).
        """
        if self.config.kind == "zero_command":
            self._u[:] = 0.0
            return self._u
        latch = self._latch
        if latch is None:
            raise PkmError("safe action: reset(t_s, measurement) must latch the hold first")
        c = self.config
        q = measurement.position
        dt_s = t_s - latch.previous_t_s
        if dt_s > 0.0:  # a repeated sample keeps the last estimate
            raw = measurement.velocity if measurement.velocity is not None else \
                (q - latch.previous) / dt_s
            self._blend[self._filtered] = -np.expm1(-dt_s / self._tau_s)
            latch.velocity += self._blend * (raw - latch.velocity)
            np.copyto(latch.previous, q)
            latch.previous_t_s = float(t_s)
        np.subtract(latch.position, q, out=self._u)
        self._u *= c.kp
        self._u -= c.kd * latch.velocity
        self._u += latch.gravity
        np.clip(self._u, self.lower, self.upper, out=self._u)
        return self._u


def _robot_config(robot: Robot) -> SafeActionConfig:
    if robot.safe_action is None:
        raise ConfigError(f"{robot.name}: the robot YAML has no safe_action section")
    return robot.safe_action
