"""Interface of a control scheme and the checks every scheme shares."""

from __future__ import annotations

from abc import ABC, abstractmethod
from typing import Any, ClassVar, Generic, TypeVar

import numpy as np

from pkm_ros.core.config import check_keys, per_joint
from pkm_ros.core.errors import ConfigError, GainError, PkmError
from pkm_ros.core.robots.base import Robot
from pkm_ros.core.types import Measurement, Reference

ConfigT = TypeVar("ConfigT")
OUTPUT_LIMIT_KEYS = ("output_limit", "output_lower", "output_upper")  # `output_limits`


class ControllerInputError(PkmError):
    """A controller was given a non-finite input or a non-increasing time."""


class Controller(ABC, Generic[ConfigT]):
    """A discrete-time control law ``u_k = update(t_k, measurement_k, reference_k)``.

    Attributes:
        scheme: Name of the scheme (its module name).
        uses_task_reference: The law reads ``reference.task_*`` too (the node then waits for
            the task reference of each step as well as the joint one).
        uses_wrench: The law reads ``measurement.wrench`` (the node then waits for each force
            sensor's wrench of the step as well as the encoder state).
        drives_subsets: The law is meaningful on a subset of the actuators (built on a
            `RobotSubset`, e.g. joint-space PID); model-based laws on the whole robot are not.
        gain_keys: Every key of the scheme's gains mapping (`config_from_mapping` refuses
            others through `check_gain_keys`).
        robot: The robot, whose paper model the law may use.
        config: The typed gains in force.
        period_s: Nominal sample period Ts [s].
    """

    scheme: ClassVar[str]
    uses_task_reference: ClassVar[bool] = False
    uses_wrench: ClassVar[bool] = False
    drives_subsets: ClassVar[bool] = False
    gain_keys: ClassVar[tuple[str, ...]] = ()

    def __init__(self, robot: Robot, config: ConfigT, period_s: float) -> None:
        if not np.isfinite(period_s) or period_s <= 0.0:
            raise ConfigError(f"controller period must be > 0 s, got {period_s}")
        self.robot = robot
        self.period_s = float(period_s)
        self.config = config
        self._last_t: float | None = None
        self._u = np.zeros(robot.n_actuators)
        self.set_config(config)
        self.reset()

    @classmethod
    def check_gain_keys(cls, data: dict[str, Any], where: str) -> None:
        """Refuse a gains key the scheme does not know (`pkm_ros.core.config.check_keys`)."""
        check_keys(data, cls.gain_keys, where)

    @classmethod
    @abstractmethod
    def config_from_mapping(cls, data: dict[str, Any], where: str, robot: Robot) -> ConfigT:
        """Typed, validated gains from a YAML / ROS-parameter mapping."""

    @staticmethod
    @abstractmethod
    def config_to_mapping(config: ConfigT) -> dict[str, Any]:
        """Flat mapping of ROS-parameter-compatible values (inverse of config_from_mapping)."""

    def set_config(self, config: ConfigT) -> None:
        """Replace the gains (already validated); the controller's state is kept."""
        self.config = config

    def reset(self) -> None:
        """Forget all internal state (integrators, previous samples)."""
        self._last_t = None
        self._u[:] = 0.0

    @abstractmethod
    def update(self, t: float, measurement: Measurement, reference: Reference) -> np.ndarray:
        """Command for time ``t`` [s] (forces N, torques N*m or voltages V)."""

    def internal_state_names(self) -> tuple[str, ...]:
        """Names of the internal signals worth recording (e.g. parameter estimates)."""
        return ()

    def internal_state(self) -> np.ndarray:
        """Values of ``internal_state_names`` after the last update (published each step)."""
        return np.zeros(0)

    def _step_period(self, t: float, measurement: Measurement, reference: Reference) -> float:
        """Validate the inputs and return the elapsed time since the previous update [s]."""
        if not np.isfinite(t):
            raise ControllerInputError(f"non-finite time {t}")
        if not np.all(np.isfinite(measurement.position)):
            raise ControllerInputError("measurement has NaN or inf positions")
        if not (np.all(np.isfinite(reference.position)) and np.all(np.isfinite(reference.velocity))
                and np.all(np.isfinite(reference.acceleration))):
            raise ControllerInputError("reference has NaN or inf values")
        if self._last_t is None:
            dt = self.period_s
        else:
            dt = t - self._last_t
            if dt <= 0.0:
                raise ControllerInputError(
                    f"time must increase: t = {t:.9f} s after {self._last_t:.9f} s")
        self._last_t = t
        return dt


def gain(data: dict[str, Any], key: str, where: str, n: int,
         default: float | None = None) -> np.ndarray:
    """Per-joint gain ``key`` (one number or n numbers), finite and >= 0.

    Raises:
        ConfigError: Missing, malformed or non-finite (names ``where.key``).
        GainError: Negative (names ``where.key``).
    """
    values = per_joint(data, key, where, n, minimum=None, default=default)
    if np.any(values < 0.0):
        raise GainError(f"{where}.{key}: gains must be >= 0, got {data[key]!r}")
    return values


def positive_gain(data: dict[str, Any], key: str, where: str, n: int,
                  what: str = "values") -> np.ndarray:
    """Per-joint ``key`` (one number or n numbers), finite and > 0.

    Raises:
        ConfigError: Missing, malformed or non-finite (names ``where.key``).
        GainError: Zero or negative (names ``where.key`` and ``what`` the values are).
    """
    values = per_joint(data, key, where, n, minimum=None)
    if np.any(values <= 0.0):
        raise GainError(f"{where}.{key}: {what} must be > 0, got {data[key]!r}")
    return values


def output_limits(data: dict[str, Any], where: str, n: int) -> tuple[np.ndarray, np.ndarray]:
    """Command limits [N, N*m or V]: ``output_limit`` (symmetric), or ``output_lower`` and
    ``output_upper``, or none (+-inf: only the drive saturates).

    Raises:
        ConfigError: A limit is malformed, or lower >= upper on some joint.
    """
    if "output_limit" in data:
        limit = per_joint(data, "output_limit", where, n, minimum=None)
        if np.any(limit <= 0.0):
            raise ConfigError(f"{where}.output_limit: must be > 0, got {data['output_limit']!r}")
        return -limit, limit
    if "output_lower" in data or "output_upper" in data:
        lower = per_joint(data, "output_lower", where, n, minimum=None)
        upper = per_joint(data, "output_upper", where, n, minimum=None)
        if np.any(lower >= upper):
            raise ConfigError(
                f"{where}.output_lower: limits inverted or empty (lower {lower}, upper {upper})")
        return lower, upper
    return np.full(n, -np.inf), np.full(n, np.inf)


def limits_to_mapping(lower: np.ndarray, upper: np.ndarray) -> dict[str, Any]:
    """Output limits as ROS-parameter-compatible values (empty when unlimited)."""
    if np.all(np.isinf(lower)) and np.all(np.isinf(upper)):
        return {}
    return {"output_lower": lower.tolist(), "output_upper": upper.tolist()}
