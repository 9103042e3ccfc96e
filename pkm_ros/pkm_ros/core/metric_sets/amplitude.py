"""Amplitude metrics of seed 000 section 4 (eq 52 and the peak-to-peak standard).

Over the evaluation window t >= skip_s (default: one period of the slowest driven DOF, so the
start transient is excluded), per task DOF j, with the desired X_d = ``record.reference_X``
and the actual X_a = ``record.truth_X`` (the plant's true platform pose) and c_j the
trajectory's offset (0 when it has none):
    A_d = max |X_d - c|,  A_a = max |X_a - c|                     ("maximum amplitude")
    amplitude_error_pct = |A_d - A_a| / A_d * 100                          (eq 52)
    P_d = max X_d - min X_d,  P_a = max X_a - min X_a               (peak-to-peak amplitudes)
    peak_to_peak_error = |P_d - P_a|  [m or rad],  peak_to_peak_error_pct = that / P_d * 100
    max_tracking_error = max |X_d - X_a|  [m or rad] (shows phase lag, which eq 52 ignores)
DOF with A_d = 0 (not driven) get None for the percentages. Also: the largest loop-closure
gap [m], the peak |motor current| [A] (the controller's recorded ``current_*`` states, i.e.
the drives' measurements; None if the scheme records none), the largest |voltage command| [V].

The amplitudes are taken from skip_s to the end of the run: a record with fewer than two
samples from skip_s on (a short bag) or that stops before the run's end (a truncated one)
does not give them. max_tracking_error then covers the recorded part of the window (if it
holds two samples), and the gap, current and voltage figures cover the recorded samples.
"""

from __future__ import annotations

from pathlib import Path
from types import SimpleNamespace
from typing import Any

import numpy as np

from pkm_ros.core.errors import ConfigError
from pkm_ros.core.metrics import max_finite, reaches_s
from pkm_ros.core.plots import save_figure
from pkm_ros.core.record import RunRecord


def _settings(experiment: Any, trajectory: Any, n_task: int) -> tuple[float, np.ndarray]:
    """skip_s (``metrics.skip_s``, default one period of the slowest driven DOF) and the
    trajectory's offset."""
    settings = experiment.metrics
    if "skip_s" in settings:
        skip_s = float(settings["skip_s"])
    else:
        frequency = np.asarray(getattr(trajectory, "frequency_hz", [0.0]), dtype=float)
        driven = frequency[frequency > 0.0]
        skip_s = 1.0 / float(np.min(driven)) if driven.size else 0.0
    offset = np.asarray(getattr(trajectory, "offset", np.zeros(n_task)), float)
    return skip_s, offset


def compute(experiment: Any, trajectory: Any, record: RunRecord) -> dict[str, Any]:
    """Amplitude metrics with the experiment's ``metrics.skip_s`` (default one period)."""
    skip_s, offset = _settings(experiment, trajectory, record.truth_X.shape[1])
    return amplitude_metrics(record, skip_s, offset)


def compute_window(experiment: Any, trajectory: Any,
                   record: RunRecord) -> tuple[dict[str, Any], dict[str, str]]:
    """The amplitude metrics ``record`` supports, and why the others are missing."""
    skip_s, offset = _settings(experiment, trajectory, record.truth_X.shape[1])
    return amplitude_window_metrics(record, skip_s, offset, float(experiment.duration_s))


def needed_window_s(experiment: Any, trajectory: Any) -> tuple[float, float]:
    """From skip_s to the end of the trajectory (the evaluated part of the sinusoid)."""
    skip_s, _ = _settings(experiment, trajectory, 0)
    end_s = float(getattr(trajectory, "duration_s", experiment.duration_s))
    return skip_s, max(skip_s, end_s)


def plot(experiment: Any, trajectory: Any, record: RunRecord, path: Path) -> None:
    """Seed 000 Fig. 5-6 views of one run (`compare_plot` of it alone)."""
    compare_plot([experiment], [SimpleNamespace(record=record)], path)


def amplitude_metrics(record: RunRecord, skip_s: float,
                      offset: np.ndarray | None = None) -> dict[str, Any]:
    """The metrics of the module docstring over t >= skip_s (a JSON-ready dict), ``record``
    being the whole run.

    Raises:
        ConfigError: skip_s is negative or leaves fewer than two samples.
    """
    _check(skip_s)
    t = record.t_s
    if np.count_nonzero(t >= skip_s - 1e-12) < 2:
        raise ConfigError(f"metrics.skip_s: {skip_s:g} s leaves no samples (run ends at "
                          f"{t[-1]:.4f} s)")
    values, _ = amplitude_window_metrics(record, skip_s, offset, float(t[-1]))
    return values


def _check(skip_s: float) -> None:
    if not (np.isfinite(skip_s) and skip_s >= 0.0):
        raise ConfigError(f"metrics.skip_s: must be >= 0, got {skip_s}")


