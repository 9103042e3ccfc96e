"""Impedance control with an inner motion loop of seed 003, eq 9-11, on the H-4.

Outer loop, the compliant frame's deviation Delta p = x_c - x_d driven by the measured wrench
h = [Fx, Fy, Fz, M_theta] (the environment's force on the tool, world axes, and its moment
about the tool's rotation axis through the tip, from the table sensor: `H4.task_force`):
    M_d Delta_p_ddot + D_K Delta_p_dot + P_K Delta_p = h                             (9)
    Delta_p_ddot = M_d^-1 (h - D_K Delta_p_dot - P_K Delta_p),  M_d^-1 = J_A^-1 B^-1 J^-T  (10)
i.e. M_d = Lambda(x_e), the H4's own operational-space inertia. Inner loop (eq 11 with the
Test 1 gains), the inverse dynamics of inverse_dynamics.py on the compliant frame:
    a = x_ddot_c + K_D (x_dot_c - x_dot_e) + K_P (x_c - x_e),  x_ddot_c = x_ddot_d + Delta_p_ddot
    tau = J_m^-T (Lambda a + mu - h) + tau_f                     (J_f^T h compensated)
The -h term cancels the contact force the plant feels (B q_ddot + ... = tau + J_f^T h), so in
steady contact x_e = x_c and h = P_K Delta p: the contact behaves as the impedance. Without
it the motion loop yields too, and the steady ratio would be (P_K^-1 + (Lambda K_P)^-1)^-1.

Discretisation: D_K / M_d is about 1e4 1/s (12000 N s/m over about 1.5 kg), ten times the
1 kHz rate, so forward Euler would diverge. With h held over the period (zero-order hold) and
M_d frozen at its value at t_k, the filter state s = (Delta p, Delta p_dot) advances exactly:
    s_k+1 = Phi s_k + Gamma h_k,  [[Phi, Gamma], [0, I]] = expm([[A, B], [0, 0]] Ts)
    A = [[0, I], [-M_d^-1 P_K, -M_d^-1 D_K]],  B = [0; M_d^-1]
x_c at t_k uses s_k (from the wrenches up to t_k-1) and Delta_p_ddot at t_k uses h_k.

Units of the gains as the seed prints them (section 3): P_K = diag(6.4, 8, 15.42, 37000),
D_K = diag(0.7, 3.6, 12, 9000). The seed's own check F / Delta (50 / 7.5 = 6.6, 30 / 3.5 =
8.6, 140 / 7 = 20 "N/m") matches the first three entries only in N/mm (shared notes 4.3), so
they are N/mm and N s/mm (x 1e3 to SI). The fourth (M_theta over Delta theta) has no unit in
the seed; read in the same N and mm system it is N mm/rad and N mm s/rad (x 1e-3: 37 N m/rad,
9 N m s/rad); its time constant D/P = 0.24 s is in the range of the other three (0.11, 0.45,
0.78 s) either way.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np
from scipy.linalg import expm

from pkm_ros.core.controllers.base import ControllerInputError, positive_gain
from pkm_ros.core.controllers.inverse_dynamics import (
    INVERSE_DYNAMICS_KEYS,
    N_TASK,
    InverseDynamicsConfig,
    InverseDynamicsController,
    inverse_dynamics_config_from_mapping,
    inverse_dynamics_config_to_mapping,
)
from pkm_ros.core.errors import ConfigError
from pkm_ros.core.robots.base import Robot
from pkm_ros.core.types import Measurement, Reference

SEED_TO_SI = np.array([1e3, 1e3, 1e3, 1e-3])  # N/mm -> N/m (x, y, z); N mm/rad -> N m/rad


@dataclass(frozen=True)
class ImpedanceConfig:
    """Gains of eq 9-11.

    Attributes:
        motion: The inner loop (eq 11): the inverse dynamics gains of Test 1.
        stiffness: P_K diagonal [N/m, N/m, N/m, N*m/rad] (SI).
        damping: D_K diagonal [N*s/m, N*s/m, N*s/m, N*m*s/rad] (SI).
        compensate_wrench: Subtract h in the inner loop's inverse dynamics (eq 11's plant
            inversion); False shows what the term buys.
        sensor_index: Which force/torque sensor of the measurement gives h.
    """

    motion: InverseDynamicsConfig
    stiffness: np.ndarray
    damping: np.ndarray
    compensate_wrench: bool = True
    sensor_index: int = 0

    @property
    def stiffness_seed_units(self) -> np.ndarray:
        """P_K in the seed's units (N/mm, N mm/rad)."""
        return self.stiffness / SEED_TO_SI

    @property
    def damping_seed_units(self) -> np.ndarray:
        """D_K in the seed's units (N s/mm, N mm s/rad)."""
        return self.damping / SEED_TO_SI


def zoh_impedance_step(M: np.ndarray, D: np.ndarray, P: np.ndarray,
                       period_s: float) -> tuple[np.ndarray, np.ndarray]:
    """(Phi, Gamma) of eq 9 sampled with h held over ``period_s`` (exact for constant M).

    Args:
        M: M_d (n x n) [kg, kg*m, kg*m^2].
        D: D_K diagonal (n) [N*s/m, N*m*s/rad].
        P: P_K diagonal (n) [N/m, N*m/rad].
        period_s: Ts [s].
    """
    n = len(P)
    M_inv = np.linalg.inv(M)
    block = np.zeros((3 * n, 3 * n))
    block[:n, n:2 * n] = np.eye(n)
    block[n:2 * n, :n] = -M_inv * P  # M^-1 diag(P): columns scaled
    block[n:2 * n, n:2 * n] = -M_inv * D
    block[n:2 * n, 2 * n:] = M_inv
    E = expm(block * period_s)
    return E[:2 * n, :2 * n], E[:2 * n, 2 * n:]


