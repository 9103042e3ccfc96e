"""Cartesian root-mean-square tracking errors of seed 004 (VELOCE), eq 12-13:

    RMSET = ( 1/N sum_i (e_x(i)^2 + e_y(i)^2 + e_z(i)^2) )^(1/2)        (12)
    RMSER = ( 1/N sum_i e_alpha(i)^2 )^(1/2)                            (13)

with e = plant truth pose - task reference, over the N samples of the trajectory window
(default [0, end of the trajectory]; ``metrics.start_s`` / ``metrics.end_s`` override it).
RMSET is reported in cm and RMSER in deg, the units of seed 004 Table 2. Translational axes
are the task names x, y, z; rotational ones are roll, pitch, yaw, theta_z (summed under the
root like eq 12 when there are several). Every metric is a statistic over the window's
samples, so a record that covers part of the window (a short or truncated bag) gives them
over the part it covers.
"""

from __future__ import annotations

import itertools
import math
from pathlib import Path
from types import SimpleNamespace
from typing import Any

import numpy as np

from pkm_ros.core.errors import ConfigError
from pkm_ros.core.metrics import max_finite, no_window_sample
from pkm_ros.core.plots import save_figure
from pkm_ros.core.record import RunRecord

TRANSLATION_NAMES = ("x", "y", "z")
ROTATION_NAMES = ("roll", "pitch", "yaw", "theta_z")


def _window_s(experiment: Any, trajectory: Any, default_end_s: float) -> tuple[float, float]:
    settings = experiment.metrics
    start = float(settings.get("start_s", 0.0))
    end = float(settings.get("end_s", getattr(trajectory, "duration_s", default_end_s)))
    return start, end


def compute(experiment: Any, trajectory: Any, record: RunRecord) -> dict[str, Any]:
    """RMSE metrics of the experiment's run over its trajectory window."""
    return rmse_metrics(record, *_window_s(experiment, trajectory, float(record.t_s[-1])))


def compute_window(experiment: Any, trajectory: Any,
                   record: RunRecord) -> tuple[dict[str, Any], dict[str, str]]:
    """The RMSE metrics over the part of the window ``record`` covers, and why the others
    are missing (all of them when it holds no sample of the window)."""
    return rmse_window_metrics(record, *_window_s(experiment, trajectory,
                                                  float(experiment.duration_s)))


def needed_window_s(experiment: Any, trajectory: Any) -> tuple[float, float]:
    """The trajectory window (``metrics.start_s`` / ``metrics.end_s`` where given)."""
    return _window_s(experiment, trajectory, float(experiment.duration_s))


def plot(experiment: Any, trajectory: Any, record: RunRecord, path: Path) -> None:
    """Seed 004 Fig. 3-7 views of one run (`compare_plot` of it alone)."""
    compare_plot([experiment], [SimpleNamespace(record=record)], path)


def rmse_window_metrics(record: RunRecord, start_s: float,
                        end_s: float) -> tuple[dict[str, Any], dict[str, str]]:
    """`rmse_metrics` over the samples of [start_s, end_s] the record holds.

    Returns:
        The metrics (all of `rmse_metrics` if the record holds a sample of the window, else
        only n_samples = 0) and, for each one missing, the reason.

    Raises:
        ConfigError: The record has no translational axis.
    """
    reason = no_window_sample(record.t_s, start_s, end_s)
    if reason is None:
        return rmse_metrics(record, start_s, end_s), {}
    _, rotation = _axes(record.task_names)
    missing = ["rmse_t_cm", "max_error_t_mm"]
    if rotation:
        missing += ["rmse_r_deg", "max_error_r_deg"]
    missing += ["rmse_axis_mm", "peak_torque_n_m", "max_loop_closure_gap_m"]
    return {"n_samples": 0}, dict.fromkeys(missing, reason)


def _in_window(t_s: np.ndarray, start_s: float, end_s: float) -> np.ndarray:
    return (t_s >= start_s - 1e-12) & (t_s <= end_s + 1e-12)


def _axes(names: tuple[str, ...]) -> tuple[list[int], list[int]]:
    """Columns of the translational and rotational task axes (at least one translational)."""
    translation = [i for i, name in enumerate(names) if name in TRANSLATION_NAMES]
    rotation = [i for i, name in enumerate(names) if name in ROTATION_NAMES]
    if not translation:
        raise ConfigError(f"metrics: task {names} has no translational axis for RMSET")
    return translation, rotation


def rmse_metrics(record: RunRecord, start_s: float, end_s: float) -> dict[str, Any]:
    """Eq 12-13 over the samples with start_s <= t <= end_s, plus effort and closure checks.

    Returns:
        rmse_t_cm, rmse_r_deg (eq 12, 13); max_error_t_mm, max_error_r_deg (largest sample);
        rmse_axis_mm {translation axis}; peak_torque_n_m {actuator} (applied, after
        saturation); max_loop_closure_gap_m; n_samples.

    Raises:
        ConfigError: The window holds no sample, or the record has no translational axis.
    """
    window = _in_window(record.t_s, start_s, end_s)
    if not np.any(window):
        raise ConfigError(f"metrics: no sample in the window [{start_s:g}, {end_s:g}] s")
    names = record.task_names
    translation, rotation = _axes(names)
    error = record.truth_X[window] - record.reference_X[window]
    squared_t = np.sum(error[:, translation] ** 2, axis=1)
    metrics: dict[str, Any] = {
        "rmse_t_cm": 100.0 * float(np.sqrt(np.mean(squared_t))),
        "max_error_t_mm": 1e3 * float(np.sqrt(np.max(squared_t))),
    }
    if rotation:
        squared_r = np.sum(error[:, rotation] ** 2, axis=1)
        metrics["rmse_r_deg"] = math.degrees(float(np.sqrt(np.mean(squared_r))))
        metrics["max_error_r_deg"] = math.degrees(float(np.sqrt(np.max(squared_r))))
    metrics["rmse_axis_mm"] = {names[i]: 1e3 * float(np.sqrt(np.mean(error[:, i] ** 2)))
                               for i in translation}
    metrics["peak_torque_n_m"] = {name: float(np.max(np.abs(record.effort[window, i])))
                                  for i, name in enumerate(record.actuator_names)}
    metrics["max_loop_closure_gap_m"] = max_finite(record.loop_gap_m[window], float("nan"))
    metrics["n_samples"] = int(np.count_nonzero(window))
    return metrics


