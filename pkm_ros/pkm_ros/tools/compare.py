"""``pkm compare``: run several experiments and set their metrics side by side.

The metric set of the first experiment decides the table's extras and the figure: a metric
set module may define ``compare_lines(names, metrics, experiments) -> list[str]`` and
``compare_plot(experiments, executions, path)``.
"""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

from pkm_ros.core.capabilities import ComparingMetricSet, ComparisonFigureMetricSet
from pkm_ros.core.errors import ConfigError
from pkm_ros.core.experiment import load_experiment
from pkm_ros.core.metrics import experiment_metrics, metric_set
from pkm_ros.tools.report import calibrated_line, flatten, format_rows
from pkm_ros.tools.reproduce_claims import is_experimental
from pkm_ros.tools.run import Execution, execute


def compare(names: list[str], layout: str = "composed", json_path: Path | None = None,
            plot_path: Path | None = None, duration_s: float | None = None) -> dict[str, Any]:
    """Run each experiment, print the comparison, write JSON and figure; return the metrics."""
    originals = [load_experiment(n) for n in names]
    experiments = [e.with_overrides(duration_s=duration_s) for e in originals]
    kinds = {e.metrics.get("kind", "p2p") for e in experiments}
    if len(kinds) != 1:
        raise ConfigError(f"compare: experiments use different metric sets ({', '.join(kinds)})")
    executions: list[Execution] = []
    results: dict[str, Any] = {}
    for experiment in experiments:
        done = execute(experiment, layout)
        if not done.ok:
            raise ConfigError(f"compare: {experiment.name} stopped: {done.message}")
        print(f"{experiment.name}: {done.steps} steps, {layout} layout, real-time factor "
              f"{done.real_time_factor:.2f}" + (f", bag {done.bag}" if done.bag else ""))
        executions.append(done)
        results[experiment.name] = experiment_metrics(experiment, done.run.trajectory,
                                                      done.record)
    module = metric_set(experiments[0])
    flat = {name: flatten(metrics) for name, metrics in results.items()}
    keys = list(dict.fromkeys(k for f in flat.values() for k in f))
    rows = [("metric", *results)] + [(k, *(f.get(k) for f in flat.values())) for k in keys]
    print(format_rows(rows))
    # The paper's figures stand only beside complete runs of the papers' own experiments.
    shortened = [e.name for e, o in zip(experiments, originals) if e.duration_s != o.duration_s]
    if shortened:
        print(f"(paper figures not shown: {', '.join(shortened)} shortened by --duration)")
    elif isinstance(module, ComparingMetricSet):
        for line in module.compare_lines(list(results), results, experiments):
            print(line)
        for experiment in experiments:
            calibrated = calibrated_line(experiment.name)
            if calibrated:
                print(calibrated)
            if is_experimental(experiment.paper):
                print(f"experimental: the paper's figures beside {experiment.name} were "
                      f"measured on hardware ({experiment.paper['source']})")
    if json_path is not None:
        json_path.write_text(json.dumps(results, indent=2) + "\n")
    if plot_path is not None:
        if not isinstance(module, ComparisonFigureMetricSet):
            raise ConfigError(f"compare: metric set {module.__name__} has no comparison figure")
        module.compare_plot(experiments, executions, plot_path)
        print(f"plot: {plot_path}")
    return results
