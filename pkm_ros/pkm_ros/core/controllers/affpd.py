"""Adaptive feedforward + PD control of seed 004 (Saied et al., VELOCE), eq 10-11:

    tau_FB = K_p e + K_d e_dot,   e = q_d - q,   e_dot = q_dot_d - q_dot
    Gamma  = Y(q_d, q_dot_d, q_ddot_d) Phi_hat + tau_FB                                   (10)
    dPhi_hat/dt = K Y(q_d, q_dot_d, q_ddot_d)^T tau_FB                                     (11)
    Gamma_sat = clip(Gamma, lower, upper)

Y is the robot's regressor (eq 4) on the desired trajectory only (from the reference's task
pose and acceleration when present, so no FK of measured angles is needed), Phi =
[MTP, MUTP, Ms, Ia, ma_ra, m_load]. Eq 11 is integrated by forward Euler at the sample period:
the command at t_k uses Phi_hat_k, then
    Phi_hat_{k+1} = Phi_hat_k + Ts K Y_k^T tau_FB,k.
K is diagonal. Optionally (``phi_lower`` / ``phi_upper``) each estimate is projected onto a
box after the step, Phi_hat_{k+1} = clip(., lower, upper): the standard guard against
parameter drift of gradient adaptation under unmodelled dynamics (Ioannou & Sun, Robust
Adaptive Control, 1996, section 8.5; the paper's law is the unbounded box, the default).

Optional low-pass filter of the adaptation signal (``adaptation_filter_hz`` = f_c; absent:
the paper's eq 11 exactly). Eq 11 is then driven by the feedback torque seen through a
first-order low-pass, while eq 10 keeps the unfiltered tau_FB:
    dw/dt = 2 pi f_c (tau_FB - w),     dPhi_hat/dt = K Y(q_d, q_dot_d, q_ddot_d)^T w      (11')
discretised exactly for tau_FB held over the sample (zero-order-hold equivalent, pole
a = exp(-2 pi f_c Ts), unit DC gain, see zoh_low_pass.py):
    w_k = a w_{k-1} + (1 - a) tau_FB,k,   Phi_hat_{k+1} = clip(Phi_hat_k + Ts K Y_k^T w_k)
with w_-1 = 0 (reset). Why the deviation: e_dot is the backward difference of quantized
encoder angles (ErrorRate), whose noise (one count / Ts, spread up to Nyquist) makes
K_d e_dot, hence tau_FB, mostly high-frequency noise (scripts/affpd_convergence.py
--diagnose), and eq 11 copies it into Phi_hat with the weight K K_d Y^T. The filter is the
usual remedy of keeping the adaptation's driving signal inside the trajectory's band, where
the parametrisation is valid (Ioannou & Sun 1996, ch. 8: robustness of adaptive laws to
measurement noise and high-frequency unmodelled dynamics; the adaptation law "should not be
sensitive to (unavoidable) velocity measurement noise", Berghuis, Ortega & Nijmeijer, IEEE
Trans. Robot. Autom. 9(6), 1993). With f_c far above the trajectory's band, w = tau_FB there
and (11') averages to eq 11, so the stability argument of eq 11 is unchanged to first order;
projection is kept after the filtered step. That holds only if the adaptation is slower than
the filter and the PD loop (time-scale separation): with the seed's Table 1 K the adaptation
rates K_i mean||Y_i||^2 reach 2000 1/s, above K_p/K_d = 80 1/s, Phi_hat is then part of the
feedback and any cutoff up to 200 Hz destabilises the loop; config/controllers/veloce_affpd.yaml
retunes K for that reason.

Phi_hat_0 defaults to the robot's nominal paper parameters
(m_load = 0), "much closed values to the optimal numbers" (seed 004 section 4.1). The
estimates are exposed through internal_state() for plotting (seed Fig. 7). e_dot as in pd.py
(ErrorRate).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np

from pkm_ros.core.capabilities import HasRegressor, HasTaskRegressor
from pkm_ros.core.config import number
from pkm_ros.core.controllers.apd import parameter_vector
from pkm_ros.core.controllers.base import gain, per_joint
from pkm_ros.core.controllers.pd import (
    PD_KEYS,
    JointErrorController,
    PdConfig,
    pd_config_from_mapping,
    pd_config_to_mapping,
)
from pkm_ros.core.controllers.zoh_low_pass import ZohLowPass, check_cutoff_hz
from pkm_ros.core.errors import ConfigError
from pkm_ros.core.robots.base import Robot
from pkm_ros.core.types import Measurement, Reference


@dataclass(frozen=True)
class AffpdConfig:
    """Gains of eq 10-11.

    Attributes:
        pd: K_p [N*m/rad], K_d [N*m*s/rad] and output limits [N*m].
        adaptation_gain: diag(K), one entry per parameter of Phi (units make K Y^T tau_FB
            the rate of each parameter).
        initial_phi: Phi_hat at reset [kg, kg, kg, kg*m^2, kg*m, kg].
        phi_lower: Lower bound of each estimate (projection; -inf: none).
        phi_upper: Upper bound of each estimate (projection; +inf: none).
        adaptation_filter_hz: Cutoff f_c [Hz] of the first-order low-pass on tau_FB in the
            adaptation law only (11'); None: no filter, the paper's eq 11.
    """

    pd: PdConfig
    adaptation_gain: np.ndarray
    initial_phi: np.ndarray
    phi_lower: np.ndarray
    phi_upper: np.ndarray
    adaptation_filter_hz: float | None = None


class AffpdController(JointErrorController[AffpdConfig]):
    """PD feedback plus the regressor feedforward on the desired trajectory, adapted online."""

    scheme = "affpd"
    gain_keys = (*PD_KEYS, "initial_phi", "adaptation_gain", "phi_lower", "phi_upper",
                 "adaptation_filter_hz")
    uses_task_reference = True  # FK guess / task-space regressor from the task reference

    def __init__(self, robot: Robot, config: AffpdConfig, period_s: float) -> None:
        if not isinstance(robot, HasRegressor):
            raise ConfigError(f"affpd needs a robot with a regressor (eq 4), '{robot.name}' "
                              "has none")
        n, m = robot.n_actuators, config.initial_phi.size
        self._feedback = np.zeros(n)
        self._derivative = np.zeros(n)
        self._Y = np.zeros((n, m))
        self._step_gain = np.zeros(m)
        self._gradient = np.zeros(m)
        self._phi = config.initial_phi.copy()
        self._filter: ZohLowPass | None = None
        self._task_regressor = isinstance(robot, HasTaskRegressor)  # Y from the pose (no FK)
        names = getattr(robot, "parameter_names", None) or tuple(f"{i}" for i in range(m))
        self._state_names = tuple(f"phi_hat_{name}" for name in names)
        super().__init__(robot, config, period_s)

    @classmethod
    def config_from_mapping(cls, data: dict[str, Any], where: str, robot: Robot) -> AffpdConfig:
        cls.check_gain_keys(data, where)
        initial = parameter_vector(data, "initial_phi", where, robot)
        adaptation = gain(data, "adaptation_gain", where, initial.size)
        m = initial.size
        lower = per_joint(data, "phi_lower", where, m, minimum=None, default=-np.inf) \
            if "phi_lower" in data else np.full(m, -np.inf)
        upper = per_joint(data, "phi_upper", where, m, minimum=None, default=np.inf) \
            if "phi_upper" in data else np.full(m, np.inf)
        if np.any(lower >= upper):
            raise ConfigError(f"{where}.phi_lower: projection bounds inverted or empty")
        if np.any(initial < lower) or np.any(initial > upper):
            raise ConfigError(f"{where}.initial_phi: outside [phi_lower, phi_upper]")
        cutoff = None
        if data.get("adaptation_filter_hz") is not None:
            cutoff = number(data, "adaptation_filter_hz", where)
            check_cutoff_hz(cutoff, None, f"{where}.adaptation_filter_hz")
        return AffpdConfig(pd=pd_config_from_mapping(data, where, robot.n_actuators),
                           adaptation_gain=adaptation, initial_phi=initial, phi_lower=lower,
                           phi_upper=upper, adaptation_filter_hz=cutoff)

    @staticmethod
    def config_to_mapping(config: AffpdConfig) -> dict[str, Any]:
        mapping = {**pd_config_to_mapping(config.pd),
                   "adaptation_gain": config.adaptation_gain.tolist(),
                   "initial_phi": config.initial_phi.tolist()}
        if np.any(np.isfinite(config.phi_lower)):
            mapping["phi_lower"] = config.phi_lower.tolist()
        if np.any(np.isfinite(config.phi_upper)):
            mapping["phi_upper"] = config.phi_upper.tolist()
        if config.adaptation_filter_hz is not None:
            mapping["adaptation_filter_hz"] = config.adaptation_filter_hz
        return mapping

    def set_config(self, config: AffpdConfig) -> None:
        """New gains; a kept cutoff keeps the filter state, a new one starts it at 0."""
        cutoff = config.adaptation_filter_hz
        if cutoff is None:
            self._filter = None
        elif self._filter is None or self._filter.cutoff_hz != cutoff:
            self._filter = ZohLowPass(self.robot.n_actuators, cutoff, self.period_s,
                                      f"{self.scheme}.gains.adaptation_filter_hz")
        super().set_config(config)

    def reset(self) -> None:
        super().reset()
        if self._filter is not None:
            self._filter.reset()
        self._phi[:] = self.config.initial_phi

    @property
    def estimate(self) -> np.ndarray:
        """Phi_hat to be used at the next update (a copy)."""
        return self._phi.copy()

    def internal_state_names(self) -> tuple[str, ...]:
        return self._state_names

    def internal_state(self) -> np.ndarray:
        """Phi_hat after the last update (the value the next command uses)."""
        return self._phi

    def update(self, t: float, measurement: Measurement, reference: Reference) -> np.ndarray:
        """Saturated Gamma [N*m] for time t [s] (eq 10), then one Euler step of eq 11 (11')."""
        dt, _, error_dot = self._errors(t, measurement, reference)
        c = self.config
        np.multiply(c.pd.kp, self._error, out=self._feedback)
        np.multiply(c.pd.kd, error_dot, out=self._derivative)
        self._feedback += self._derivative
        Y = self._desired_regressor(reference)
        np.dot(Y, self._phi, out=self._raw)
        self._raw += self._feedback
        np.clip(self._raw, c.pd.output_lower, c.pd.output_upper, out=self._u)
        drive = self._feedback if self._filter is None else self._filter.step(self._feedback, dt)
        np.multiply(c.adaptation_gain, dt, out=self._step_gain)
        np.matmul(Y.T, drive, out=self._gradient)
        np.multiply(self._step_gain, self._gradient, out=self._gradient)
        self._phi += self._gradient
        np.clip(self._phi, c.phi_lower, c.phi_upper, out=self._phi)
        return self._u

    def _desired_regressor(self, reference: Reference) -> np.ndarray:
        robot = self.robot
        if self._task_regressor and reference.task_position.size == len(robot.task_names):
            return robot.regressor_task(reference.task_position, reference.task_acceleration,
                                        reference.position, reference.acceleration, out=self._Y)
        self._Y[:] = robot.regressor(reference.position, reference.velocity,
                                     reference.acceleration)
        return self._Y


CONTROLLER = AffpdController
