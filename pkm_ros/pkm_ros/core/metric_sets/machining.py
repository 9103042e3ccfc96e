"""Machining criteria of seed 002 (ARROW), eq 55-58, and what redundancy does to the forces.

Over the N samples of the trajectory window (``metrics.start_s`` / ``metrics.end_s`` override it):
    RMSET_C = (1/N sum (x~^2 + y~^2 + z~^2))^1/2            [m]     (55)
    RMSER_C = (1/N sum (theta_z~^2 + theta_x~^2))^1/2       [deg]   (56)
    RMSET_J = (1/N sum sum_{j=1..6} q~_j^2)^1/2             [m]     (57)
    RMSER_J = (1/N sum sum_{j=1..2} q~_Tj^2)^1/2            [deg]   (58)
with q~ = q_d - encoder (what the paper's controllers and Fig. 30-31 see) and the Cartesian
error X~ = truth - reference (the plant's exact pose: assembly offsets included). The paper
obtains X~ "through measuring the joints' positions using encoders, and then transforming the
obtained errors into Cartesian space by kinematic mapping": that reading, X~ = J_m^+ q~ with the
nominal J_m at the reference, is reported beside it (``*_encoder``); it cannot see a
calibration error.

Redundancy (seed 002 section 3.2):
    antagonistic force: the part of the applied (saturated) slider forces in the null space of
        J_m^T at the plant's true pose and geometry, ||(I - J (J^T J)^-1 J^T) Gamma|| [N]: the
        forces that move nothing and load the structure; for the turntable |Gamma_T1 +
        Gamma_T2| / sqrt 2 [N*m] (J_T = (1, -1)^T);
    loop-closure forces: the plant's constraint forces per closure (the arms' loads), beside it;
    the integral's null-space part, from the controllers' recorded states;
    saturation: peak force per actuator against its limit (the plant section's effort_limit),
        the share of steps with an actuator at its limit, and the first such time.
"""

from __future__ import annotations

import math
from pathlib import Path
from types import SimpleNamespace
from typing import Any

import numpy as np

from pkm_ros.core.config import physical_per_joint
from pkm_ros.core.errors import ConfigError
from pkm_ros.core.metrics import max_finite, no_window_sample
from pkm_ros.core.plots import save_figure
from pkm_ros.core.record import RunRecord
from pkm_ros.core.robots import load_robot

TRANSLATION = ("x", "y", "z")
ROTATION = ("yaw", "roll")
MODULE = slice(0, 6)
TURNTABLE = slice(6, 8)
SATURATION_TOL = 1e-9  # relative: an effort within this of its limit is saturated
# Table 3's criteria as the machine measured them, from its encoders (no external sensor)
PAPER_KEYS = (("rmset_c_encoder_m", "RMSET_C enc [m]"), ("rmser_c_encoder_deg", "RMSER_C enc"),
              ("rmset_j_m", "RMSET_J [m]"), ("rmser_j_deg", "RMSER_J [deg]"))


def _window_s(experiment: Any, trajectory: Any, default_end_s: float) -> tuple[float, float]:
    settings = experiment.metrics
    start = float(settings.get("start_s", 0.0))
    end = float(settings.get("end_s", getattr(trajectory, "duration_s", default_end_s)))
    return start, end


def needed_window_s(experiment: Any, trajectory: Any) -> tuple[float, float]:
    """The trajectory window (``metrics.start_s`` / ``metrics.end_s`` where given)."""
    return _window_s(experiment, trajectory, float(experiment.duration_s))


def compute(experiment: Any, trajectory: Any, record: RunRecord) -> dict[str, Any]:
    """The machining metrics of the run over its trajectory window."""
    robot = load_robot(experiment.robot)
    return machining_metrics(robot, record, *_window_s(experiment, trajectory,
                                                       float(record.t_s[-1])))


