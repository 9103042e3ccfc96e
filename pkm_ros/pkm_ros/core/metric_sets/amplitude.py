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
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np

from pkm_ros.core.errors import ConfigError
from pkm_ros.core.record import RunRecord


def compute(experiment: Any, trajectory: Any, record: RunRecord) -> dict[str, Any]:
    """Amplitude metrics with the experiment's ``metrics.skip_s`` (default one period)."""
    settings = experiment.metrics
    if "skip_s" in settings:
        skip_s = float(settings["skip_s"])
    else:
        frequency = np.asarray(getattr(trajectory, "frequency_hz", [0.0]), dtype=float)
        driven = frequency[frequency > 0.0]
        skip_s = 1.0 / float(np.min(driven)) if driven.size else 0.0
    offset = np.asarray(getattr(trajectory, "offset", np.zeros(record.truth_X.shape[1])), float)
    return amplitude_metrics(record, skip_s, offset)


def amplitude_metrics(record: RunRecord, skip_s: float,
                      offset: np.ndarray | None = None) -> dict[str, Any]:
    """The metrics of the module docstring over t >= skip_s (a JSON-ready dict)."""
    if not (np.isfinite(skip_s) and skip_s >= 0.0):
        raise ConfigError(f"metrics.skip_s: must be >= 0, got {skip_s}")
    t = record.t_s
    window = t >= skip_s - 1e-12
    if np.count_nonzero(window) < 2:
        raise ConfigError(f"metrics.skip_s: {skip_s:g} s leaves no samples (run ends at "
                          f"{t[-1]:.4f} s)")
    desired = record.reference_X[window]
    actual = record.truth_X[window]
    n_task = desired.shape[1]
    c = np.zeros(n_task) if offset is None else np.asarray(offset, dtype=float)
    result: dict[str, Any] = {
        "skip_s": float(skip_s),
        "amplitude_desired": {}, "amplitude_actual": {}, "amplitude_error_pct": {},
        "peak_to_peak_error": {}, "peak_to_peak_error_pct": {}, "max_tracking_error": {},
    }
    for j, axis in enumerate(record.task_names):
        a_d = float(np.max(np.abs(desired[:, j] - c[j])))
        a_a = float(np.max(np.abs(actual[:, j] - c[j])))
        p_d = float(np.max(desired[:, j]) - np.min(desired[:, j]))
        p_a = float(np.max(actual[:, j]) - np.min(actual[:, j]))
        result["amplitude_desired"][axis] = a_d
        result["amplitude_actual"][axis] = a_a
        result["amplitude_error_pct"][axis] = abs(a_d - a_a) / a_d * 100.0 if a_d > 0 else None
        result["peak_to_peak_error"][axis] = abs(p_d - p_a)
        result["peak_to_peak_error_pct"][axis] = abs(p_d - p_a) / p_d * 100.0 if p_d > 0 \
            else None
        result["max_tracking_error"][axis] = float(np.max(np.abs(desired[:, j] - actual[:, j])))
    gaps = record.loop_gap_m[np.isfinite(record.loop_gap_m)]
    result["max_loop_closure_gap_m"] = float(np.max(gaps)) if gaps.size else None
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
    return result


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
    fig.tight_layout()
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, dpi=100)
    plt.close(fig)
