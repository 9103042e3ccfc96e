"""PID with computed feedforward, regularised against actuation redundancy, of seed 002
(ARROW), eq 35-46, with back-calculation anti-windup.

Per redundancy group g of the robot (ARROW: the parallel module's six sliders, and the two
turntable motors, each "individually" as eq 46 says), with J_g the group's rows of J_m at the
desired pose X_d (their non-zero columns) and R_m = J_g J_g^+ (eq 38, 41: the orthogonal
projector onto C(J_g), evaluated as Q Q^T from a QR factorisation):
    e(k)      = q_d(k) - q(k)                       (encoder positions, this controller's)
    e_Reg(k)  = R_m e(k)                                                            (38)
    G_I(k)    = R_m (G_I(k-1) + K_I Ts (e_Reg(k) + K_AWP (G_sat(k-1) - G(k-1))))  (43-45)
    G(k)      = R_m (K_P e(k) + G_I(k) + K_D (e(k) - e(k-1)) / Ts) + G_ff(k)         (46)
    G_sat(k)  = clip(G(k), lower, upper)                 (the command sent)
    G_ff      = the robot's inverse dynamic model on the analytic desired motion
                (X_d, X_dot_d, X_ddot_d): eq 22 for the module, (I_T/2, -I_T/2) theta_x_ddot_d
                for the turntable (eq 24; eq 46 prints theta_xd, a typo for its second
                derivative).
The anti-windup sign: eq 45 as extracted reads ``- K_AWP Delta``, Delta = G_sat - G, which
would drive the integral further into saturation; back-calculation (its ref [7]) feeds the
excess back with the sign used here, as our ``pid`` (the R_m = I case) does. Delta is taken on
the whole command (feedforward included), since the saturation acts on it.

Per-step back-calculation gain: with seed 002 Table 2, K_I Ts K_AWP = 20425584.8 x 2e-4 x
0.00166 = 6.78 on the module (4.5e-5 on the turntable): one saturated step pulls the integral
back by 6.8 times the excess, i.e. past the limit by 5.8 times it (the discrete loop's bound
for no overshoot is 1, for stability 2). The gains are used as printed; the comparison
reports what they do.

Internal states (published each step, per group g; N for the module, N*m for the turntable):
    <g>_integral_null: ||(I - R_m) G_I||, zero by construction when regularised
    <g>_integral_range: ||R_m G_I||
    <g>_command_null: ||(I - R_m) G_sat||, the part of the sent command in the null space of
        J_m^T at the desired pose (the controller's view; the metric set evaluates it at the
        plant's true pose)
`pid_noreg` is this law with R_m = I (the states still measured with R_m).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any, ClassVar

import numpy as np

from pkm_ros.core.controllers.base import (
    OUTPUT_LIMIT_KEYS,
    Controller,
    ControllerInputError,
    limits_to_mapping,
    output_limits,
    per_joint,
)
from pkm_ros.core.errors import ConfigError, GainError
from pkm_ros.core.robots.base import Robot
from pkm_ros.core.types import Measurement, Reference

RANK_TOL = 1e-9  # |R_qr diagonal| below this (relative) is a singular J_m


@dataclass(frozen=True)
class PidffConfig:
    """Gains and limits, one value per actuator of this controller.

    Attributes:
        kp: K_P [N/m or N*m/rad].
        ki: K_I [N/(m*s) or N*m/(rad*s)].
        kd: K_D [N*s/m or N*m*s/rad].
        k_awp: K_AWP, back-calculation gain [m/N or rad/(N*m)].
        output_lower: Lowest command [N or N*m] (the actuators' saturation).
        output_upper: Highest command [N or N*m].
        feedforward: Add G_ff (eq 22, 24) on the desired motion.
    """

    kp: np.ndarray
    ki: np.ndarray
    kd: np.ndarray
    k_awp: np.ndarray
    output_lower: np.ndarray
    output_upper: np.ndarray
    feedforward: bool = True


@dataclass(frozen=True)
class Group:
    """One redundancy group inside this controller's actuators.

    Attributes:
        name: Group name (e.g. ``module``).
        local: Positions of its actuators in this controller's vector.
        rows: Their rows in the full robot's J_m.
        columns: The task columns its rows can be non-zero in.
    """

    name: str
    local: np.ndarray
    rows: np.ndarray
    columns: np.ndarray


def robot_view(robot: Robot) -> tuple[Robot, np.ndarray]:
    """(full robot, this controller's actuator indices in it): a ``RobotSubset`` view gives
    ``.full`` and ``.indices``; a whole robot is its own full robot."""
    full = getattr(robot, "full", robot)
    indices = np.asarray(getattr(robot, "indices", np.arange(robot.n_actuators)), dtype=int)
    return full, indices


def redundancy_groups(robot: Robot, where: str) -> list[Group]:
    """The robot's redundancy groups among this controller's actuators (``redundancy_groups``
    of the full robot: name -> actuator names; without it, all its actuators form one group).

    Raises:
        ConfigError: The controller holds part of a group (its null space is not defined by
            a subset of its rows), or the full robot has no task-space J_m.
    """
    full, indices = robot_view(robot)
    if not hasattr(full, "inverse_jacobian") or not hasattr(full, "home_pose"):
        raise ConfigError(f"{where}: robot '{full.name}' has no inverse Jacobian to regularise "
                          "with")
    names = full.actuator_names
    mine = [names[i] for i in indices]
    declared = getattr(full, "redundancy_groups", {"all": tuple(mine)})
    J = full.inverse_jacobian(full.home_pose)
    groups = []
    for name, members in declared.items():
        inside = [m for m in members if m in mine]
        if not inside:
            continue
        if len(inside) != len(members):
            raise ConfigError(f"{where}: the controller holds {', '.join(inside)} of group "
                              f"'{name}' ({', '.join(members)}); a redundancy group is "
                              "regularised whole")
        rows = np.array([names.index(m) for m in members])
        columns = np.flatnonzero(np.any(J[rows] != 0.0, axis=0))
        groups.append(Group(name, np.array([mine.index(m) for m in members]), rows, columns))
    covered = sorted(i for g in groups for i in g.local.tolist())
    if covered != list(range(len(mine))):
        missing = [mine[i] for i in range(len(mine)) if i not in covered]
        raise ConfigError(f"{where}: actuators {', '.join(missing)} are in no redundancy group")
    return groups


class PidffController(Controller[PidffConfig]):
    """Regularised PID + computed feedforward (eq 35-46) on one or more redundancy groups."""

    scheme = "pidff"
    gain_keys = ("kp", "ki", "kd", "k_awp", *OUTPUT_LIMIT_KEYS, "feedforward")
    uses_task_reference = True
    drives_subsets = True  # each redundancy group is regularised on its own (eq 46)
    regularised: ClassVar[bool] = True

    def __init__(self, robot: Robot, config: PidffConfig, period_s: float) -> None:
        self._full, self._indices = robot_view(robot)
        self.groups = redundancy_groups(robot, f"{self.scheme}.gains")
        n = robot.n_actuators
        self._integral = np.zeros(n)
        self._previous_error = np.zeros(n)
        self._excess = np.zeros(n)
        self._bases: list[np.ndarray] = [np.zeros((g.local.size, g.columns.size))
                                         for g in self.groups]
        self._state = np.zeros(3 * len(self.groups))
        self._primed = False
        super().__init__(robot, config, period_s)

    @classmethod
    def config_from_mapping(cls, data: dict[str, Any], where: str, robot: Robot) -> PidffConfig:
        cls.check_gain_keys(data, where)
        n = robot.n_actuators
        lower, upper = output_limits(data, where, n)
        feedforward = data.get("feedforward", True)
        if not isinstance(feedforward, bool):
            raise ConfigError(f"{where}.feedforward: expected true or false, got {feedforward!r}")
        full, _ = robot_view(robot)
        if feedforward and not hasattr(full, "inverse_dynamics_task"):
            raise ConfigError(f"{where}.feedforward: robot '{full.name}' has no task-space "
                              "inverse dynamic model")
        config = PidffConfig(
            kp=per_joint(data, "kp", where, n), ki=per_joint(data, "ki", where, n),
            kd=per_joint(data, "kd", where, n), k_awp=per_joint(data, "k_awp", where, n),
            output_lower=lower, output_upper=upper, feedforward=feedforward)
        if np.any(config.kp == 0.0):
            raise GainError(f"{where}.kp: must be > 0 on every actuator (the loop would not "
                            "hold position)")
        return config

    @staticmethod
    def config_to_mapping(config: PidffConfig) -> dict[str, Any]:
        return {"kp": config.kp.tolist(), "ki": config.ki.tolist(), "kd": config.kd.tolist(),
                "k_awp": config.k_awp.tolist(),
                **limits_to_mapping(config.output_lower, config.output_upper),
                "feedforward": config.feedforward}

    def reset(self) -> None:
        super().reset()
        self._integral[:] = 0.0
        self._previous_error[:] = 0.0
        self._excess[:] = 0.0
        self._state[:] = 0.0
        self._primed = False

    def internal_state_names(self) -> tuple[str, ...]:
        """Per group: ``<g>_integral_null``, ``<g>_integral_range``, ``<g>_command_null``."""
        return tuple(f"{g.name}_{what}" for g in self.groups
                     for what in ("integral_null", "integral_range", "command_null"))

    def internal_state(self) -> np.ndarray:
        """The norms of `internal_state_names` after the last update [N or N*m]."""
        return self._state

    def _update_bases(self, X: np.ndarray) -> None:
        """Orthonormal bases of C(J_g) at the desired pose X."""
        J = self._full.inverse_jacobian(X)
        for k, g in enumerate(self.groups):
            block = J[np.ix_(g.rows, g.columns)]
            basis, triangle = np.linalg.qr(block)
            diagonal = np.abs(np.diag(triangle))
            if np.min(diagonal) <= RANK_TOL * max(float(np.max(diagonal)), 1.0):
                raise ControllerInputError(f"J_m of group '{g.name}' is singular at the desired "
                                           f"pose {np.array2string(X, precision=6)}")
            self._bases[k] = basis

    def _project(self, v: np.ndarray) -> np.ndarray:
        """R_m v, group by group."""
        out = np.empty_like(v)
        for g, basis in zip(self.groups, self._bases):
            part = v[g.local]
            out[g.local] = basis @ (basis.T @ part)
        return out

    def update(self, t: float, measurement: Measurement, reference: Reference) -> np.ndarray:
        """Saturated command for time t [s] (eq 38, 43-46)."""
        X_d = reference.task_position
        if X_d.size == 0 or not (np.all(np.isfinite(X_d))
                                 and np.all(np.isfinite(reference.task_velocity))
                                 and np.all(np.isfinite(reference.task_acceleration))):
            raise ControllerInputError(f"{self.scheme} needs a finite task reference "
                                       "(reference.task_*)")
        dt = self._step_period(t, measurement, reference)
        c = self.config
        self._update_bases(X_d)
        regularise = self._project if self.regularised else _identity
        error = reference.position - measurement.position
        step = c.ki * dt * (regularise(error) + c.k_awp * self._excess)
        self._integral[:] = regularise(self._integral + step)
        derivative = (error - self._previous_error) / dt if self._primed else 0.0 * error
        self._primed = True
        self._previous_error[:] = error
        raw = regularise(c.kp * error + self._integral + c.kd * derivative)
        if c.feedforward:
            raw += self._full.inverse_dynamics_task(X_d, reference.task_velocity,
                                                    reference.task_acceleration)[self._indices]
        np.clip(raw, c.output_lower, c.output_upper, out=self._u)
        np.subtract(self._u, raw, out=self._excess)
        self._record_state()
        return self._u

    def _record_state(self) -> None:
        range_integral = self._project(self._integral)
        range_command = self._project(self._u)
        for k, g in enumerate(self.groups):
            i = g.local
            self._state[3 * k] = float(np.linalg.norm(self._integral[i] - range_integral[i]))
            self._state[3 * k + 1] = float(np.linalg.norm(range_integral[i]))
            self._state[3 * k + 2] = float(np.linalg.norm(self._u[i] - range_command[i]))


def _identity(v: np.ndarray) -> np.ndarray:
    return v


CONTROLLER = PidffController
