"""Cascade PID with the seed 000 compensator on each motor's speed reference (eq 47-50).

    omega_d* = (1 + T1 s) / (1 + T2 s) (Kp1 + Ki1 int dt + Kd1 d/dt) (theta_d - theta_m)  (50)
then eq 48-49 act on omega_d* exactly as in `CascadePidController` (this class subclasses it
and only fills its `_shape_speed_reference` hook). The section is discretised by Tustin at
the controller period (`TustinFirstOrder.lead_lag`) and starts from zero state.

The seed calls it a lag compensator; with T1 > T2 the section is a phase lead (its gain
rises from 1 to T1/T2 above 1/T1), which is what removes the position loop's lag at the
trajectory frequency; T2 > T1 gives a strict lag. Both are accepted (T1, T2 > 0).
"""

from __future__ import annotations

from dataclasses import dataclass, fields
from typing import Any

import numpy as np

from pkm_ros.core.controllers.base import positive_gain
from pkm_ros.core.controllers.cascade_pid import (
    CASCADE_KEYS,
    CascadePidConfig,
    CascadePidController,
    cascade_config_fields,
    cascade_config_mapping,
)
from pkm_ros.core.controllers.discrete_filters import TustinFirstOrder
from pkm_ros.core.robots.base import Robot


@dataclass(frozen=True)
class CascadePidLagConfig(CascadePidConfig):
    """Cascade gains plus the compensator time constants (one value per motor).

    Attributes:
        t1_s: Zero time constant T1 [s] (eq 50), > 0.
        t2_s: Pole time constant T2 [s] (eq 50), > 0.
    """

    t1_s: np.ndarray
    t2_s: np.ndarray


class CascadePidLagController(CascadePidController):
    """`CascadePidController` with (1 + T1 s)/(1 + T2 s) on the speed reference (eq 50)."""

    scheme = "cascade_pid_lag"
    gain_keys = (*CASCADE_KEYS, "t1_s", "t2_s")
    config: CascadePidLagConfig

    def __init__(self, robot: Robot, config: CascadePidLagConfig, period_s: float) -> None:
        self._compensator: TustinFirstOrder | None = None
        super().__init__(robot, config, period_s)

    @classmethod
    def config_from_mapping(cls, data: dict[str, Any], where: str,
                            robot: Robot) -> CascadePidLagConfig:
        cls.check_gain_keys(data, where)
        values = cascade_config_fields(data, where, robot)
        for key in ("t1_s", "t2_s"):
            values[key] = positive_gain(data, key, where, robot.n_actuators,
                                        "compensator time constants")
        return CascadePidLagConfig(**values)

    @staticmethod
    def config_to_mapping(config: CascadePidLagConfig) -> dict[str, Any]:  # type: ignore[override]
        mapping = cascade_config_mapping(config)
        mapping["t1_s"] = config.t1_s.tolist()
        mapping["t2_s"] = config.t2_s.tolist()
        return mapping

    def set_config(self, config: CascadePidLagConfig) -> None:  # type: ignore[override]
        """New gains; the compensator keeps its state (its last input and output)."""
        super().set_config(config)
        previous = self._compensator
        self._compensator = TustinFirstOrder.lead_lag(config.t1_s, config.t2_s, self.period_s)
        if previous is not None:
            self._compensator.take_state(previous)

    def reset(self) -> None:
        super().reset()
        if self._compensator is not None:
            self._compensator.reset()

    def _shape_speed_reference(self, omega_d: np.ndarray) -> np.ndarray:
        """omega_d* = C(z) omega_d, C the Tustin form of (1 + T1 s)/(1 + T2 s) (eq 50)."""
        assert self._compensator is not None
        return self._compensator.step(omega_d)


def cascade_part(config: CascadePidLagConfig) -> CascadePidConfig:
    """The plain cascade gains of a lag configuration (the no-compensator baseline)."""
    return CascadePidConfig(**{f.name: getattr(config, f.name)
                               for f in fields(CascadePidConfig)})


CONTROLLER = CascadePidLagController
