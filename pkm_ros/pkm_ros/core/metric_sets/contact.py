"""Seed 003 Test 2 metrics: deviation and contact force per axis, their ratios, time in
contact, and the Test 1 set (sphere_circle.py) over the same window.

Inputs: the truth contact force f on the tool (world axes), the environment-wrench columns
``<metrics.contact_wrench>_fx/_fy/_fz`` of the record; the deviation of the tool tip from the
reference. Per workpiece axis (the seed's Xw, Yw, Zw; the frame turns with alpha):
    max_deviation_w_mm = max |p_w(truth) - p_w(reference)|,  max_force_w_n = max |R_x(alpha)^T f|
    ratio_motion_n_per_mm = max_force / max_deviation          (the seed's 50 / 7.5 = 6.6, ...)
Steady ratio over the trajectory's contact hold (``hold_window_s``), after
``metrics.steady_settle_s`` [s] (at least 5 D/P of the slowest axis): mean f_i / mean Delta_i
per world axis, the axes of the impedance P_K, so it should come out near P_K (as N/mm).
time_in_contact_s counts the samples with |f| > ``metrics.contact_threshold_n``.
"""

from __future__ import annotations

from pathlib import Path
from types import SimpleNamespace
from typing import Any

import numpy as np

from pkm_ros.core.errors import ConfigError
from pkm_ros.core.metric_sets.sphere_circle import (
    TRACKING_KEYS,
    WORKPIECE_AXES,
    tracking_metrics,
    window_s,
    workpiece_positions,
)
from pkm_ros.core.metrics import no_window_sample, reaches_s
from pkm_ros.core.plots import save_figure
from pkm_ros.core.record import RunRecord

WORLD_AXES = ("x", "y", "z")


def contact_force(record: RunRecord, channel: str) -> np.ndarray:
    """The truth force on the tool (N, 3) [N], world axes, from the environment wrenches.

    Raises:
        ConfigError: The record has no such channel (naming the ones it has).
    """
    names = list(record.environment_wrench_names)
    try:
        columns = [names.index(f"{channel}_{axis}") for axis in ("fx", "fy", "fz")]
    except ValueError:
        raise ConfigError(f"metrics.contact_wrench: the record has no {channel}_fx/fy/fz "
                          f"(environment wrenches: {', '.join(names) or 'none'})") from None
    return record.environment_wrench[:, columns]


def workpiece_forces(force: np.ndarray, alpha: np.ndarray) -> np.ndarray:
    """R_x(alpha)^T f per row [N]."""
    c, s = np.cos(alpha), np.sin(alpha)
    return np.column_stack([force[:, 0], c * force[:, 1] + s * force[:, 2],
                            -s * force[:, 1] + c * force[:, 2]])


def contact_metrics(record: RunRecord, pivot: np.ndarray, channel: str, threshold_n: float,
                    start_s: float, end_s: float,
                    steady_s: tuple[float, float] | None) -> dict[str, Any]:
    """The module docstring's figures (window [start_s, end_s]; steady ratio over
    ``steady_s`` if given)."""
    window = (record.t_s >= start_s - 1e-12) & (record.t_s <= end_s + 1e-12)
    force = contact_force(record, channel)
    truth, reference = record.truth_X, record.reference_X
    deviation_w = workpiece_positions(truth, pivot) - workpiece_positions(reference, pivot)
    force_w = workpiece_forces(force, truth[:, 4])
    max_dev = np.max(np.abs(deviation_w[window]), axis=0)
    max_force = np.max(np.abs(force_w[window]), axis=0)
    dt = float(np.median(np.diff(record.t_s))) if record.t_s.size > 1 else 0.0
    magnitude = np.linalg.norm(force, axis=1)
    out: dict[str, Any] = {
        "max_deviation_w_mm": {a: 1e3 * float(v) for a, v in zip(WORKPIECE_AXES, max_dev)},
        "max_force_w_n": {a: float(v) for a, v in zip(WORKPIECE_AXES, max_force)},
        "ratio_motion_n_per_mm": {a: float(f / (1e3 * d)) if d > 0.0 else None
                                  for a, f, d in zip(WORKPIECE_AXES, max_force, max_dev)},
        "peak_contact_force_n": float(np.max(magnitude[window])),
        "time_in_contact_s": dt * int(np.count_nonzero(magnitude[window] > threshold_n)),
    }
    if steady_s is not None:
        hold = (record.t_s >= steady_s[0] - 1e-12) & (record.t_s <= steady_s[1] + 1e-12)
        if not np.any(hold):
            raise ConfigError(f"metrics: no sample in the steady window [{steady_s[0]:g}, "
                              f"{steady_s[1]:g}] s")
        deviation = np.mean(truth[hold, :3] - reference[hold, :3], axis=0)
        mean_force = np.mean(force[hold], axis=0)
        out["steady_deviation_mm"] = {a: 1e3 * float(v) for a, v in zip(WORLD_AXES, deviation)}
        out["steady_force_n"] = {a: float(v) for a, v in zip(WORLD_AXES, mean_force)}
        out["steady_ratio_n_per_mm"] = {
            a: float(f / (1e3 * d)) if abs(d) > 0.0 else None
            for a, f, d in zip(WORLD_AXES, mean_force, deviation)}
    return out