def compute_window(experiment: Any, trajectory: Any,
                   record: RunRecord) -> tuple[dict[str, Any], dict[str, str]]:
    """The metrics over the part of the window the record covers (all statistics over its
    samples), or the reason each is missing when it holds none."""
    start, end = needed_window_s(experiment, trajectory)
    reason = no_window_sample(record.t_s, start, end)
    if reason is None:
        return compute(experiment, trajectory, record), {}
    return {"n_samples": 0}, dict.fromkeys(
        [key for key, _ in PAPER_KEYS] + ["peak_antagonistic_force_n"], reason)


def _in_window(t_s: np.ndarray, start_s: float, end_s: float) -> np.ndarray:
    return (t_s >= start_s - 1e-12) & (t_s <= end_s + 1e-12)


def effort_limits(robot: Any) -> np.ndarray:
    """Each actuator's saturation [N or N*m] from the robot YAML's ``plant.actuators``
    (one mapping or groups naming their ``actuators``)."""
    section = robot.plant_section.get("actuators")
    groups = section if isinstance(section, list) else [
        {**(section or {}), "actuators": list(robot.actuator_names)}]
    limits = np.full(robot.n_actuators, np.inf)
    for g, group in enumerate(groups):
        names = group.get("actuators") or []
        idx = [robot.actuator_names.index(n) for n in names]
        if "effort_limit" in group and idx:
            unit = robot.command_units[idx[0]]
            limits[idx] = physical_per_joint(group, "effort_limit", unit,
                                             f"{robot.name}.plant.actuators[{g}]", len(idx))
    return limits


def null_space_force(robot: Any, X: np.ndarray, effort: np.ndarray) -> np.ndarray:
    """||(I - J (J^T J)^-1 J^T) Gamma|| per sample [N]: slider forces in the null space of
    J_m^T, with J_m of the plant's assembled geometry at its true pose X (N, 5)."""
    out = np.empty(len(X))
    for k, (pose, force) in enumerate(zip(X, effort)):
        J = robot.assembled.module_jacobian(robot.assembled.check_pose(pose))
        range_part = J @ np.linalg.solve(J.T @ J, J.T @ force)
        out[k] = math.sqrt(float(np.sum((force - range_part) ** 2)))
    return out


def encoder_task_error(robot: Any, X_ref: np.ndarray, joint_error: np.ndarray) -> np.ndarray:
    """X~ = J_m^+ q~ per sample (nominal J_m at the reference): the paper's Cartesian error."""
    out = np.empty((len(X_ref), 5))
    for k, (pose, error) in enumerate(zip(X_ref, joint_error)):
        J = robot.nominal.module_jacobian(robot.nominal.check_pose(pose))
        out[k, :4] = np.linalg.solve(J.T @ J, J.T @ error[MODULE])
        out[k, 4] = 0.5 * (error[6] - error[7])
    return out


def _rms_rows(values: np.ndarray) -> float:
    """(1/N sum_i sum_j v_ij^2)^1/2."""
    return float(np.sqrt(np.mean(np.sum(values ** 2, axis=1))))


