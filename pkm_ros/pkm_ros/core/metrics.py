"""Metrics as pure functions of recorded arrays, and the dispatch to an experiment's set.

A metric set is a module ``pkm_ros.core.metric_sets.<kind>`` with
``compute(experiment, trajectory, record) -> dict`` (JSON-ready, units in the key names).
For records that may cover only part of a run (a short or truncated bag) it also has
``compute_window(experiment, trajectory, record) -> (values, unavailable)``, the metrics the
record supports and a one-line reason for each of the others, and
``needed_window_s(experiment, trajectory) -> (start_s, end_s)``, the span its metrics are
defined over; `window_metrics` combines them.
"""

from __future__ import annotations

import importlib
from dataclasses import dataclass
from pathlib import Path
from types import ModuleType
from typing import Any

import numpy as np

from pkm_ros.core.capabilities import PlottingMetricSet, WindowedMetricSet
from pkm_ros.core.config import number_or_text
from pkm_ros.core.errors import ConfigError
from pkm_ros.core.record import RunRecord


def settling_time_s(t_s: np.ndarray, error: np.ndarray, band: float, t_end_s: float) -> float:
    """Time after ``t_end_s`` from which |error| <= band holds to the end; inf if never."""
    after = t_s >= t_end_s - 1e-12
    outside = np.abs(error) > band
    if not np.any(after) or outside[-1]:
        return float("inf")
    violations = np.nonzero(outside & after)[0]
    if violations.size == 0:
        return 0.0
    return float(t_s[violations[-1] + 1] - t_end_s)


def max_finite(values: np.ndarray, empty: float | None) -> float | None:
    """The largest finite value of ``values`` (e.g. a loop-closure gap over a run), or
    ``empty`` when there is none."""
    finite = values[np.isfinite(values)]
    return float(np.max(finite)) if finite.size else empty


def reaches_s(t_s: np.ndarray, until_s: float) -> bool:
    """Whether samples ``t_s`` extend to ``until_s``, to within half a sample period.

    The last stamp of a run is a whole number of control periods, so it may fall short of
    the experiment's ``duration_s`` by up to half a period.
    """
    if t_s.size == 0:
        return False
    return float(t_s[-1]) >= until_s - _half_period_s(t_s) - 1e-12


def no_window_sample(t_s: np.ndarray, start_s: float, end_s: float) -> str | None:
    """Why a record with stamps ``t_s`` supports no metric of [start_s, end_s], or None if
    it holds a sample of it."""
    if np.any((t_s >= start_s - 1e-12) & (t_s <= end_s + 1e-12)):
        return None
    return (f"needs samples in t = {start_s:.4g}-{end_s:.4g} s; the record covers "
            f"{t_s[0]:.4g}-{t_s[-1]:.4g} s")


def _half_period_s(t_s: np.ndarray) -> float:
    return 0.5 * float(np.median(np.diff(t_s))) if t_s.size > 1 else 0.0


@dataclass(frozen=True)
class WindowMetrics:
    """An experiment's metrics on a record that may cover only part of the run.

    Attributes:
        values: The metrics the record supports (JSON-ready); for a complete record, the
            same as `experiment_metrics`.
        unavailable: Metric name -> one-line reason it needs more than was recorded.
        recorded_s: First and last sample time of the record [s].
        duration_s: The experiment's ``duration_s`` [s].
        needed_s: (start, end) of the span the metric set is defined over [s].
        partial: The record misses part of the run or of that span, or a metric.
    """

    values: dict[str, Any]
    unavailable: dict[str, str]
    recorded_s: tuple[float, float]
    duration_s: float
    needed_s: tuple[float, float]
    partial: bool


def metric_set(experiment: Any) -> ModuleType:
    """The module of the experiment's metric set (``metrics.kind``, default ``p2p``)."""
    kind = experiment.metrics.get("kind", "p2p")
    if not isinstance(kind, str) or not kind.isidentifier():
        raise ConfigError(f"{experiment.name}.metrics.kind: invalid metric set {kind!r}")
    try:
        return importlib.import_module(f"pkm_ros.core.metric_sets.{kind}")
    except ModuleNotFoundError:
        raise ConfigError(f"{experiment.name}.metrics.kind: unknown metric set {kind!r}") from None


def plant_metrics(record: RunRecord) -> dict[str, Any]:
    """What every run reports beside its metric set: the peak loop-closure (internal) force,
    the peak motor current where the actuators have electrics, and the ratings summary
    (steps over each rating, peak ratio, its actuator) where the robot rates them."""
    metrics: dict[str, Any] = {}
    if record.internal_force.size:
        metrics["peak_internal_force_n"] = float(np.max(np.abs(record.internal_force)))
    if record.motor_current.size:
        metrics["peak_motor_current_a"] = float(np.max(np.abs(record.motor_current)))
    ratings = {key.removeprefix("rating_"): number_or_text(value)
               for key, value in record.status.items() if key.startswith("rating_")}
    if ratings:
        metrics["ratings"] = ratings
    return metrics


def experiment_metrics(experiment: Any, trajectory: Any, record: RunRecord) -> dict[str, Any]:
    """The metrics an experiment asks for, and the plant's (`plant_metrics`)."""
    return {**metric_set(experiment).compute(experiment, trajectory, record),
            **plant_metrics(record)}


def window_metrics(experiment: Any, trajectory: Any, record: RunRecord) -> WindowMetrics:
    """The experiment's metrics that ``record`` supports, and why the others are missing.

    Raises:
        ConfigError: The metric settings themselves are invalid (as `experiment_metrics`).
    """
    module = metric_set(experiment)
    duration_s = float(experiment.duration_s)
    if isinstance(module, WindowedMetricSet):
        values, unavailable = module.compute_window(experiment, trajectory, record)
        start_s, end_s = module.needed_window_s(experiment, trajectory)
    else:  # a metric set that only knows complete runs
        values, unavailable = module.compute(experiment, trajectory, record), {}
        start_s, end_s = 0.0, duration_s
    values = {**values, **plant_metrics(record)}
    t = record.t_s
    partial = (bool(unavailable) or not reaches_s(t, max(end_s, duration_s))
               or float(t[0]) > max(start_s, 0.0) + _half_period_s(t))
    return WindowMetrics(values, unavailable, (float(t[0]), float(t[-1])), duration_s,
                         (float(start_s), float(end_s)), partial)


def experiment_plot(experiment: Any, trajectory: Any, record: RunRecord, path: Path) -> None:
    """Write the metric set's paper-style figure of one run to ``path`` (PNG)."""
    module = metric_set(experiment)
    if not isinstance(module, PlottingMetricSet):
        raise ConfigError(f"{experiment.name}: metric set '{module.__name__.rsplit('.', 1)[-1]}'"
                          " has no single-run figure")
    module.plot(experiment, trajectory, record, path)