def _steady_window(experiment: Any, trajectory: Any) -> tuple[float, float] | None:
    hold = getattr(trajectory, "hold_window_s", None)
    if hold is None:
        return None
    settle = float(experiment.metrics.get("steady_settle_s", 0.0))
    if not 0.0 <= settle < hold[1] - hold[0]:
        raise ConfigError(f"{experiment.name}.metrics.steady_settle_s: must lie in [0, "
                          f"{hold[1] - hold[0]:g}) s, the hold's length")
    return hold[0] + settle, hold[1]


CONTACT_KEYS = ("max_deviation_w_mm", "max_force_w_n", "ratio_motion_n_per_mm",
                "peak_contact_force_n", "time_in_contact_s")
STEADY_KEYS = ("steady_deviation_mm", "steady_force_n", "steady_ratio_n_per_mm")


def compute(experiment: Any, trajectory: Any, record: RunRecord) -> dict[str, Any]:
    """Contact metrics plus the Test 1 set over the trajectory window."""
    return _metrics(experiment, trajectory, record, _steady_window(experiment, trajectory))


def needed_window_s(experiment: Any, trajectory: Any) -> tuple[float, float]:
    """The trajectory window (``metrics.start_s`` / ``metrics.end_s`` where given)."""
    return window_s(experiment, trajectory)


def compute_window(experiment: Any, trajectory: Any,
                   record: RunRecord) -> tuple[dict[str, Any], dict[str, str]]:
    """The metrics over the part of the window ``record`` covers; the steady ratio only if
    it reaches the end of the contact hold; the reason for each one missing."""
    start, end = window_s(experiment, trajectory)
    reason = no_window_sample(record.t_s, start, end)
    if reason is not None:
        return {"n_samples": 0}, dict.fromkeys((*TRACKING_KEYS, *CONTACT_KEYS, *STEADY_KEYS),
                                               reason)
    steady = _steady_window(experiment, trajectory)
    if steady is not None and not reaches_s(record.t_s, steady[1]):
        missing = (f"needs the contact hold t = {steady[0]:.4g}-{steady[1]:.4g} s; the record "
                   f"ends at {record.t_s[-1]:.4g} s")
        return _metrics(experiment, trajectory, record, None), dict.fromkeys(STEADY_KEYS,
                                                                             missing)
    return _metrics(experiment, trajectory, record, steady), {}


def _metrics(experiment: Any, trajectory: Any, record: RunRecord,
             steady_s: tuple[float, float] | None) -> dict[str, Any]:
    pivot = np.asarray(trajectory.robot.params.table_pivot_m, dtype=float)
    start, end = window_s(experiment, trajectory)
    settings = experiment.metrics
    channel = str(settings.get("contact_wrench", "contact0"))
    threshold = float(settings.get("contact_threshold_n", 0.5))
    metrics = tracking_metrics(record, pivot, start, end)
    metrics.update(contact_metrics(record, pivot, channel, threshold, start, end, steady_s))
    stiffness = experiment.gains.get("stiffness") if experiment.scheme == "impedance" else None
    if stiffness is not None:
        metrics["p_k_n_per_mm"] = dict(zip(WORLD_AXES, (float(v) for v in stiffness[:3])))
    return metrics


