"""Seed 003 Test 1 metrics: tool-tip error per workpiece axis, tool orientation and table
errors (section 2: < 0.4 mm in Xw, < 0.12 deg, < 0.15 deg), over the trajectory window.

The workpiece frame turns with the table: a task pose X = (p, theta, alpha) puts the tool
tip at p_w = R_x(alpha)^T (p - pivot) on the workpiece. The error per workpiece axis is
p_w(truth) - p_w(reference), each with its own alpha: where the tool actually is on the part
against where it should be. The orientation error is theta(truth) - theta(reference), the
table error alpha(truth) - alpha(reference). Window: [0, end of the trajectory] unless
``metrics.start_s`` / ``metrics.end_s`` say otherwise.
"""

from __future__ import annotations

import math
from pathlib import Path
from types import SimpleNamespace
from typing import Any

import numpy as np

from pkm_ros.core.errors import ConfigError
from pkm_ros.core.metrics import max_finite, no_window_sample
from pkm_ros.core.plots import save_figure
from pkm_ros.core.record import RunRecord

WORKPIECE_AXES = ("xw", "yw", "zw")
TASK = ("x", "y", "z", "pitch", "alpha")


def workpiece_positions(X: np.ndarray, pivot: np.ndarray) -> np.ndarray:
    """p_w = R_x(alpha)^T (p - pivot) per row of task poses X (N, 5) [m]."""
    d = X[:, :3] - pivot
    c, s = np.cos(X[:, 4]), np.sin(X[:, 4])
    return np.column_stack([d[:, 0], c * d[:, 1] + s * d[:, 2], -s * d[:, 1] + c * d[:, 2]])


def window_s(experiment: Any, trajectory: Any) -> tuple[float, float]:
    """The metric window [s]."""
    settings = experiment.metrics
    return (float(settings.get("start_s", 0.0)),
            float(settings.get("end_s", trajectory.duration_s)))


def _check(record: RunRecord) -> None:
    if tuple(record.task_names) != TASK:
        raise ConfigError(f"metrics: the sphere_circle set needs task {TASK}, got "
                          f"{tuple(record.task_names)}")


def tracking_metrics(record: RunRecord, pivot: np.ndarray, start_s: float,
                     end_s: float) -> dict[str, Any]:
    """Test 1 figures over the samples with start_s <= t <= end_s.

    Returns:
        max_error_w_mm and rms_error_w_mm {xw, yw, zw}; max_error_orientation_deg,
        max_error_table_deg; peak_torque_n_m {actuator}; max_loop_closure_gap_m; n_samples.

    Raises:
        ConfigError: Another robot's task, or no sample in the window.
    """
    _check(record)
    window = (record.t_s >= start_s - 1e-12) & (record.t_s <= end_s + 1e-12)
    if not np.any(window):
        raise ConfigError(f"metrics: no sample in the window [{start_s:g}, {end_s:g}] s")
    truth, reference = record.truth_X[window], record.reference_X[window]
    error = workpiece_positions(truth, pivot) - workpiece_positions(reference, pivot)
    angles = truth[:, 3:] - reference[:, 3:]
    return {
        "max_error_w_mm": {a: 1e3 * float(np.max(np.abs(error[:, i])))
                           for i, a in enumerate(WORKPIECE_AXES)},
        "rms_error_w_mm": {a: 1e3 * float(np.sqrt(np.mean(error[:, i] ** 2)))
                           for i, a in enumerate(WORKPIECE_AXES)},
        "max_error_orientation_deg": math.degrees(float(np.max(np.abs(angles[:, 0])))),
        "max_error_table_deg": math.degrees(float(np.max(np.abs(angles[:, 1])))),
        "peak_torque_n_m": {n: float(np.max(np.abs(record.effort[window, i])))
                            for i, n in enumerate(record.actuator_names)},
        "max_loop_closure_gap_m": max_finite(record.loop_gap_m[window], float("nan")),
        "n_samples": int(np.count_nonzero(window)),
    }


def compute(experiment: Any, trajectory: Any, record: RunRecord) -> dict[str, Any]:
    """Test 1 metrics of the run over the trajectory window."""
    pivot = np.asarray(trajectory.robot.params.table_pivot_m, dtype=float)
    return tracking_metrics(record, pivot, *window_s(experiment, trajectory))


TRACKING_KEYS = ("max_error_w_mm", "rms_error_w_mm", "max_error_orientation_deg",
                 "max_error_table_deg", "peak_torque_n_m")


def needed_window_s(experiment: Any, trajectory: Any) -> tuple[float, float]:
    """The trajectory window (``metrics.start_s`` / ``metrics.end_s`` where given)."""
    return window_s(experiment, trajectory)