def machining_metrics(robot: Any, record: RunRecord, start_s: float,
                      end_s: float) -> dict[str, Any]:
    """Eq 55-58 and the redundancy figures over the samples with start_s <= t <= end_s.

    Raises:
        ConfigError: No sample in the window, or task names without x y z yaw roll.
    """
    window = _in_window(record.t_s, start_s, end_s)
    if not np.any(window):
        raise ConfigError(f"metrics: no sample in the window [{start_s:g}, {end_s:g}] s")
    names = record.task_names
    missing = [n for n in TRANSLATION + ROTATION if n not in names]
    if missing:
        raise ConfigError(f"metrics.kind machining: task {names} lacks {', '.join(missing)}")
    t_idx = [names.index(n) for n in TRANSLATION]
    r_idx = [names.index(n) for n in ROTATION]
    error_X = (record.truth_X - record.reference_X)[window]
    error_q = (record.reference_q - record.encoder)[window]
    encoder_X = encoder_task_error(robot, record.reference_X[window], error_q)
    effort = record.effort[window]
    limits = effort_limits(robot)
    saturated = np.abs(effort) >= limits * (1.0 - SATURATION_TOL)
    any_saturated = np.any(saturated[:, MODULE], axis=1)
    antagonistic = null_space_force(robot, record.truth_X[window], effort[:, MODULE])
    table_fight = np.abs(effort[:, 6] + effort[:, 7]) / math.sqrt(2.0)
    t = record.t_s[window]
    metrics: dict[str, Any] = {
        "rmset_c_m": _rms_rows(error_X[:, t_idx]),
        "rmser_c_deg": math.degrees(_rms_rows(error_X[:, r_idx])),
        "rmset_j_m": _rms_rows(error_q[:, MODULE]),
        "rmser_j_deg": math.degrees(_rms_rows(error_q[:, TURNTABLE])),
        "rmset_c_encoder_m": _rms_rows(encoder_X[:, :3]),
        "rmser_c_encoder_deg": math.degrees(_rms_rows(encoder_X[:, 3:])),
        "max_error_t_um": 1e6 * float(np.max(np.linalg.norm(error_X[:, t_idx], axis=1))),
        "peak_antagonistic_force_n": float(np.max(antagonistic)),
        "rms_antagonistic_force_n": float(np.sqrt(np.mean(antagonistic ** 2))),
        "final_antagonistic_force_n": float(antagonistic[-1]),
        "peak_turntable_fight_n_m": float(np.max(table_fight)),
        "peak_actuator_effort": {n: float(np.max(np.abs(effort[:, i])))
                                 for i, n in enumerate(record.actuator_names)},
        "effort_limit": {n: float(limits[i]) for i, n in enumerate(record.actuator_names)},
        "saturated_step_share_module": float(np.mean(any_saturated)),
        "first_saturation_s": float(t[np.argmax(any_saturated)]) if np.any(any_saturated)
        else None,
        "max_loop_closure_gap_m": max_finite(record.loop_gap_m[window], float("nan")),
        "n_samples": int(np.count_nonzero(window)),
    }
    if record.internal_force.size:
        closures = record.internal_force[window].reshape(len(t), -1, 3)
        per_closure = np.max(np.linalg.norm(closures, axis=2), axis=0)
        metrics["peak_closure_force_n"] = {f"closure{i}": float(v)
                                           for i, v in enumerate(per_closure)}
    for j, name in enumerate(record.controller_state_names):
        if name.endswith("_integral_null"):
            values = record.controller_state[window, j]
            metrics[f"peak_{name}"] = max_finite(values, float("nan"))
            finite = values[np.isfinite(values)]
            metrics[f"final_{name}"] = float(finite[-1]) if finite.size else float("nan")
    return metrics


def antagonistic_series(robot: Any, record: RunRecord) -> np.ndarray:
    """||null-space part|| of the applied slider forces at every sample [N]."""
    return null_space_force(robot, record.truth_X, record.effort[:, MODULE])


def compare_lines(names: list[str], metrics: dict[str, Any], experiments: list[Any]) -> list[str]:
    """Table 3 layout for each run beside the paper's, then the redundancy figures."""
    lines = ["", "seed 002 Table 3 (paper: experimental, whole program) and redundancy:",
             f"{'experiment':<32}" + "".join(f"{label:>15}" for _, label in PAPER_KEYS)
             + f"{'antag. N':>11}{'sat. %':>8}{'I_null N':>11}"]
    for name in names:
        ours = metrics[name]
        cells = "".join(f"{ours.get(key, float('nan')):>15.4e}" for key, _ in PAPER_KEYS)
        lines.append(f"{name:<32}{cells}{ours['peak_antagonistic_force_n']:>11.1f}"
                     f"{100.0 * ours['saturated_step_share_module']:>8.2f}"
                     f"{ours.get('peak_module_integral_null', float('nan')):>11.1f}")
    paper = experiments[0].paper
    if any(key in paper for key, _ in PAPER_KEYS):
        lines.append(f"{'paper (seed 002 Table 3)':<32}"
                     + "".join(f"{float(paper.get(key, math.nan)):>15.4e}"
                               for key, _ in PAPER_KEYS))
    return lines


