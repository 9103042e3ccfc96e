"""Metrics as pure functions of recorded arrays, and the dispatch to an experiment's set.

A metric set is a module ``pkm_ros.core.metric_sets.<kind>`` with
``compute(experiment, trajectory, record) -> dict`` (JSON-ready, units in the key names).
"""

from __future__ import annotations

import importlib
from pathlib import Path
from types import ModuleType
from typing import Any

import numpy as np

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


def metric_set(experiment: Any) -> ModuleType:
    """The module of the experiment's metric set (``metrics.kind``, default ``p2p``)."""
    kind = experiment.metrics.get("kind", "p2p")
    if not isinstance(kind, str) or not kind.isidentifier():
        raise ConfigError(f"{experiment.name}.metrics.kind: invalid metric set {kind!r}")
    try:
        return importlib.import_module(f"pkm_ros.core.metric_sets.{kind}")
    except ModuleNotFoundError:
        raise ConfigError(f"{experiment.name}.metrics.kind: unknown metric set {kind!r}") from None


def experiment_metrics(experiment: Any, trajectory: Any, record: RunRecord) -> dict[str, Any]:
    """The metrics an experiment asks for."""
    return metric_set(experiment).compute(experiment, trajectory, record)


def experiment_plot(experiment: Any, trajectory: Any, record: RunRecord, path: Path) -> None:
    """Write the metric set's paper-style figure of one run to ``path`` (PNG)."""
    module = metric_set(experiment)
    if not hasattr(module, "plot"):
        raise ConfigError(f"{experiment.name}: metric set '{module.__name__.rsplit('.', 1)[-1]}'"
                          " has no single-run figure")
    module.plot(experiment, trajectory, record, path)
