"""Text tables of a run's metrics beside the paper's figures, and ``pkm report``.

``pkm report BAG`` also says which node(s) published the commands that drove the run (the
recorder's custom data ``pkm/command_publishers``) and how many commands the plant rejected,
with the last reason. The paper's figures are printed only for a complete run of the
experiment's own controller node(s) (a variant with another trajectory or gains has no
paper figures unless it inherits them: see ``core.experiment``).
"""

from __future__ import annotations

import json
import math
import re
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING, Any

if TYPE_CHECKING:
    from pkm_ros.core.experiment import Experiment
    from pkm_ros.core.metrics import WindowMetrics
    from pkm_ros.core.record import RunRecord
    from pkm_ros.core.trajectories.base import ReferenceTrajectory


# Custom data the recorder writes at close: the command publishers' node names, comma-separated
# (nodes.recorder_node.COMMAND_PUBLISHERS; not imported: report runs without rclpy). The bare
# key is read too.
COMMAND_PUBLISHERS = "pkm/command_publishers"
_COMMAND_PUBLISHERS_KEYS = (COMMAND_PUBLISHERS, "command_publishers")
_REJECTION = re.compile(r"command at t = (?P<t>\S+) s rejected: (?P<reason>.*); holding the "
                        r"last safe command", re.DOTALL)
PLANT_STATUS = "plant"  # the plant's /diagnostics status name
WARN = 1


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
    from pkm_ros.tools.reproduce_claims import is_experimental

    theirs = flatten({k: v for k, v in paper.items() if k != "source"})
    header = "paper (experimental)" if is_experimental(paper) else "paper"
    rows = [("metric", "ours", header)] + [(k, v, theirs.get(k)) for k, v in ours.items()]
    return title + "\n" + format_rows(rows)


def calibrated_line(name: str) -> str | None:
    """``calibrated: why`` for an experiment whose agreement with the paper was calibrated in
    (config/reproduce/claims.yaml), else None."""
    from pkm_ros.tools.reproduce_claims import calibrated_experiments

    why = calibrated_experiments().get(name)
    return f"calibrated: {name}'s agreement with the paper ({why})" if why else None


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
                  metrics_json: Path | None, plot: Path | None, what: str,
                  paper_withheld: str | None = None,
                  timing: dict[str, Any] | None = None) -> None:
    """Print the run's metrics (beside the paper's for a complete run; for a partial one, the
    window it covers and why the missing metrics are missing); write the JSON and figure.

    Args:
        what: What the record is, for the partial notice ("the bag", "the run").
        paper_withheld: Why the paper's figures do not apply to this run (not the
            experiment's own controller); None: they apply.
        timing: A real-time run's statistics, written to the JSON as its ``timing``
            section.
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
    elif experiment.paper and paper_withheld is not None:
        print(metrics_table(f"{experiment.name} (paper figures not shown: {paper_withheld})",
                            metrics, None))
    elif experiment.paper:
        source = experiment.paper.get("source", "the paper")
        print(metrics_table(f"{experiment.name} (paper figures: {source})", metrics,
                            experiment.paper))
        calibrated = calibrated_line(experiment.name)
        if calibrated:
            print(calibrated)
    else:
        print(metrics_table(f"{experiment.name} (no paper figures for this experiment)",
                            metrics, None))
    if timing is not None:
        metrics = {**metrics, "timing": timing}
    if metrics_json is not None:
        Path(metrics_json).write_text(json.dumps(metrics, indent=2) + "\n")
    if plot is not None:
        experiment_plot(experiment, trajectory, record, Path(plot))
        print(f"plot: {plot}")


def command_publishers(data: dict[str, str]) -> tuple[str, ...] | None:
    """The node names the recorder saw publishing commands (custom data
    ``pkm/command_publishers``), or None for a bag recorded before it stored them.

    A leading ``/`` (the root namespace) is dropped: ``/controller`` is ``controller``.
    """
    for key in _COMMAND_PUBLISHERS_KEYS:
        value = data.get(key)
        if value is not None:
            names = (n.strip() for n in str(value).split(","))
            return tuple(n[1:] if n.startswith("/") and n.count("/") == 1 else n
                         for n in names if n)
    return None


def own_controllers(experiment: Experiment) -> tuple[str, ...]:
    """The experiment's controller node names (``controller`` for a single controller)."""
    return tuple(spec.name for spec in experiment.controller_specs())


