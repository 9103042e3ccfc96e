"""Arrays of one run, as recorded: the input of every metric and plot."""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np


@dataclass
class RunRecord:
    """Time series of a run, one row per control step k (t_k = k * Ts).

    Attributes:
        t_s: Sample times [s], shape (N,).
        encoder: Encoder positions [m or rad], (N, n_act).
        command: Commands computed at t_k, (N, n_act) (the last row may be NaN: no command
            follows the final state).
        reference_q: Joint reference position, (N, n_act).
        reference_q_dot: Joint reference velocity, (N, n_act).
        reference_X: Task reference pose, (N, n_task).
        truth_X: Plant platform pose, (N, n_task).
        truth_q: Exact actuator positions, (N, n_act).
        truth_q_dot: Exact actuator velocities, (N, n_act).
        effort: Effort applied over [t_k-1, t_k) after delay and saturation (row 0: zero),
            (N, n_act).
        loop_gap_m: The run's largest loop-closure gap on every row [m], (N,) (the plant
            tracks the maximum, exactly, without a per-step figure).
        actuator_names: Names of the actuator columns.
        task_names: Names of the task columns.
        status: The plant's end-of-run status: level (OK / ERROR), message, summary values.
        controller_state: Controller internals after update k (e.g. estimates), (N, m).
        controller_state_names: Names of its columns.
        motor_current: Exact motor currents [A], (N, n_act), or (N, 0) without electrics.
        internal_force: Loop-closure forces [N], (N, m) (`internal_force_names`).
        environment_wrench: Environment wrenches [N, N*m], (N, 6 per source).
        sensor_wrench: Exact force/torque sensor wrenches [N, N*m], (N, 6 per sensor).
        internal_force_names: Column names of ``internal_force``.
        environment_wrench_names: Column names of ``environment_wrench``.
        sensor_wrench_names: Column names of ``sensor_wrench``.
    """

    t_s: np.ndarray
    encoder: np.ndarray
    command: np.ndarray
    reference_q: np.ndarray
    reference_q_dot: np.ndarray
    reference_X: np.ndarray
    truth_X: np.ndarray
    truth_q: np.ndarray
    truth_q_dot: np.ndarray
    effort: np.ndarray
    loop_gap_m: np.ndarray
    actuator_names: tuple[str, ...]
    task_names: tuple[str, ...]
    status: dict[str, str] = field(default_factory=dict)
    controller_state: np.ndarray = field(default_factory=lambda: np.zeros((0, 0)))
    controller_state_names: tuple[str, ...] = ()
    motor_current: np.ndarray = field(default_factory=lambda: np.zeros((0, 0)))
    internal_force: np.ndarray = field(default_factory=lambda: np.zeros((0, 0)))
    environment_wrench: np.ndarray = field(default_factory=lambda: np.zeros((0, 0)))
    sensor_wrench: np.ndarray = field(default_factory=lambda: np.zeros((0, 0)))
    internal_force_names: tuple[str, ...] = ()
    environment_wrench_names: tuple[str, ...] = ()
    sensor_wrench_names: tuple[str, ...] = ()

    def truncated(self, rows: int) -> RunRecord:
        """The first ``rows`` rows (a run that ended early)."""
        arrays = {name: value[:rows] for name, value in self.__dict__.items()
                  if isinstance(value, np.ndarray) and len(value)}
        return RunRecord(**{**self.__dict__, **arrays})