def plot(experiment: Any, trajectory: Any, record: RunRecord, path: Path) -> None:
    """Seed 002 Fig. 28-33 views of one run (`compare_plot` of it alone)."""
    compare_plot([experiment], [SimpleNamespace(record=record)], path)


def compare_plot(experiments: list[Any], executions: list[Any], path: Path) -> None:
    """Fig. 28-33 style: tool path against the reference in 3-D, task and joint errors, slider
    forces against their limit, and the null-space (antagonistic) force and integral."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    robot = load_robot(experiments[0].robot)
    limits = effort_limits(robot)
    fig = plt.figure(figsize=(16, 11))
    path_ax = fig.add_subplot(2, 3, 1, projection="3d")
    axes = [fig.add_subplot(2, 3, k) for k in range(2, 7)]
    first = executions[0].record
    ref = 1e3 * first.reference_X[:, :3]
    path_ax.plot(ref[:, 0], ref[:, 1], ref[:, 2], "k--", lw=0.8, label="reference")
    for experiment, done in zip(experiments, executions):
        r = done.record
        truth = 1e3 * r.truth_X[:, :3]
        path_ax.plot(truth[:, 0], truth[:, 1], truth[:, 2], lw=0.8, label=experiment.name)
        error = r.truth_X - r.reference_X
        axes[0].plot(r.t_s, 1e6 * np.linalg.norm(error[:, :3], axis=1), lw=0.8,
                     label=f"{experiment.name} |xyz|")
        axes[1].plot(r.t_s, 1e6 * (r.reference_q - r.encoder)[:, MODULE], lw=0.6)
        axes[2].plot(r.t_s, r.effort[:, MODULE], lw=0.6)
        axes[3].semilogy(r.t_s, antagonistic_series(robot, r) + 1e-9, lw=0.8,
                         label=f"{experiment.name}: null part of applied forces")
        for j, name in enumerate(r.controller_state_names):
            if name == "module_integral_null":
                axes[3].semilogy(r.t_s, r.controller_state[:, j] + 1e-9, lw=0.8, ls=":",
                                 label=f"{experiment.name}: integral null part")
        if r.internal_force.size:
            closures = r.internal_force.reshape(len(r.t_s), -1, 3)
            axes[4].plot(r.t_s, np.max(np.linalg.norm(closures[:, :6], axis=2), axis=1),
                         lw=0.8, label=f"{experiment.name}: largest arm closure force")
    path_ax.set(title="tool path (Fig. 28)", xlabel="x [mm]", ylabel="y [mm]", zlabel="z [mm]")
    axes[0].set(title="Cartesian error, truth - reference (Fig. 29)", xlabel="t [s]",
                ylabel="[um]")
    axes[1].set(title="joint errors q1-q6, reference - encoder (Fig. 30)", xlabel="t [s]",
                ylabel="[um]")
    axes[2].axhline(limits[0], color="r", lw=0.8)
    axes[2].axhline(-limits[0], color="r", lw=0.8)
    axes[2].set(title=f"slider forces against +-{limits[0]:g} N (Fig. 32)", xlabel="t [s]",
                ylabel="[N]")
    axes[3].set(title="antagonistic (null-space) forces", xlabel="t [s]", ylabel="[N]")
    axes[4].set(title="plant loop-closure forces (arms)", xlabel="t [s]", ylabel="[N]")
    for ax in (path_ax, axes[0], axes[3], axes[4]):
        if ax.has_data():
            ax.legend(fontsize=7)
    save_figure(fig, path, dpi=90)