def controller_lines(experiment: Experiment, publishers: tuple[str, ...] | None
                     ) -> tuple[str, str | None]:
    """The ``controller:`` line of a report, and why the paper's figures do not apply to the
    run (None when it was driven by the experiment's own controller node(s) alone).

    Args:
        experiment: The experiment the bag embeds.
        publishers: The command publishers it recorded (`command_publishers`).
    """
    specs = experiment.controller_specs()
    scheme = {spec.name: spec.scheme for spec in specs}
    own = ", ".join(f"{spec.name} ({spec.scheme})" for spec in specs)
    if publishers is None:
        return ("controller: unknown (bag recorded before pkm stored the command publishers "
                "in its custom data)",
                "the bag does not record which controller drove the run")
    if not publishers:
        return ("controller: none (no node published commands while the bag was recorded)",
                "no controller published commands")
    if set(publishers) == set(scheme):
        return (f"controller: {', '.join(f'{n} ({scheme[n]})' for n in publishers)}, the "
                "experiment's own", None)
    nodes = "node" if len(specs) == 1 else "nodes"
    return (f"controller: {', '.join(publishers)}, not the experiment's own {own}",
            f"the run was driven by {', '.join(publishers)}, not by the experiment's own "
            f"controller {nodes} {', '.join(own_controllers(experiment))}")


@dataclass(frozen=True)
class Rejections:
    """The plant's command rejections in a bag.

    Attributes:
        count: Commands rejected during the run (the end-of-run status; else the running
            count of the last rejection warning; None if the bag holds neither).
        final: ``count`` is the end-of-run figure.
        last_t: Step time of the last rejection warning (its text) or None.
        last_reason: Reason of the last rejection warning or None.
    """

    count: int | None
    final: bool
    last_t: str | None = None
    last_reason: str | None = None


def command_rejections(bag: Path, status: dict[str, str]) -> Rejections:
    """How many commands the plant rejected and the last reason, from the bag's /diagnostics.

    Args:
        bag: Bag directory.
        status: The plant's end-of-run status (`RunRecord.status`; {} if the run never ended).
    """
    from rosbags.typesys import Stores, get_typestore

    from pkm_interfaces_py import topics
    from pkm_ros.bags.reader import messages, open_reader

    typestore = get_typestore(Stores.ROS2_JAZZY)
    last_t = last_reason = running = None
    reader = open_reader(bag)
    try:
        connections = [c for c in reader.connections if c.topic == topics.DIAGNOSTICS]
        # (no connection: rosbags would read every topic)
        for connection, _, raw in messages(reader, connections) if connections else ():
            for entry in typestore.deserialize_cdr(raw, connection.msgtype).status:
                level = entry.level[0] if isinstance(entry.level, bytes) else int(entry.level)
                match = _REJECTION.fullmatch(entry.message)
                if entry.name != PLANT_STATUS or level != WARN or match is None:
                    continue
                last_t, last_reason = match["t"], match["reason"]
                values = {kv.key: kv.value for kv in entry.values}
                running = values.get("rejected_commands", running)
    finally:
        reader.close()
    final = status.get("rejected_commands")
    count = final if final is not None else running
    try:
        number = int(count) if count is not None else None
    except ValueError:
        number = None
    return Rejections(number, final is not None and number is not None, last_t, last_reason)


def rejection_line(rejections: Rejections) -> str:
    """The ``rejected commands:`` line of a report."""
    if rejections.count is None:
        return ("rejected commands: unknown (the bag holds no end-of-run status and no "
                "rejection warning)")
    line = f"rejected commands: {rejections.count}"
    if not rejections.final:
        line += " so far (the bag holds no end-of-run status)"
    if rejections.last_reason is not None:
        line += f"; last at t = {rejections.last_t} s: {rejections.last_reason}"
    elif rejections.count:
        line += " (the bag holds none of the plant's rejection warnings)"
    return line


