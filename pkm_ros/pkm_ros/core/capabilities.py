"""What a robot model or a metric set can do, as runtime-checkable protocols: a control
scheme or a tool asks ``isinstance(robot, HasRegressor)`` instead of probing attribute
names, so the capability a scheme needs is written down once, with its signature."""

from __future__ import annotations

from pathlib import Path
from typing import Any, Protocol, runtime_checkable

import numpy as np


@runtime_checkable
class HasJointSpaceModel(Protocol):
    """The paper's model in actuator space, M(q) and C(q, q_dot) q_dot (computed torque)."""

    def mass_matrix(self, q: np.ndarray) -> np.ndarray: ...

    def velocity_coupling(self, q: np.ndarray, q_dot: np.ndarray) -> np.ndarray: ...


@runtime_checkable
class HasInverseDynamics(Protocol):
    """The paper's inverse dynamics Gamma(q, q_dot, q_ddot) (feed-forward terms)."""

    def inverse_dynamics(self, q: np.ndarray, q_dot: np.ndarray,
                         q_ddot: np.ndarray) -> np.ndarray: ...


@runtime_checkable
class HasPassivityTorque(Protocol):
    """M q_ddot_r + C q_dot_r + G of the augmented PD (seed 004 eq 9)."""

    def passivity_torque(self, q: np.ndarray, q_dot: np.ndarray, q_dot_r: np.ndarray,
                         q_ddot_r: np.ndarray) -> np.ndarray: ...


@runtime_checkable
class HasRegressor(Protocol):
    """The regressor form Gamma = Y(q, q_dot, q_ddot) Phi (seed 004 eq 4)."""

    def regressor(self, q: np.ndarray, q_dot: np.ndarray,
                  q_ddot: np.ndarray) -> np.ndarray: ...


@runtime_checkable
class HasTaskRegressor(Protocol):
    """Y from the task pose and its derivatives, without forward kinematics."""

    def regressor_task(self, X: np.ndarray, X_ddot: np.ndarray, q: np.ndarray,
                       *args: Any) -> np.ndarray: ...


@runtime_checkable
class WindowedMetricSet(Protocol):
    """A metric set that gives what a partial record supports (`core.metrics.window_metrics`)."""

    def compute_window(self, experiment: Any, trajectory: Any,
                       record: Any) -> tuple[dict[str, Any], dict[str, str]]: ...

    def needed_window_s(self, experiment: Any, trajectory: Any) -> tuple[float, float]: ...


@runtime_checkable
class PlottingMetricSet(Protocol):
    """A metric set with a paper-style figure of one run."""

    def plot(self, experiment: Any, trajectory: Any, record: Any, path: Path) -> None: ...


@runtime_checkable
class ComparingMetricSet(Protocol):
    """A metric set with the paper's comparison table (`pkm compare`)."""

    def compare_lines(self, names: list[str], metrics: dict[str, Any],
                      experiments: list[Any]) -> list[str]: ...


@runtime_checkable
class ComparisonFigureMetricSet(Protocol):
    """A metric set with a comparison figure (`pkm compare --plot`)."""

    def compare_plot(self, experiments: list[Any], executions: list[Any],
                     path: Path) -> None: ...
