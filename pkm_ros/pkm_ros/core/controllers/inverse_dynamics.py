"""Operational-space inverse dynamics (resolved acceleration) control of seed 003, eq 1-8, on
the H-4, with the seed's Coulomb friction feed-forward and a PD on the rotary table.

    a = x_ddot_d + K_D (x_dot_d - x_dot_e) + K_P (x_d - x_e)                          (7)
    nu = J (a - J^-1_dot q_dot),  i.e.  q_ddot = J_m a + J_m_dot x_dot_e               (5)
    tau = B(q) nu + C(q, q_dot) q_dot + F q_dot + g(q) + tau_f                         (2)
        = J_m^-T (Lambda(x_e) a + mu(x_e, x_dot_e)) + tau_f       (the robot's task_model)
    x_tilde_ddot + K_D x_tilde_dot + K_P x_tilde = 0,  x_tilde = x_d - x_e             (8)
    tau_table = k_p (alpha_d - alpha) + k_D (alpha_dot_d - alpha_dot)   (seed 003 section 2)

over x = (x, y, z, pitch): the H4's four axes ("inverse dynamics implemented in the first four
axis", section 4). The seed prints x_d = [x_wd y_wd z_wd alpha_d] beside a 4 x 4 K_P; we read
K_P, K_D as the gains of the H4's (x, y, z, theta) and the separate k_p, k_D as the table's
(the table has its own PD in the seed's text). x_e = FK(q) (Newton from the last estimate),
x_dot_e = J_m^-1 q_dot with q_dot the backward difference of the encoder angles (or the
drives' velocity).

Friction feed-forward tau_f (seed 003 section 2, "resistant torque models due to coulomb
friction ... used as feed forward"), per motor i, two straight lines:
    t_friction1,i = s1_i q_deg + c1_i   (read as the level for q_dot > 0)
    t_friction2,i = s2_i q_deg + c2_i   (read as the level for q_dot < 0)
    tau_f,i = scale (w t1 - (1 - w) t2),  w = (1 + tanh(q_dot_d,i / v_band)) / 2,  t >= 0
The seed gives no unit for q; its slopes (1e-4 to 3e-3) only matter if q is in degrees, so q_deg
is the motor angle in degrees from ``ff_position_offset`` (the seed's encoder zero, read as the
home pose), slopes in N*m/deg converted by 180/pi. A level is a magnitude, so a line that dips
below zero is clipped at 0. The branch follows the reference velocity q_dot_d (smoothed over
v_band), not the differenced encoder speed, so the feed-forward does not chatter at rest.
``friction_scale`` scales both lines (0: no feed-forward; 1.2: a table 20 % off).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import numpy as np

from pkm_ros.core.config import number, per_joint
from pkm_ros.core.controllers.base import (
    OUTPUT_LIMIT_KEYS,
    Controller,
    ControllerInputError,
    limits_to_mapping,
    output_limits,
    positive_gain,
)
from pkm_ros.core.controllers.estimation import BackwardDifference
from pkm_ros.core.errors import ConfigError, GainError, WorkspaceError
from pkm_ros.core.robots.base import Robot
from pkm_ros.core.types import Measurement, Reference

N_TASK = 4  # x, y, z, pitch: the H4's operational space
RAD_TO_DEG = 180.0 / math.pi


def sampled_pd_radius(kp: float, kd: float, period_s: float) -> float:
    """Spectral radius of eq 8 as sampled: x_ddot = u held over Ts (exact double integrator),
    u_k = -kp x_k - kd (x_k - x_k-1) / Ts (backward-difference rate); stable when < 1.

    Args:
        kp: K_P [1/s^2].
        kd: K_D [1/s].
        period_s: Ts [s].
    """
    h = period_s
    gain = np.array([-kp - kd / h, 0.0, kd / h])  # u_k on the state (x_k, v_k, x_k-1)
    plant = np.array([[1.0, h, 0.0], [0.0, 1.0, 0.0], [1.0, 0.0, 0.0]])
    plant[0] += 0.5 * h * h * gain
    plant[1] += h * gain
    return float(np.max(np.abs(np.linalg.eigvals(plant))))


@dataclass(frozen=True)
class FrictionFeedForward:
    """The seed's Coulomb table per H4 motor (section 2).

    Attributes:
        positive: c1: level at the offset for q_dot > 0 [N*m] (4).
        negative: c2: level at the offset for q_dot < 0 [N*m] (4).
        slope_positive: s1 [N*m/deg] (4), as printed in the seed.
        slope_negative: s2 [N*m/deg] (4).
        position_offset: Motor angle of the seed's q = 0 [rad] (4).
        scale: Factor on both lines [-] (0 switches the feed-forward off).
        velocity_band: v_band of the branch blend [rad/s], > 0.
    """

    positive: np.ndarray
    negative: np.ndarray
    slope_positive: np.ndarray
    slope_negative: np.ndarray
    position_offset: np.ndarray
    scale: float
    velocity_band: float

    def torque(self, q: np.ndarray, q_dot_reference: np.ndarray) -> np.ndarray:
        """tau_f [N*m] (4) at motor angles q [rad] for the reference velocity [rad/s]."""
        q_deg = (q - self.position_offset) * RAD_TO_DEG
        up = np.maximum(self.positive + self.slope_positive * q_deg, 0.0)
        down = np.maximum(self.negative + self.slope_negative * q_deg, 0.0)
        w = 0.5 * (1.0 + np.tanh(q_dot_reference / self.velocity_band))
        return self.scale * (w * up - (1.0 - w) * down)


@dataclass(frozen=True)
class InverseDynamicsConfig:
    """Gains of eq 7 and the table PD, with the friction feed-forward.

    Attributes:
        kp: K_P diagonal on (x, y, z, pitch) [1/s^2].
        kd: K_D diagonal [1/s].
        table_kp: k_p of the table [N*m/rad].
        table_kd: k_D of the table [N*m*s/rad].
        friction: The feed-forward table.
        output_lower: Command limits [N*m] (5).
        output_upper: [N*m] (5).
    """

    kp: np.ndarray
    kd: np.ndarray
    table_kp: float
    table_kd: float
    friction: FrictionFeedForward
    output_lower: np.ndarray
    output_upper: np.ndarray


# what inverse_dynamics_config_from_mapping reads
INVERSE_DYNAMICS_KEYS = ("kp", "kd", "table_kp", "table_kd", "friction_velocity_band",
                         "friction_scale", "friction_positive", "friction_negative",
                         "friction_slope_positive", "friction_slope_negative",
                         "friction_position_offset", *OUTPUT_LIMIT_KEYS)


def inverse_dynamics_config_from_mapping(data: dict[str, Any], where: str,
                                         robot: Robot) -> InverseDynamicsConfig:
    """Typed, validated gains (keys as `InverseDynamicsController.config_to_mapping`); the
    sampled stability of eq 8 is checked by `InverseDynamicsController.set_config`.

    Raises:
        ConfigError: A missing or malformed key, or a robot without an H4-type model.
        GainError: A non-positive gain or a negative friction scale.
    """
    if not hasattr(robot, "task_model") or robot.n_actuators != N_TASK + 1:
        raise ConfigError(f"{where}: the inverse_dynamics scheme needs a robot with four "
                          "motors, a table and an operational-space model (task_model)")
    kp = positive_gain(data, "kp", where, N_TASK, "K_P entries")
    kd = positive_gain(data, "kd", where, N_TASK, "K_D entries")
    band = number(data, "friction_velocity_band", where, positive=True)
    scale = number(data, "friction_scale", where, default=1.0)
    if scale < 0.0:
        raise GainError(f"{where}.friction_scale: must be >= 0, got {scale:g}")
    friction = FrictionFeedForward(
        positive=per_joint(data, "friction_positive", where, N_TASK, minimum=None),
        negative=per_joint(data, "friction_negative", where, N_TASK, minimum=None),
        slope_positive=per_joint(data, "friction_slope_positive", where, N_TASK, minimum=None),
        slope_negative=per_joint(data, "friction_slope_negative", where, N_TASK, minimum=None),
        position_offset=per_joint(data, "friction_position_offset", where, N_TASK,
                                  minimum=None),
        scale=scale, velocity_band=band)
    lower, upper = output_limits(data, where, N_TASK + 1)
    return InverseDynamicsConfig(
        kp=kp, kd=kd, table_kp=float(positive_gain(data, "table_kp", where, 1)[0]),
        table_kd=float(positive_gain(data, "table_kd", where, 1)[0]), friction=friction,
        output_lower=lower, output_upper=upper)


def inverse_dynamics_config_to_mapping(config: InverseDynamicsConfig) -> dict[str, Any]:
    """Flat mapping of ROS-parameter-compatible values (inverse of the reader)."""
    f = config.friction
    return {"kp": config.kp.tolist(), "kd": config.kd.tolist(), "table_kp": config.table_kp,
            "table_kd": config.table_kd, "friction_positive": f.positive.tolist(),
            "friction_negative": f.negative.tolist(),
            "friction_slope_positive": f.slope_positive.tolist(),
            "friction_slope_negative": f.slope_negative.tolist(),
            "friction_position_offset": f.position_offset.tolist(),
            "friction_scale": f.scale, "friction_velocity_band": f.velocity_band,
            **limits_to_mapping(config.output_lower, config.output_upper)}


class TaskState:
    """x_e = FK(q) (Newton from the last estimate) and x_dot_e = J_m^-1 q_dot of the measured
    motor angles, with q_dot by backward difference (or the drives' velocity)."""

    def __init__(self, robot: Robot) -> None:
        self.robot = robot
        self._rate = BackwardDifference(robot.n_actuators)
        self._guess: np.ndarray | None = None
        self.X = np.zeros(N_TASK + 1)
        self.X_dot = np.zeros(N_TASK + 1)
        self.q_dot = np.zeros(robot.n_actuators)

    def reset(self) -> None:
        """Forget the last estimate and sample."""
        self._rate.reset()
        self._guess = None

    def update(self, measurement: Measurement, reference: Reference, dt_s: float) -> None:
        """Estimate (x_e, x_dot_e) from the measurement at this sample."""
        if measurement.velocity is not None:
            np.copyto(self.q_dot, measurement.velocity)
        else:
            np.copyto(self.q_dot, self._rate.update(measurement.position, dt_s))
        guess = reference.task_position if self._guess is None else self._guess
        try:
            self.X = self.robot.fk(measurement.position, guess)
        except WorkspaceError as error:
            raise ControllerInputError(f"measured angles give no pose: {error}") from None
        self._guess = self.X
        J = self.robot.h4_jacobian(self.X)[0]
        self.X_dot[:N_TASK] = np.linalg.solve(J, self.q_dot[:N_TASK])
        self.X_dot[N_TASK] = self.q_dot[N_TASK]


class InverseDynamicsController(Controller[InverseDynamicsConfig]):
    """Eq 2-8 in the H4's operational space, friction feed-forward, PD on the table."""

    scheme = "inverse_dynamics"
    gain_keys = INVERSE_DYNAMICS_KEYS
    uses_task_reference = True

    def __init__(self, robot: Robot, config: InverseDynamicsConfig, period_s: float) -> None:
        self._state = TaskState(robot)
        self._a = np.zeros(N_TASK)
        super().__init__(robot, config, period_s)

    @classmethod
    def config_from_mapping(cls, data: dict[str, Any], where: str,
                            robot: Robot) -> InverseDynamicsConfig:
        cls.check_gain_keys(data, where)
        return inverse_dynamics_config_from_mapping(data, where, robot)

    @staticmethod
    def config_to_mapping(config: InverseDynamicsConfig) -> dict[str, Any]:
        return inverse_dynamics_config_to_mapping(config)

    def set_config(self, config: InverseDynamicsConfig) -> None:
        """Replace the gains after checking eq 8 as sampled at this controller's period."""
        for i, name in enumerate(("x", "y", "z", "pitch")):
            radius = sampled_pd_radius(float(config.kp[i]), float(config.kd[i]), self.period_s)
            if not radius < 1.0:
                raise GainError(f"kp: eq 8 on {name} is unstable at Ts = {self.period_s:g} s "
                                f"(spectral radius {radius:.4f} >= 1)")
        super().set_config(config)
        self.motion = config  # the motion-loop gains (impedance.py wraps them)

    def reset(self) -> None:
        super().reset()
        self._state.reset()

    def _check_task_reference(self, reference: Reference) -> None:
        for values in (reference.task_position, reference.task_velocity,
                       reference.task_acceleration):
            if values.shape != (N_TASK + 1,) or not np.all(np.isfinite(values)):
                raise ControllerInputError("task reference must be 5 finite values per sample "
                                           "(x, y, z, pitch, alpha)")

    def _command(self, measurement: Measurement, reference: Reference, X_c: np.ndarray,
                 X_dot_c: np.ndarray, X_ddot_c: np.ndarray,
                 extra_force: np.ndarray | None) -> np.ndarray:
        """Eq 7 on the target (X_c, X_dot_c, X_ddot_c), eq 2 at the estimate, friction
        feed-forward and table PD; ``extra_force`` [N, N*m] is added to Lambda a + mu."""
        c, s = self.motion, self._state
        a = self._a
        np.subtract(X_dot_c[:N_TASK], s.X_dot[:N_TASK], out=a)
        a *= c.kd
        a += c.kp * (X_c[:N_TASK] - s.X[:N_TASK])
        a += X_ddot_c[:N_TASK]
        Lambda, mu, J, _, _ = self.robot.task_model(s.X, s.X_dot)
        force = Lambda @ a + mu
        if extra_force is not None:
            force += extra_force
        u = self._u
        u[:N_TASK] = np.linalg.solve(J.T, force)
        u[:N_TASK] += c.friction.torque(measurement.position[:N_TASK],
                                        reference.velocity[:N_TASK])
        u[N_TASK] = (c.table_kp * (reference.task_position[N_TASK] - s.X[N_TASK])
                     + c.table_kd * (reference.task_velocity[N_TASK] - s.X_dot[N_TASK]))
        np.clip(u, c.output_lower, c.output_upper, out=u)
        return u

    def update(self, t: float, measurement: Measurement, reference: Reference) -> np.ndarray:
        """Motor and table torques [N*m] for time t [s] (eq 2-8)."""
        dt = self._step_period(t, measurement, reference)
        self._check_task_reference(reference)
        self._state.update(measurement, reference, dt)
        return self._command(measurement, reference, reference.task_position,
                             reference.task_velocity, reference.task_acceleration, None)


CONTROLLER = InverseDynamicsController