def compute_window(experiment: Any, trajectory: Any,
                   record: RunRecord) -> tuple[dict[str, Any], dict[str, str]]:
    """The Test 1 metrics over the part of the window ``record`` covers (maxima and RMS of
    its samples), or why they are missing when it holds none."""
    start, end = window_s(experiment, trajectory)
    reason = no_window_sample(record.t_s, start, end)
    if reason is not None:
        return {"n_samples": 0}, dict.fromkeys(TRACKING_KEYS, reason)
    return compute(experiment, trajectory, record), {}


def compare_lines(names: list[str], metrics: dict[str, Any], experiments: list[Any]) -> list[str]:
    """Each run's Test 1 maxima beside the seed's bounds (section 2)."""
    paper = experiments[0].paper
    lines = ["", "seed 003 Test 1 (max errors; seed: experimental upper bounds):",
             f"{'experiment':<34}{'Xw mm':>9}{'Yw mm':>9}{'Zw mm':>9}{'theta deg':>11}"
             f"{'alpha deg':>11}"]
    for name in names:
        m = metrics[name]
        e = m["max_error_w_mm"]
        lines.append(f"{name:<34}{e['xw']:>9.4f}{e['yw']:>9.4f}{e['zw']:>9.4f}"
                     f"{m['max_error_orientation_deg']:>11.4f}{m['max_error_table_deg']:>11.4f}")
    bound = paper.get("max_error_w_mm", {}).get("xw", float("nan"))
    lines.append(f"{'seed 003 (bound)':<34}{bound:>9.4f}"
                 f"{'-':>9}{'-':>9}{paper.get('max_error_orientation_deg', float('nan')):>11.4f}"
                 f"{paper.get('max_error_table_deg', float('nan')):>11.4f}")
    return lines


def plot(experiment: Any, trajectory: Any, record: RunRecord, path: Path) -> None:
    """Seed 003 Fig. 3-7 of one run (`compare_plot` of it alone)."""
    compare_plot([experiment], [SimpleNamespace(record=record, run=SimpleNamespace(
        trajectory=trajectory))], path)


def compare_plot(experiments: list[Any], executions: list[Any], path: Path) -> None:
    """Seed 003 Fig. 3-7 style: tool tip in workpiece coordinates (reference and actual), its
    error per axis, the tool orientation and table angle, their errors, the tip velocity."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(3, 2, figsize=(13, 11))
    for i, (experiment, done) in enumerate(zip(experiments, executions)):
        r = done.record
        pivot = np.asarray(done.run.trajectory.robot.params.table_pivot_m, dtype=float)
        pw = workpiece_positions(r.truth_X, pivot)
        pw_ref = workpiece_positions(r.reference_X, pivot)
        for j, axis in enumerate(WORKPIECE_AXES):
            label = f"{experiment.name} {axis}"
            if i == 0:
                axes[0, 0].plot(r.t_s, 1e3 * pw_ref[:, j], "k--", lw=0.8)
            axes[0, 0].plot(r.t_s, 1e3 * pw[:, j], lw=0.8, label=label)
            axes[0, 1].plot(r.t_s, 1e3 * (pw[:, j] - pw_ref[:, j]), lw=0.8, label=label)
            velocity = np.gradient(pw[:, j], r.t_s)
            axes[2, 0].plot(r.t_s, 1e3 * velocity, lw=0.8, label=label)
        for j, angle in ((3, "theta"), (4, "alpha")):
            label = f"{experiment.name} {angle}"
            if i == 0:
                axes[1, 0].plot(r.t_s, np.degrees(r.reference_X[:, j]), "k--", lw=0.8)
            axes[1, 0].plot(r.t_s, np.degrees(r.truth_X[:, j]), lw=0.8, label=label)
            axes[1, 1].plot(r.t_s, np.degrees(r.truth_X[:, j] - r.reference_X[:, j]), lw=0.8,
                            label=label)
        axes[2, 1].plot(r.t_s, np.max(np.abs(r.effort[:, :4]), axis=1), lw=0.8,
                        label=experiment.name)
    titles = [("Fig. 3: tool tip in workpiece coordinates (dashed: reference)", "[mm]"),
              ("Fig. 4: tool-tip error per workpiece axis", "[mm]"),
              ("Fig. 5: tool orientation theta and table angle alpha", "[deg]"),
              ("Fig. 6: orientation and table errors", "[deg]"),
              ("Fig. 7: tool-tip velocity in workpiece coordinates", "[mm/s]"),
              ("largest |torque| of the H4 motors", "[N m]")]
    for ax, (title, unit) in zip(axes.flat, titles):
        ax.set(title=title, xlabel="t [s]", ylabel=unit)
        if ax.has_data():
            ax.legend(fontsize=6)
    save_figure(fig, path, dpi=100)
