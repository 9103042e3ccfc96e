"""Response of an open-loop identification run (``controllers/open_loop.py``), from the truth.

Per actuator i, over the record (row 0 is the start, at rest):
    final_displacement = q_i(t_end) - q_i(0)     [um for a linear actuator, mrad for a rotary one]
    peak_velocity      = max |q_dot_i|            [m/s or rad/s]
    peak_effort        = max |effort_i|           (applied, after delay and saturation)
with q, q_dot the plant's exact actuator positions and velocities. Per task axis:
    task_final_displacement = X(t_end) - X(0)     [um for x, y, z; mrad for the rotations]
from the plant's truth pose.

Units follow the robot's command kind (`UNITS`): force -> linear actuators [m] and forces
[N]; torque -> rotary actuators [rad] and torques [N*m]; voltage -> motor angles [rad] and
the drives' applied leg forces [N] (the Stewart plant's DC motors, the only voltage-driven
drives here). The key names carry the units.

The final displacements need the record to reach the end of the run; the peaks are taken
over the recorded samples, so a short or truncated record (a bag) still gives them.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any, NamedTuple

import numpy as np

from pkm_ros.core.errors import ConfigError
from pkm_ros.core.metric_sets.rmse import ROTATION_NAMES
from pkm_ros.core.metrics import reaches_s
from pkm_ros.core.record import RunRecord


class Units(NamedTuple):
    """The units one robot's actuator signals are reported in.

    Attributes:
        displacement: Unit of the actuator displacements (``um`` or ``mrad``).
        displacement_scale: Factor from m or rad to that unit.
        velocity: Unit of the actuator velocities (``m/s`` or ``rad/s``).
        effort: Unit of the applied effort (``N`` or ``N m``).
        command: Unit of the command (``N``, ``N m`` or ``V``).
    """

    displacement: str
    displacement_scale: float
    velocity: str
    effort: str
    command: str


# (actuator unit, command unit) -> reporting units; the effort applied at a voltage-driven
# joint is the screw's force (the Stewart legs).
UNITS = {
    ("m", "N"): Units("um", 1e6, "m/s", "N", "N"),
    ("rad", "N*m"): Units("mrad", 1e3, "rad/s", "N m", "N m"),
    ("rad", "V"): Units("mrad", 1e3, "rad/s", "N", "V"),
}


def _key(name: str, unit: str) -> str:
    """Metric key with its unit: ("peak_effort", "N m") -> "peak_effort_n_m"."""
    return f"{name}_{unit.lower().replace('/', '_').replace(' ', '_')}"


def units(robot: Any) -> Units:
    """The reporting units of a robot, from its actuator and command units.

    Raises:
        ConfigError: Actuators of mixed units, or units this set has no scale for.
    """
    kinds = set(zip(robot.actuator_units, robot.command_units))
    if len(kinds) != 1 or next(iter(kinds)) not in UNITS:
        raise ConfigError(f"metrics: no open_loop units for actuators in {sorted(kinds)}")
    return UNITS[kinds.pop()]


def compute(experiment: Any, trajectory: Any, record: RunRecord) -> dict[str, Any]:
    """The open-loop metrics of a whole run."""
    values, _ = open_loop_window_metrics(record, units(trajectory.robot),
                                         float(record.t_s[-1]))
    return values


def compute_window(experiment: Any, trajectory: Any,
                   record: RunRecord) -> tuple[dict[str, Any], dict[str, str]]:
    """The open-loop metrics ``record`` supports, and why the others are missing."""
    return open_loop_window_metrics(record, units(trajectory.robot),
                                    float(experiment.duration_s))


def needed_window_s(experiment: Any, trajectory: Any) -> tuple[float, float]:
    """From the start at rest to the end of the run."""
    return 0.0, float(experiment.duration_s)


def plot(experiment: Any, trajectory: Any, record: RunRecord, path: Path) -> None:
    """Truth actuator displacements and velocities, and the command, over time."""
    from pkm_ros.core.plots import open_loop_figure

    u = units(trajectory.robot)
    open_loop_figure(record, u.displacement, u.displacement_scale, u.velocity, u.command, path,
                     f"{experiment.name} ({experiment.rate_hz:g} Hz)")


def open_loop_window_metrics(record: RunRecord, unit: Units,
                             run_end_s: float) -> tuple[dict[str, Any], dict[str, str]]:
    """The metrics of the module docstring for a record that may stop before ``run_end_s``.

    Returns:
        final_displacement_<um|mrad> {actuator}, task_final_displacement_<unit> {axis} (one
        key per unit among the task axes), peak_velocity_<m_s|rad_s> {actuator},
        peak_effort_<n|n_m> {actuator}; and, when the record stops before the run's end, the
        final displacements' reason instead of their values.
    """
    t = record.t_s
    names = record.actuator_names
    values: dict[str, Any] = {}
    unavailable: dict[str, str] = {}
    task: dict[str, dict[str, float]] = {}
    for j, axis in enumerate(record.task_names):
        suffix, scale = ("mrad", 1e3) if axis in ROTATION_NAMES else ("um", 1e6)
        task.setdefault(_key("task_final_displacement", suffix), {})[axis] = \
            scale * float(record.truth_X[-1, j] - record.truth_X[0, j])
    final = _key("final_displacement", unit.displacement)
    if reaches_s(t, run_end_s):
        values[final] = {
            name: unit.displacement_scale * float(record.truth_q[-1, i] - record.truth_q[0, i])
            for i, name in enumerate(names)}
        values.update(task)
    else:
        reason = (f"needs the record to the end of the run ({run_end_s:.4g} s); it ends at "
                  f"{float(t[-1]):.4g} s")
        unavailable.update(dict.fromkeys([final, *task], reason))
    values[_key("peak_velocity", unit.velocity)] = {
        name: float(np.max(np.abs(record.truth_q_dot[:, i]))) for i, name in enumerate(names)}
    values[_key("peak_effort", unit.effort)] = {
        name: float(np.max(np.abs(record.effort[:, i]))) for i, name in enumerate(names)}
    return values, unavailable
