"""Text tables of a run's metrics beside the paper's figures."""

from __future__ import annotations

import json
import math
from pathlib import Path
from typing import TYPE_CHECKING, Any

if TYPE_CHECKING:
    from pkm_ros.core.experiment import Experiment
    from pkm_ros.core.metrics import WindowMetrics
    from pkm_ros.core.record import RunRecord
    from pkm_ros.core.trajectories.base import ReferenceTrajectory


def _fmt(value: Any) -> str:
    if value is None:
        return "-"
    if isinstance(value, float):
        if math.isinf(value):
            return "never"
        if math.isnan(value):
            return "n/a"
        return f"{value:.4g}" if abs(value) < 1e4 else f"{value:.3e}"
    return str(value)


def flatten(metrics: dict[str, Any]) -> dict[str, Any]:
    """{"a": {"x": 1}, "b": 2} -> {"a.x": 1, "b": 2}."""
    flat: dict[str, Any] = {}
    for key, value in metrics.items():
        if isinstance(value, dict):
            flat.update({f"{key}.{axis}": component for axis, component in value.items()})
        else:
            flat[key] = value
    return flat


def format_rows(rows: list[tuple[Any, ...]]) -> str:
    """Left-aligned columns; the first row is the header."""
    cells = [[_fmt(c) if i else str(c) for i, c in enumerate(row)] for row in rows]
    cells[0] = [str(c) for c in rows[0]]
    widths = [max(len(row[i]) for row in cells) for i in range(len(cells[0]))]
    lines = ["  ".join(cell.ljust(w) for cell, w in zip(cells[0], widths)),
             "  ".join("-" * w for w in widths)]
    lines += ["  ".join(cell.ljust(w) for cell, w in zip(row, widths)) for row in cells[1:]]
    return "\n".join(lines)


def metrics_table(title: str, metrics: dict[str, Any], paper: dict[str, Any] | None) -> str:
    """One row per metric component: ours, and the paper's where it gives one (no paper
    column when ``paper`` is None)."""
    ours = flatten(metrics)
    if paper is None:
        return title + "\n" + format_rows([("metric", "ours"), *ours.items()])
    theirs = flatten(paper)
    rows = [("metric", "ours", "paper")] + [(k, v, theirs.get(k)) for k, v in ours.items()]
    return title + "\n" + format_rows(rows)


def _s(value: float) -> str:
    return f"{value:.4g}"


def coverage_lines(result: WindowMetrics, kind: str, what: str = "the bag") -> list[str]:
    """What a partial record (``what``: the bag, the run) covers and, one line each, the
    metrics it cannot give and why."""
    (t0, t1), (start, end) = result.recorded_s, result.needed_s
    line = (f"partial: {what} covers t = {_s(t0)}-{_s(t1)} s of the experiment's "
            f"duration_s = {_s(result.duration_s)} s (as run)")
    if end > t1 + 1e-9 or start < t0 - 1e-9:  # stamps are whole nanoseconds
        line += f"; its {kind} metrics are defined over t = {_s(start)}-{_s(end)} s"
    return [line] + [f"unavailable: {name} {reason}"
                     for name, reason in result.unavailable.items()]


def print_metrics(experiment: Experiment, trajectory: ReferenceTrajectory, record: RunRecord,
                  metrics_json: Path | None, plot: Path | None, what: str) -> None:
    """Print the run's metrics (beside the paper's for a complete run; for a partial one, the
    window it covers and why the missing metrics are missing); write the JSON and figure.

    Args:
        what: What the record is, for the partial notice ("the bag", "the run").
    """
    from pkm_ros.core.metrics import experiment_plot, metric_set, window_metrics

    result = window_metrics(experiment, trajectory, record)
    metrics = result.values
    if result.partial:
        kind = metric_set(experiment).__name__.rsplit(".", 1)[-1]
        print("\n".join(coverage_lines(result, kind, what)))
        t0, t1 = result.recorded_s
        # The paper's figures are for the whole run: beside a part of it they would mislead.
        print(metrics_table(f"{experiment.name} over the recorded t = {t0:.4g}-{t1:.4g} s",
                            metrics, None))
        metrics = {**metrics, "partial": {
            "recorded_s": list(result.recorded_s), "duration_s": result.duration_s,
            "needed_s": list(result.needed_s), "unavailable": result.unavailable}}
    elif experiment.paper:
        source = experiment.paper.get("source", "the paper")
        print(metrics_table(f"{experiment.name} (paper figures: {source})", metrics,
                            experiment.paper))
    else:
        print(metrics_table(f"{experiment.name} (no paper figures for this experiment)",
                            metrics, None))
    if metrics_json is not None:
        Path(metrics_json).write_text(json.dumps(metrics, indent=2) + "\n")
    if plot is not None:
        experiment_plot(experiment, trajectory, record, Path(plot))
        print(f"plot: {plot}")


def report(bag: Path, metrics_json: Path | None = None, plot: Path | None = None) -> int:
    """Metrics table (and optionally JSON and the figure) of a recorded run, from the bag alone.

    A bag that covers only part of the run (a short reference bag, a recorder killed and
    reindexed) gives the metrics its window supports, says which window it covers and which
    metrics it cannot give and why; its JSON then has a ``partial`` entry saying the same.

    Returns:
        0, or 1 when the recorded run had stopped on an error.
    """
    import tempfile

    from pkm_ros.bags.contents import bag_experiment
    from pkm_ros.bags.reader import read_record
    from pkm_ros.core.robots import load_robot
    from pkm_ros.core.trajectories import build_trajectory

    with tempfile.TemporaryDirectory(prefix="pkm-report-") as workdir:
        experiment, _ = bag_experiment(Path(bag), Path(workdir))
    robot = load_robot(experiment.robot)
    trajectory = build_trajectory(experiment.trajectory, robot)
    record = read_record(Path(bag), robot.task_names, robot.command_kind)
    print(f"{experiment.name}: {robot.name}, {experiment.scheme}, {experiment.rate_hz:g} Hz, "
          f"{len(record.t_s) - 1} steps recorded (bag: {bag})")
    level = record.status.get("level")
    if level is None:
        print("pkm: the bag holds no end-of-run status (its recorder stopped before the run "
              "ended?)")
    elif level != "OK":
        print(f"pkm: the recorded run stopped: {record.status.get('message', 'no message')}")
    print_metrics(experiment, trajectory, record, metrics_json, plot, "the bag")
    return 1 if level not in (None, "OK") else 0