def compare_lines(names: list[str], metrics: dict[str, Any], experiments: list[Any]) -> list[str]:
    """Seed 004 Table 2 layout: RMSET / RMSER per run, improvement over the previous run,
    and the paper's figures beside ours (improvements are relative to the previous column)."""
    lines = ["", "seed 004 Table 2 comparison (improvement = over the previous row):",
             f"{'experiment':<28}{'RMSET cm':>12}{'paper':>12}{'impr %':>9}{'paper %':>9}"
             f"{'RMSER deg':>12}{'paper':>12}{'impr %':>9}{'paper %':>9}"]
    previous: tuple[dict[str, Any], dict[str, Any]] | None = None
    for name, experiment in zip(names, experiments):
        ours, paper = metrics[name], experiment.paper
        cells = [f"{name:<28}"]
        for key in ("rmse_t_cm", "rmse_r_deg"):
            value, reference = ours.get(key), paper.get(key)
            improvement = paper_improvement = None
            if previous is not None and value is not None and previous[0].get(key):
                improvement = 100.0 * (previous[0][key] - value) / previous[0][key]
            if previous is not None and reference and previous[1].get(key):
                paper_improvement = 100.0 * (previous[1][key] - reference) / previous[1][key]
            cells.append(_cell(value, 12, "e") + _cell(reference, 12, "e")
                         + _cell(improvement, 9, "f") + _cell(paper_improvement, 9, "f"))
        lines.append("".join(cells))
        previous = (ours, paper)
    order = [metrics[n]["rmse_t_cm"] for n in names]
    ranked = all(a > b for a, b in itertools.pairwise(order))
    lines.append(f"RMSET strictly decreasing in the order given: {'yes' if ranked else 'NO'}")
    return lines


def _cell(value: float | None, width: int, style: str) -> str:
    """One right-aligned column of ``width`` with a blank before it, so that a wide or
    negative figure (an improvement of -198916 %) never runs into its neighbour."""
    if value is None:
        text = "-"
    else:
        text = f"{value:.4e}" if style == "e" else f"{value:.1f}"
        if len(text) > width - 1:
            text = f"{value:.3g}"
    return " " + text.rjust(width - 1)


def compare_plot(experiments: list[Any], executions: list[Any], path: Path) -> None:
    """Seed 004 Fig. 3-7 style: Cartesian error per run, actuator torques, and the internal
    states a scheme records (AFFPD's parameter estimates)."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    estimating = [(e, d) for e, d in zip(experiments, executions)
                  if d.record.controller_state_names]
    rows = 2 + len(estimating)
    fig, axes = plt.subplots(rows, 2, figsize=(14, 3.6 * rows), squeeze=False)
    for experiment, done in zip(experiments, executions):
        r = done.record
        names = r.task_names
        error = r.truth_X - r.reference_X
        translation = [i for i, n in enumerate(names) if n in TRANSLATION_NAMES]
        rotation = [i for i, n in enumerate(names) if n in ROTATION_NAMES]
        axes[0, 0].semilogy(r.t_s, 1e3 * np.linalg.norm(error[:, translation], axis=1) + 1e-12,
                            lw=0.8, label=experiment.name)
        if rotation:
            axes[0, 1].semilogy(r.t_s, np.degrees(np.abs(error[:, rotation[0]])) + 1e-12,
                                lw=0.8, label=experiment.name)
        axes[1, 0].plot(r.t_s, r.effort[:, 0], lw=0.8, label=experiment.name)
        axes[1, 1].plot(r.t_s, np.max(np.abs(r.effort), axis=1), lw=0.8, label=experiment.name)
    axes[0, 0].set(title="translation error |e_xyz|", xlabel="t [s]", ylabel="[mm]")
    axes[0, 1].set(title="rotation error |e_theta|", xlabel="t [s]", ylabel="[deg]")
    axes[1, 0].set(title=f"torque {executions[0].record.actuator_names[0]}", xlabel="t [s]",
                   ylabel="[N m]")
    axes[1, 1].set(title="largest |torque| over the actuators", xlabel="t [s]", ylabel="[N m]")
    for row, (experiment, done) in enumerate(estimating, start=2):
        r = done.record
        for col, chunk in enumerate((slice(0, 3), slice(3, None))):
            for j, name in list(enumerate(r.controller_state_names))[chunk]:
                axes[row, col].plot(r.t_s, r.controller_state[:, j], lw=0.8, label=name)
            axes[row, col].set(title=f"{experiment.name}: estimates", xlabel="t [s]")
    for ax in axes.flat:
        if ax.has_data():
            ax.legend(fontsize=7)
    save_figure(fig, path, dpi=100)