def amplitude_window_metrics(record: RunRecord, skip_s: float, offset: np.ndarray | None,
                             run_end_s: float) -> tuple[dict[str, Any], dict[str, str]]:
    """`amplitude_metrics` of a record that may stop before ``run_end_s``, the end of the run.

    Returns:
        The metrics the record supports (in `amplitude_metrics`' order) and, for each one
        missing, the reason.

    Raises:
        ConfigError: skip_s is negative.
    """
    _check(skip_s)
    t = record.t_s
    window = t >= skip_s - 1e-12
    in_window = np.count_nonzero(window) >= 2
    end_s = float(t[-1])
    amplitudes = ("amplitude_desired", "amplitude_actual", "amplitude_error_pct",
                  "peak_to_peak_error", "peak_to_peak_error_pct")
    result: dict[str, Any] = {"skip_s": float(skip_s)}
    unavailable: dict[str, str] = {}
    if not in_window:
        reason = f"needs samples from skip_s = {skip_s:.4g} s on; the record ends at {end_s:.4g} s"
        unavailable.update(dict.fromkeys((*amplitudes, "max_tracking_error"), reason))
    else:
        desired = record.reference_X[window]
        actual = record.truth_X[window]
        n_task = desired.shape[1]
        c = np.zeros(n_task) if offset is None else np.asarray(offset, dtype=float)
        per_axis: dict[str, dict[str, Any]] = {key: {} for key in amplitudes}
        tracking: dict[str, float] = {}
        for j, axis in enumerate(record.task_names):
            a_d = float(np.max(np.abs(desired[:, j] - c[j])))
            a_a = float(np.max(np.abs(actual[:, j] - c[j])))
            p_d = float(np.max(desired[:, j]) - np.min(desired[:, j]))
            p_a = float(np.max(actual[:, j]) - np.min(actual[:, j]))
            per_axis["amplitude_desired"][axis] = a_d
            per_axis["amplitude_actual"][axis] = a_a
            per_axis["amplitude_error_pct"][axis] = abs(a_d - a_a) / a_d * 100.0 if a_d > 0 \
                else None
            per_axis["peak_to_peak_error"][axis] = abs(p_d - p_a)
            per_axis["peak_to_peak_error_pct"][axis] = abs(p_d - p_a) / p_d * 100.0 if p_d > 0 \
                else None
            tracking[axis] = float(np.max(np.abs(desired[:, j] - actual[:, j])))
        if reaches_s(t, run_end_s):
            result.update(per_axis)
        else:
            unavailable.update(dict.fromkeys(amplitudes, (
                f"needs t = {skip_s:.4g} s to the end of the run ({run_end_s:.4g} s); the "
                f"record ends at {end_s:.4g} s")))
        result["max_tracking_error"] = tracking
    result["max_loop_closure_gap_m"] = max_finite(record.loop_gap_m, None)
    columns = [i for i, name in enumerate(record.controller_state_names)
               if name.startswith("current_") and not name.startswith("current_ref_")]
    states = record.controller_state
    if columns and states.size:
        currents = states[:, columns]
        currents = currents[np.isfinite(currents).all(axis=1)]
        result["peak_motor_current_a"] = float(np.max(np.abs(currents))) if currents.size \
            else None
    else:
        result["peak_motor_current_a"] = None
    commands = record.command[np.isfinite(record.command).all(axis=1)]
    result["max_abs_voltage_v"] = float(np.max(np.abs(commands))) if commands.size else None
    return result, unavailable


def compare_plot(experiments: list[Any], executions: list[Any], path: Path) -> None:
    """Seed 000 Fig. 5-6 style: desired vs actual per DOF, and the error per DOF, per run."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    names = executions[0].record.task_names
    fig, axes = plt.subplots(4, 3, figsize=(15, 12), squeeze=False)
    for j, axis in enumerate(names):
        scale, unit = (1e3, "mm") if axis in ("x", "y", "z") else (180.0 / np.pi, "deg")
        top, bottom = axes[2 * (j // 3), j % 3], axes[2 * (j // 3) + 1, j % 3]
        record = executions[0].record
        top.plot(record.t_s, record.reference_X[:, j] * scale, "k--", lw=1.0, label="desired")
        for experiment, done in zip(experiments, executions):
            r = done.record
            top.plot(r.t_s, r.truth_X[:, j] * scale, lw=0.9, label=experiment.name)
            bottom.plot(r.t_s, (r.reference_X[:, j] - r.truth_X[:, j]) * scale, lw=0.9,
                        label=experiment.name)
        top.set(title=f"{axis}: desired vs actual", ylabel=f"{axis} [{unit}]")
        bottom.set(title=f"{axis}: error", xlabel="t [s]", ylabel=f"error [{unit}]")
        top.legend(fontsize=7)
    save_figure(fig, path, dpi=100)