def report(bag: Path, metrics_json: Path | None = None, plot: Path | None = None) -> int:
    """Metrics table (and optionally JSON and the figure) of a recorded run, from the bag alone.

    It names the node(s) that published the commands (``controller: unknown`` for a bag
    recorded before pkm stored them) and the commands the plant rejected, with the last
    reason; the paper's figures are printed only for a run of the experiment's own
    controller node(s).

    A bag that covers only part of the run (a short reference bag, a recorder killed and
    reindexed) gives the metrics its window supports, says which window it covers and which
    metrics it cannot give and why; its JSON then has a ``partial`` entry saying the same.

    Returns:
        0, or 1 when the recorded run had stopped on an error, its recorder reported
        missing messages (custom data ``pkm/recording_errors``) or the bag holds no command.
    """
    import tempfile

    import numpy as np

    from pkm_interfaces_py import topics
    from pkm_ros.bags.contents import bag_experiment
    from pkm_ros.bags.reader import custom_data, read_record
    from pkm_ros.core.robots import load_robot
    from pkm_ros.core.trajectories import build_trajectory

    with tempfile.TemporaryDirectory(prefix="pkm-report-") as workdir:
        experiment, _ = bag_experiment(Path(bag), Path(workdir))
    robot = load_robot(experiment.robot)
    trajectory = build_trajectory(experiment.trajectory, robot)
    record = read_record(Path(bag), robot.task_names, robot.command_kind)
    data = custom_data(Path(bag))
    publishers = command_publishers(data)
    controller, paper_withheld = controller_lines(experiment, publishers)
    driven = experiment.scheme if publishers is None or paper_withheld is None else \
        f"driven by {', '.join(publishers) or 'no controller'} (not the experiment's " \
        f"{experiment.scheme})"
    print(f"{experiment.name}: {robot.name}, {driven}, {experiment.rate_hz:g} Hz, "
          f"{len(record.t_s) - 1} steps recorded (bag: {bag})")
    print(controller)
    print(rejection_line(command_rejections(Path(bag), record.status)))
    recording_errors = data.get("pkm/recording_errors")
    if recording_errors:
        print(f"pkm: the bag misses messages: {recording_errors}")
    level = record.status.get("level")
    if level is None:
        # (the recorder, the plant or the whole graph may have stopped first: the bag alone
        # cannot say which, unless the recorder saw the plant go, in its errors above)
        print("pkm: the bag holds no end-of-run status: the recording stopped before the run "
              "ended" + (" (see the errors above)" if recording_errors else ""))
    elif level != "OK":
        print(f"pkm: the recorded run stopped: {record.status.get('message', 'no message')}")
    commanded = int(np.count_nonzero(~np.isnan(record.command).all(axis=1)))
    if commanded == 0:
        print(f"pkm: the bag holds no commands ({topics.command_topic(robot.command_kind)} "
              "or its forward-command topic): its metrics are those of an unknown input")
    elif experiment.timing == "lockstep" and commanded < len(record.t_s) - 1:
        # (in lockstep every state but the last is answered before the next)
        print(f"pkm: {len(record.t_s) - 1 - commanded} of the {len(record.t_s) - 1} recorded "
              "states that had an answer have no command in the bag")
    print_metrics(experiment, trajectory, record, metrics_json, plot, "the bag", paper_withheld)
    return 1 if level not in (None, "OK") or recording_errors or commanded == 0 else 0


def state_arrivals(timing: dict[str, Any]) -> list[dict[str, Any]]:
    """The controllers' encoder-state arrival classes in a run's timing (``NAME: state``)."""
    return [arrivals for topic, arrivals in timing.get("topics", {}).items()
            if topic.endswith(": state")]


def timing_figures(timing: dict[str, Any]) -> dict[str, Any]:
    """The headline figures of a real-time run's statistics (`TimingStats.summary`), flat:
    what `pkm compare` sets beside the tracking metrics."""
    command = timing.get("topics", {}).get("command", {})
    states = state_arrivals(timing)
    return {"miss_rate": timing["miss_rate"], "missed_cycles": timing["missed_cycles"],
            "wakeup_latency_p99_us": timing["wakeup_latency"]["p99_us"],
            "execution_time_p99_us": timing["execution_time"]["p99_us"],
            "command_age_mean_steps": timing["command_age_steps"]["mean"],
            "command_age_max_steps": timing["command_age_steps"]["max"],
            "commands_late": command.get("late"), "commands_too_late": command.get("too_late"),
            "commands_lost": command.get("lost"),
            # (summed over the controllers)
            "states_too_late": sum(s["too_late"] for s in states) if states else None,
            "states_lost": sum(s["lost"] for s in states) if states else None}


def timing_lines(timing: dict[str, Any]) -> list[str]:
    """A real-time run's statistics (`TimingStats.summary`) in a few lines."""
    def figure(value: Any) -> str:
        return "-" if value is None else f"{value:.3g}" if isinstance(value, float) else \
            str(value)

    wake, execution = timing["wakeup_latency"], timing["execution_time"]
    age, pacing = timing["command_age_steps"], timing["pacing"]
    rate = timing["miss_rate"]
    lines = [f"timing (realtime, {timing['rate_hz']:g} Hz): {timing['cycles']} cycles, "
             f"{timing['deadline_misses']} deadline misses ("
             f"{'-' if rate is None else f'{100 * rate:.3g} %'}), {timing['missed_cycles']} "
             "missed cycles (skipped ahead, the held command integrated over them)",
             f"  wake-up latency [us]: p50 {figure(wake['p50_us'])}, p99 {figure(wake['p99_us'])}, "
             f"max {figure(wake['max_us'])}; cycle execution [us]: mean "
             f"{figure(execution['mean_us'])}, p99 {figure(execution['p99_us'])}, max "
             f"{figure(execution['max_us'])}",
             f"  command age [steps]: mean {figure(age['mean'])}, max {figure(age['max'])}"]
    for topic, arrivals in timing["topics"].items():
        latency = arrivals["latency"]
        lines.append(f"  {topic} arrivals: {arrivals['received']} received, {arrivals['late']} "
                     f"late (> 20 % of the period), {arrivals['too_late']} too late (> one "
                     f"period), {arrivals['lost']} lost; latency from the deadline [us]: "
                     f"p50 {figure(latency['p50_us'])}, p99 {figure(latency['p99_us'])}")
    lines.append(f"  pacing: {pacing['cpu_s']:.3g} s of CPU over {pacing['wall_s']:.3g} s of "
                 "waiting for deadlines (the callbacks run in the waits included)")
    return lines
