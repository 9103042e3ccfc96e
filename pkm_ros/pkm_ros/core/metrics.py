"""Metrics as pure functions of recorded arrays, and the dispatch to an experiment's set.

A metric set is a module ``pkm_ros.core.metric_sets.<kind>`` with
``compute(experiment, trajectory, record) -> dict`` (JSON-ready, units in the key names).
"""

from __future__ import annotations

import importlib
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


def experiment_metrics(experiment: Any, trajectory: Any, record: RunRecord) -> dict[str, Any]:
    """The metrics an experiment asks for (``metrics.kind``, default ``p2p``)."""
    kind = experiment.metrics.get("kind", "p2p")
    if not isinstance(kind, str) or not kind.isidentifier():
        raise ConfigError(f"{experiment.name}.metrics.kind: invalid metric set {kind!r}")
    try:
        module = importlib.import_module(f"pkm_ros.core.metric_sets.{kind}")
    except ModuleNotFoundError:
        raise ConfigError(f"{experiment.name}.metrics.kind: unknown metric set {kind!r}") from None
    return module.compute(experiment, trajectory, record)
