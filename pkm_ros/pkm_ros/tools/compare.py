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
from pkm_ros.tools.report import calibrated_line, flatten, format_rows, timing_figures
from pkm_ros.tools.reproduce_claims import is_experimental
from pkm_ros.tools.run import Execution, execute


def compare(names: list[str], layout: str = "composed", json_path: Path | None = None,
            plot_path: Path | None = None, duration_s: float | None = None,
            timings: tuple[str, ...] = ()) -> dict[str, Any]:
    """Run each experiment, print the comparison, write JSON and figure; return the metrics.

    ``timings`` (e.g. lockstep and realtime): run each experiment once in each mode, side by
    side (columns ``NAME [MODE]``, with the real-time statistics as rows); empty: each in
    its own mode."""
    by_file = [load_experiment(n) for n in names]
    originals = [e for e in by_file for _ in (timings or (None,))]
    experiments = [e.with_overrides(duration_s=duration_s, timing=t)
                   for e in by_file for t in (timings or (None,))]
    kinds = {e.metrics.get("kind", "p2p") for e in experiments}
    if len(kinds) != 1:
        raise ConfigError(f"compare: experiments use different metric sets ({', '.join(kinds)})")
    executions: list[Execution] = []
    results: dict[str, Any] = {}
    for experiment in experiments:
        column = f"{experiment.name} [{experiment.timing}]" if len(timings) > 1 else \
            experiment.name
        done = execute(experiment, layout)
        if not done.ok:
            raise ConfigError(f"compare: {column} stopped: {done.message}")
        print(f"{column}: {done.steps} steps, {layout} layout, real-time factor "
              f"{done.real_time_factor:.2f}" + (f", bag {done.bag}" if done.bag else ""))
        executions.append(done)
        results[column] = experiment_metrics(experiment, done.run.trajectory, done.record)
        if done.timing is not None:
            results[column]["timing"] = timing_figures(done.timing)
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