def compare_lines(names: list[str], metrics: dict[str, Any], experiments: list[Any]) -> list[str]:
    """Max deviation, max force and both ratios per axis beside the seed (section 3)."""
    paper = experiments[0].paper
    lines = ["", "seed 003 Test 2 per workpiece axis (max deviation mm / max force N / ratio "
             "N/mm), steady ratio per world axis:"]
    for name in [*names, "seed 003"]:
        m = metrics.get(name, {}) if name != "seed 003" else {
            "max_deviation_w_mm": paper.get("max_deviation_w_mm", {}),
            "max_force_w_n": paper.get("max_force_w_n", {}),
            "ratio_motion_n_per_mm": paper.get("ratio_motion_n_per_mm", {})}
        cells = []
        for axis in WORKPIECE_AXES:
            values = (m.get("max_deviation_w_mm", {}).get(axis),
                      m.get("max_force_w_n", {}).get(axis),
                      m.get("ratio_motion_n_per_mm", {}).get(axis))
            cells.append(" / ".join("-" if v is None else f"{v:.3g}" for v in values))
        steady = m.get("steady_ratio_n_per_mm")
        tail = "" if not steady else "  steady " + ", ".join(
            f"{a} {'-' if v is None else f'{v:.4g}'}" for a, v in steady.items())
        lines.append(f"{name:<26}" + "  ".join(f"{a}: {c:<20}" for a, c in
                                               zip(WORKPIECE_AXES, cells)) + tail)
    return lines


def plot(experiment: Any, trajectory: Any, record: RunRecord, path: Path) -> None:
    """Seed 003 Fig. 11-15 of one run (`compare_plot` of it alone)."""
    compare_plot([experiment], [SimpleNamespace(record=record, run=SimpleNamespace(
        trajectory=trajectory))], path)


def compare_plot(experiments: list[Any], executions: list[Any], path: Path) -> None:
    """Seed 003 Fig. 11-15 style: path in the XwYw plane, deviation and contact force per
    workpiece axis, the two angles' errors."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(2, 2, figsize=(13, 9))
    for i, (experiment, done) in enumerate(zip(experiments, executions)):
        r = done.record
        pivot = np.asarray(done.run.trajectory.robot.params.table_pivot_m, dtype=float)
        channel = str(experiment.metrics.get("contact_wrench", "contact0"))
        pw, pw_ref = workpiece_positions(r.truth_X, pivot), workpiece_positions(r.reference_X,
                                                                                pivot)
        force_w = workpiece_forces(contact_force(r, channel), r.truth_X[:, 4])
        if i == 0:
            axes[0, 0].plot(1e3 * pw_ref[:, 0], 1e3 * pw_ref[:, 1], "k--", lw=0.8,
                            label="reference")
        axes[0, 0].plot(1e3 * pw[:, 0], 1e3 * pw[:, 1], lw=0.8, label=experiment.name)
        for j, axis in enumerate(WORKPIECE_AXES):
            label = f"{experiment.name} {axis}"
            axes[0, 1].plot(r.t_s, 1e3 * (pw[:, j] - pw_ref[:, j]), lw=0.8, label=label)
            axes[1, 0].plot(r.t_s, force_w[:, j], lw=0.8, label=label)
        for j, angle in ((3, "theta"), (4, "alpha")):
            axes[1, 1].plot(r.t_s, np.degrees(r.truth_X[:, j] - r.reference_X[:, j]), lw=0.8,
                            label=f"{experiment.name} {angle}")
    for ax, (title, x, y) in zip(axes.flat, [
            ("Fig. 11: path on the XwYw plane", "Xw [mm]", "Yw [mm]"),
            ("Fig. 12: deviation per workpiece axis", "t [s]", "[mm]"),
            ("Fig. 13: contact force on the tool per workpiece axis", "t [s]", "[N]"),
            ("Fig. 15: orientation and table errors", "t [s]", "[deg]")]):
        ax.set(title=title, xlabel=x, ylabel=y)
        if ax.has_data():
            ax.legend(fontsize=6)
    save_figure(fig, path, dpi=100)
