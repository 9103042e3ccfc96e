"""``pkm bench``: steps per second and real-time factor of each layout, per robot and rate.

Layouts: ``core`` (the pure-core loop, no ROS), ``composed`` (all nodes in one process on an
EventsExecutor), ``composed_recording`` (the same plus the recorder writing every loop topic
to an MCAP bag in a temporary directory: the cost of recording) and ``processes`` (one
process per node). All runs of one invocation share
the machine's state, so compare ratios within one run. Wall time of a ROS layout is the
plant's own measurement from its first to its last step (discovery excluded). The core entry
also reports the median per-step cost of the plant and the controller; every layout's step
is split into plant, controller and the rest (the core loop's glue; over ROS, transport and
glue), the ROS layouts' beside the floor of an empty lockstep round trip in that layout
(`pkm_ros.tools.floor_bench`), measured once per invocation.
"""

from __future__ import annotations

import statistics
import time
from typing import Any

import numpy as np

from pkm_ros.core.config import config_dir, load_yaml
from pkm_ros.core.experiment import Experiment, load_experiment
from pkm_ros.core.simulate import build_run, simulate


def _core(experiment: Experiment) -> dict[str, float]:
    run = build_run(experiment)
    start = time.perf_counter()
    simulate(experiment, run)
    wall = time.perf_counter() - start
    run = build_run(experiment)
    plant_us, controller_us = [], []
    trajectory, plant = run.trajectory, run.plant
    u = np.zeros(run.robot.n_actuators)
    for k in range(min(experiment.n_steps, 2000)):
        t = k * experiment.period_s
        reference = trajectory.sample(t)
        measurement = plant.measure()
        t0 = time.perf_counter()
        for slot in run.slots:  # every controller of the experiment (ARROW has two)
            u[slot.indices] = slot.update(t, measurement, reference)
        t1 = time.perf_counter()
        plant.step(u, experiment.period_s)
        t2 = time.perf_counter()
        controller_us.append((t1 - t0) * 1e6)
        plant_us.append((t2 - t1) * 1e6)
    return {"real_time_factor": experiment.duration_s / wall,
            "steps_per_s": experiment.n_steps / wall,
            "plant_step_us": statistics.median(plant_us),
            "controller_update_us": statistics.median(controller_us)}


def step_breakdown(steps_per_s: float, plant_us: float, controller_us: float
                   ) -> dict[str, float]:
    """One step's wall time [us] and what remains of it beyond the plant's and the
    controllers' own costs (glue, and over ROS the transport) [us]."""
    step_us = 1e6 / steps_per_s
    return {"step_us": step_us, "transport_glue_us": step_us - plant_us - controller_us}


def _breakdown_note(figures: dict[str, float], layout: str) -> str:
    rest = "glue" if layout == "core" else "transport and glue"
    note = (f"step {figures['step_us']:.0f} us = plant {figures['plant_step_us']:.0f} + "
            f"controller {figures['controller_update_us']:.0f} + {rest} "
            f"{figures['transport_glue_us']:.0f}")
    if "floor_round_trip_us" in figures:
        note += f" (floor {figures['floor_round_trip_us']:.0f})"
    return note


def graph_figures(experiment: Experiment, layout: str) -> dict[str, float]:
    """Real-time factor and steps/s of one ROS-layout run (or its error)."""
    import tempfile
    from pathlib import Path

    from pkm_ros.tools.graph import run_composed, run_processes

    if layout == "composed_recording":
        with tempfile.TemporaryDirectory(prefix="pkm-bench-") as tmp:
            result = run_composed(experiment, Path(tmp) / "bag")
    else:
        runner = run_composed if layout == "composed" else run_processes
        result = runner(experiment)
    if not result.ok:
        return {"real_time_factor": float("nan"), "steps_per_s": float("nan"),
                "error": result.message}  # type: ignore[dict-item]
    return {"real_time_factor": experiment.period_s * result.steps / result.wall_s,
            "steps_per_s": result.steps / result.wall_s,
            "cpu_us_per_step": 1e6 * result.cpu_s / result.steps}