class ImpedanceController(InverseDynamicsController):
    """Eq 9-11: the impedance filter on the measured wrench around the inverse dynamics."""

    scheme = "impedance"
    gain_keys = (*INVERSE_DYNAMICS_KEYS, "stiffness", "damping", "compensate_wrench",
                 "sensor_index")
    uses_task_reference = True
    uses_wrench = True

    def __init__(self, robot: Robot, config: ImpedanceConfig, period_s: float) -> None:
        self._filter = np.zeros(2 * N_TASK)  # (Delta p, Delta p_dot) [m, rad, m/s, rad/s]
        self._deviation_ddot = np.zeros(N_TASK)
        self._h = np.zeros(N_TASK)
        self._target = (np.zeros(N_TASK + 1), np.zeros(N_TASK + 1), np.zeros(N_TASK + 1))
        super().__init__(robot, config, period_s)  # type: ignore[arg-type]

    @classmethod
    def config_from_mapping(cls, data: dict[str, Any], where: str,
                            robot: Robot) -> ImpedanceConfig:  # type: ignore[override]
        """Inner-loop gains as inverse_dynamics reads them, plus ``stiffness`` and ``damping``
        (4 values each, in the seed's units), ``compensate_wrench`` and ``sensor_index``.

        Raises:
            GainError: A non-positive stiffness or damping entry (naming the key).
            ConfigError: Malformed flags.
        """
        cls.check_gain_keys(data, where)
        motion_keys = {k: v for k, v in data.items()
                       if k not in ("stiffness", "damping", "compensate_wrench", "sensor_index")}
        motion = inverse_dynamics_config_from_mapping(motion_keys, where, robot)
        stiffness = positive_gain(data, "stiffness", where, N_TASK, "P_K entries")
        damping = positive_gain(data, "damping", where, N_TASK, "D_K entries")
        compensate = data.get("compensate_wrench", True)
        if not isinstance(compensate, bool):
            raise ConfigError(f"{where}.compensate_wrench: expected true or false, got "
                              f"{compensate!r}")
        index = data.get("sensor_index", 0)
        if isinstance(index, bool) or not isinstance(index, int) or index < 0:
            raise ConfigError(f"{where}.sensor_index: expected an integer >= 0, got {index!r}")
        return ImpedanceConfig(motion, stiffness * SEED_TO_SI, damping * SEED_TO_SI,
                               compensate, index)

    @staticmethod
    def config_to_mapping(config: ImpedanceConfig) -> dict[str, Any]:  # type: ignore[override]
        return {**inverse_dynamics_config_to_mapping(config.motion),
                "stiffness": config.stiffness_seed_units.tolist(),
                "damping": config.damping_seed_units.tolist(),
                "compensate_wrench": config.compensate_wrench,
                "sensor_index": config.sensor_index}

    def set_config(self, config: ImpedanceConfig) -> None:  # type: ignore[override]
        """Replace the gains (the inner loop's checked as inverse_dynamics checks them)."""
        super().set_config(config.motion)
        self.config = config  # type: ignore[assignment]

    def reset(self) -> None:
        super().reset()
        self._filter[:] = 0.0

    def internal_state_names(self) -> tuple[str, ...]:
        """The compliant frame's deviation and the wrench it responds to."""
        return ("dp_x", "dp_y", "dp_z", "dp_pitch", "h_fx", "h_fy", "h_fz", "h_m_pitch")

    def internal_state(self) -> np.ndarray:
        """Delta p [m, rad] after the last update's propagation and h [N, N*m] it used."""
        return np.concatenate([self._filter[:N_TASK], self._h])

    def update(self, t: float, measurement: Measurement, reference: Reference) -> np.ndarray:
        """Motor and table torques [N*m] for time t [s] (eq 9-11)."""
        c: ImpedanceConfig = self.config  # type: ignore[assignment]
        dt = self._step_period(t, measurement, reference)
        self._check_task_reference(reference)
        wrench = measurement.wrench
        start = 6 * c.sensor_index
        if wrench is None or wrench.size < start + 6 or not np.all(
                np.isfinite(wrench[start:start + 6])):
            raise ControllerInputError(f"impedance needs force/torque sensor {c.sensor_index}'s"
                                       " finite wrench in the measurement")
        state = self._state
        state.update(measurement, reference, dt)
        h = self._h
        h[:] = self.robot.task_force(wrench[start:start + 6], state.X)
        M = self.robot.task_model(state.X, state.X_dot)[0]
        s = self._filter
        deviation, deviation_dot = s[:N_TASK], s[N_TASK:]
        np.copyto(self._deviation_ddot,
                  np.linalg.solve(M, h - c.damping * deviation_dot - c.stiffness * deviation))
        X_c, X_dot_c, X_ddot_c = self._target
        np.copyto(X_c, reference.task_position)
        np.copyto(X_dot_c, reference.task_velocity)
        np.copyto(X_ddot_c, reference.task_acceleration)
        X_c[:N_TASK] += deviation
        X_dot_c[:N_TASK] += deviation_dot
        X_ddot_c[:N_TASK] += self._deviation_ddot
        u = self._command(measurement, reference, X_c, X_dot_c, X_ddot_c,
                          -h if c.compensate_wrench else None)
        Phi, Gamma = zoh_impedance_step(M, c.damping, c.stiffness, dt)
        s[:] = Phi @ s + Gamma @ h
        return u


CONTROLLER = ImpedanceController
