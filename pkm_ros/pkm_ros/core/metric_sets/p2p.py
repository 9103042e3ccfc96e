"""Point-to-point metrics of seed 001 section V (Table II).

After the motion ends at t_end, the settling time of an axis is the first instant from which
|X - X_target| stays within the band until the end of the record; the end-point error is the
largest |X - X_target| over the final window. Both come from the plant's truth pose (the
paper's independent laser measurement).
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np

from pkm_ros.core.errors import ConfigError
from pkm_ros.core.metrics import settling_time_s
from pkm_ros.core.record import RunRecord


def plot(experiment: Any, trajectory: Any, record: RunRecord, path: Path) -> None:
    """Seed 001 Fig. 6-14 views of one run."""
    from pkm_ros.core.plots import p2p_figure

    p2p_figure(record, trajectory.waypoints[-1], trajectory.duration_s,
               float(experiment.metrics.get("settling_band_m", 1e-5)), path,
               f"{experiment.name} ({experiment.rate_hz:g} Hz)")


def compute(experiment: Any, trajectory: Any, record: RunRecord) -> dict[str, Any]:
    """p2p metrics with the experiment's band and window (defaults: 10 um, 10 ms)."""
    settings = experiment.metrics
    return p2p_metrics(record, trajectory.waypoints[-1], trajectory.duration_s,
                       float(settings.get("settling_band_m", 1e-5)),
                       float(settings.get("endpoint_window_s", 0.01)))


def p2p_metrics(record: RunRecord, target_X: np.ndarray, motion_end_s: float,
                band_m: float, endpoint_window_s: float) -> dict[str, Any]:
    """Seed 001 Table II metrics plus joint tracking and actuator effort.

    Returns:
        settling_time_ms {axis}, endpoint_error_um {axis}, rms_joint_error_um {actuator},
        peak_joint_error_um {actuator}, peak_force_n {actuator}, max_loop_closure_gap_m.
        Joint errors are reference minus encoder (the paper's Fig. 10).
    """
    if band_m <= 0.0 or endpoint_window_s <= 0.0:
        raise ConfigError("metrics: settling_band_m and endpoint_window_s must be > 0")
    t = record.t_s
    if t[-1] < motion_end_s:
        raise ConfigError(f"metrics: the run ({t[-1]:.4f} s) ends before the motion "
                          f"({motion_end_s:.4f} s)")
    error = record.truth_X - target_X
    window = t >= t[-1] - endpoint_window_s - 1e-12
    joint_error = record.reference_q - record.encoder
    gaps = record.loop_gap_m[np.isfinite(record.loop_gap_m)]
    return {
        "settling_time_ms": {axis: 1e3 * settling_time_s(t, error[:, i], band_m, motion_end_s)
                             for i, axis in enumerate(record.task_names)},
        "endpoint_error_um": {axis: 1e6 * float(np.max(np.abs(error[window, i])))
                              for i, axis in enumerate(record.task_names)},
        "rms_joint_error_um": {name: 1e6 * float(np.sqrt(np.mean(joint_error[:, i] ** 2)))
                               for i, name in enumerate(record.actuator_names)},
        "peak_joint_error_um": {name: 1e6 * float(np.max(np.abs(joint_error[:, i])))
                                for i, name in enumerate(record.actuator_names)},
        "peak_force_n": {name: float(np.max(np.abs(record.effort[:, i])))
                         for i, name in enumerate(record.actuator_names)},
        "max_loop_closure_gap_m": float(np.max(gaps)) if gaps.size else float("nan"),
    }