def run_bench(duration_s: float = 0.5, rates_hz: tuple[float, ...] | None = None,
              layouts: tuple[str, ...] = ("core", "composed", "composed_recording",
                                          "processes"),
              only: tuple[str, ...] = ()) -> dict[str, Any]:
    """Measure every entry of config/bench.yaml (or those named in ``only``); print a table;
    return ``{entry: {layout: {rate_hz: {"real_time_factor": ..., "steps_per_s": ...}}}}``
    (an entry is a robot, or robot/scheme where a robot has several). Where the core layout
    was measured, each layout's figures also hold its step's breakdown (`step_breakdown`:
    ``step_us``, ``plant_step_us``, ``controller_update_us``, ``transport_glue_us``), and a
    ROS layout's the floor of its empty round trip (``floor_round_trip_us``)."""
    from pkm_ros.tools.floor_bench import round_trip_floor_us
    from pkm_ros.tools.ros_env import DomainLease

    plan = load_yaml(config_dir() / "bench.yaml")
    results: dict[str, Any] = {}
    print(f"{'entry':<24}{'layout':<19}{'rate [Hz]':>10}{'steps/s':>11}{'RTF':>8}  notes "
          "[us per step]")
    with DomainLease():
        floors = {layout: round_trip_floor_us(layout) for layout in ("composed", "processes")
                  if layout in layouts}
        for layout, floor in floors.items():
            print(f"{'(floor)':<24}{layout:<19}{'':>10}{1e6 / floor:>11.0f}{'':>8}  empty "
                  f"lockstep round trip, raw bytes: {floor:.0f} us")
        for robot, entry in plan.items():
            if only and robot not in only:
                continue
            base = load_experiment(entry["experiment"])
            for rate in rates_hz or tuple(entry["rates_hz"]):
                experiment = base.with_overrides(rate_hz=float(rate), duration_s=duration_s)
                for layout in layouts:
                    figures = _core(experiment) if layout == "core" else \
                        graph_figures(experiment, layout)
                    results.setdefault(robot, {}).setdefault(layout, {})[str(int(rate))] = figures
                    core = results[robot].get("core", {}).get(str(int(rate)))
                    notes = ""
                    if core is not None and "error" not in figures:
                        plant_us, controller_us = core["plant_step_us"], \
                            core["controller_update_us"]
                        figures.update(plant_step_us=plant_us, controller_update_us=controller_us,
                                       **step_breakdown(figures["steps_per_s"], plant_us,
                                                        controller_us))
                        if layout in floors:
                            figures["floor_round_trip_us"] = floors[layout]
                        notes = _breakdown_note(figures, layout)
                    composed = results[robot].get("composed", {}).get(str(int(rate)))
                    if layout == "composed_recording" and composed and "error" not in figures:
                        cost = 1.0 - figures["real_time_factor"] / composed["real_time_factor"]
                        notes = f"recording costs {100 * cost:.0f} % of the composed RTF"
                    notes = notes or str(figures.get("error", ""))
                    print(f"{robot:<24}{layout:<19}{rate:>10.0f}{figures['steps_per_s']:>11.0f}"
                          f"{figures['real_time_factor']:>8.2f}  {notes}")
    return results


def run_realtime_bench(duration_s: float = 0.5, rates_hz: tuple[float, ...] | None = None,
                       layouts: tuple[str, ...] = ("composed", "processes"),
                       only: tuple[str, ...] = (), cpu_load: int = 0) -> dict[str, Any]:
    """Run every entry of config/bench.yaml (or those in ``only``) in real time in each layout
    at its rates (the papers'); print and return the deadline statistics
    ``{entry: {layout: {rate_hz: figures}}}``: miss rate, wake-up latency p50/p99/max,
    command age, command arrivals too late and lost at the plant, state arrivals too late and
    lost at the controllers, and the run's outcome. Wall-clock figures: they vary run to
    run."""
    from pkm_ros.tools.cpu_load import cpu_load as busy
    from pkm_ros.tools.graph import run_composed, run_processes
    from pkm_ros.tools.ros_env import DomainLease

    plan = load_yaml(config_dir() / "bench.yaml")
    results: dict[str, Any] = {}
    print(f"{'entry':<24}{'layout':<11}{'rate [Hz]':>10}{'miss %':>8}{'wake p50':>10}"
          f"{'p99 [us]':>10}{'age':>6}{'too late %':>11}{'lost %':>8}"
          f"{'state too late %':>17}{'state lost %':>13}  outcome"
          + (f" ({cpu_load} busy processes)" if cpu_load else ""))
    with DomainLease(), busy(cpu_load):
        for entry, spec in plan.items():
            if only and entry not in only:
                continue
            base = load_experiment(spec["experiment"])
            for rate in rates_hz or tuple(spec["rates_hz"]):
                experiment = base.with_overrides(float(rate), duration_s, "realtime")
                for layout in layouts:
                    runner = run_composed if layout == "composed" else run_processes
                    result = runner(experiment)
                    figures = _realtime_figures(result, experiment.n_steps)
                    results.setdefault(entry, {}).setdefault(layout, {})[str(int(rate))] = \
                        figures
                    print(f"{entry:<24}{layout:<11}{rate:>10.0f}"
                          f"{figures['miss_percent']:>8.1f}{figures['wake_p50_us']:>10.0f}"
                          f"{figures['wake_p99_us']:>10.0f}{figures['mean_command_age']:>6.1f}"
                          f"{figures['too_late_percent']:>11.1f}{figures['lost_percent']:>8.1f}"
                          f"{figures['state_too_late_percent']:>17.1f}"
                          f"{figures['state_lost_percent']:>13.1f}"
                          f"  {figures['outcome']}")
    return results


def _realtime_figures(result: Any, n_steps: int) -> dict[str, Any]:
    from pkm_ros.tools.report import state_arrivals

    timing = result.timing or {}
    nan = float("nan")
    cycles = timing.get("cycles", 0)
    command = timing.get("topics", {}).get("command", {})
    received = command.get("received", 0)
    states = state_arrivals(timing)
    states_received = sum(s["received"] for s in states)
    states_sent = states_received + sum(s["lost"] for s in states)
    outcome = "ok" if result.ok else result.message
    return {
        "miss_percent": 100.0 * timing["deadline_misses"] / cycles if cycles else nan,
        "missed_cycles": timing.get("missed_cycles", 0),
        "wake_p50_us": timing.get("wakeup_latency", {}).get("p50_us", nan),
        "wake_p99_us": timing.get("wakeup_latency", {}).get("p99_us", nan),
        "wake_max_us": timing.get("wakeup_latency", {}).get("max_us", nan),
        "mean_command_age": timing.get("command_age_steps", {}).get("mean", nan),
        "too_late_percent": 100.0 * command.get("too_late", 0) / received if received else nan,
        "lost_percent": 100.0 * command.get("lost", 0) / n_steps,
        "state_too_late_percent": 100.0 * sum(s["too_late"] for s in states) / states_received
        if states_received else nan,
        "state_lost_percent": 100.0 * sum(s["lost"] for s in states) / states_sent
        if states_sent else nan,
        "outcome": outcome,
    }
