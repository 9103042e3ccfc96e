"""``pkm``: run, benchmark and inspect experiments from the command line.

    pkm run EXPERIMENT [--layout composed|processes] [--rate HZ] [--duration S] [--bag DIR]
                       [--storage mcap|sqlite3] [--compression none|zstd]
                       [--metrics-json PATH] [--plot PATH] [--gcode FILE.nc]
    pkm path FILE.nc --experiment EXPERIMENT [--plot PATH] [--json PATH]
    pkm compare EXPERIMENT... [--layout composed|processes|core] [--json PATH] [--plot PATH]
    pkm bench [--json PATH] [--duration S] [--rates HZ...] [--only ENTRY...]
    pkm replay BAG [--rate R | --as-fast-as-possible] [--topics TOPIC...]
    pkm report BAG [--metrics-json PATH] [--plot PATH]
    pkm regress BAG --controller SCHEME|external|NODE [--experiment EXPERIMENT]

Errors in the input (unknown names, malformed YAML, unstable gains, unreachable targets)
are reported as one line, before any node starts.
"""

from __future__ import annotations

import argparse
import contextlib
import json
import os
import sys
import tempfile
import time
from pathlib import Path
from typing import TYPE_CHECKING

from pkm_ros.core.errors import ConfigError, PkmError

if TYPE_CHECKING:
    from pkm_ros.core.experiment import Experiment


def _run(args: argparse.Namespace) -> int:
    from pkm_ros.core.experiment import load_experiment
    from pkm_ros.tools.report import print_metrics
    from pkm_ros.tools.run import execute

    experiment = load_experiment(args.experiment)
    with contextlib.ExitStack() as stack:
        if args.gcode:
            workdir = stack.enter_context(tempfile.TemporaryDirectory(prefix="pkm-gcode-"))
            experiment = _with_gcode(experiment, args.gcode, Path(workdir),
                                     keep_hold=args.duration is None)
        experiment = experiment.with_overrides(args.rate, args.duration)
        done = execute(experiment, args.layout, Path(args.bag) if args.bag else None,
                       args.storage, args.compression)
    print(f"{experiment.name}: {done.run.robot.name}, {experiment.scheme}, "
          f"{experiment.rate_hz:g} Hz, {args.layout} layout, {done.steps} steps in "
          f"{done.wall_s:.3f} s wall (real-time factor {done.real_time_factor:.2f})")
    if done.bag is not None:
        print(f"bag: {done.bag}")
    if not done.ok:
        kept = f" (bag written so far: {done.bag})" if done.bag is not None else ""
        print(f"pkm: run stopped: {done.message}{kept}", file=sys.stderr)
        return 1
    print_metrics(experiment, done.run.trajectory, done.record,
                  Path(args.metrics_json) if args.metrics_json else None,
                  Path(args.plot) if args.plot else None, "the run")
    return 0


def _with_gcode(experiment: Experiment, file: str, workdir: Path, keep_hold: bool
                ) -> Experiment:
    """``run --gcode``: the experiment running ``file``, written to ``workdir`` for the nodes.
    With ``keep_hold`` its duration is the new program's end plus the time the experiment
    leaves after the end of its own program."""
    from pkm_ros.core.experiment import with_gcode_program
    from pkm_ros.core.robots import load_robot
    from pkm_ros.core.trajectories import build_trajectory

    robot = load_robot(experiment.robot)
    own_end = build_trajectory(experiment.trajectory, robot).duration_s
    variant = with_gcode_program(experiment, file, workdir)
    if not keep_hold:
        return variant
    end = build_trajectory(variant.trajectory, robot).duration_s
    hold = max(experiment.duration_s - own_end, 0.0)
    print(f"--gcode {file}: the motion ends at t = {end:.6g} s; duration_s = {end + hold:.6g} s "
          f"(the experiment's {hold:.6g} s after the end of its program kept)")
    return variant.with_overrides(duration_s=end + hold)


def _output_path(value: str | None, option: str, suffix: str) -> Path | None:
    """An output file option, checked before anything runs: ``suffix``, not a directory, and
    in a directory that exists and is writable or can be created."""
    if value is None:
        return None
    path = Path(value)
    if path.suffix.lower() != suffix:
        raise ConfigError(f"{option}: expected a {suffix} file, got {value}")
    if path.is_dir():
        raise ConfigError(f"{option}: {value} is a directory")
    parent = path.absolute().parent
    while not parent.exists():
        parent = parent.parent
    if not parent.is_dir() or not os.access(parent, os.W_OK):
        raise ConfigError(f"{option}: cannot write {value} ({parent} is not a writable "
                          "directory)")
    return path


def _path(args: argparse.Namespace) -> int:
    from pkm_ros.core.experiment import gcode_trajectory, load_experiment
    from pkm_ros.core.robots import load_robot
    from pkm_ros.core.trajectories import build_trajectory
    from pkm_ros.core.trajectories.gcode import path_figure, path_summary, sample_path

    plot = _output_path(args.plot, "--plot", ".png")
    json_path = _output_path(args.json, "--json", ".json")
    experiment = load_experiment(args.experiment)
    robot = load_robot(experiment.robot)
    trajectory = build_trajectory(gcode_trajectory(experiment, args.file), robot)
    trajectory.validate(experiment.period_s, trajectory.duration_s)
    samples = sample_path(trajectory, experiment.period_s)
    summary = path_summary(trajectory, samples, experiment.period_s)
    limit = summary["actuator_speed_limit"]
    fastest = max(summary["max_actuator_speed"].items(), key=lambda item: item[1])
    print(f"{args.file} on {robot.name} ({experiment.name}): {summary['points']} points "
          f"(program zero included), length {summary['length_m'] * 1e3:.6g} mm, motion "
          f"{summary['motion_s']:.6g} s (ends at t = {summary['end_s']:.6g} s)")
    print(f"feeds {', '.join(f'{v * 6e4:.6g}' for v in summary['feeds_m_s'])} mm/min; max path "
          f"speed {summary['max_path_speed_m_s'] * 1e3:.6g} mm/s, acceleration "
          f"{summary['max_path_acceleration_m_s2']:.6g} m/s^2 (limit "
          f"{summary['acceleration_max_m_s2']:.6g}), jerk {summary['max_path_jerk_m_s3']:.6g} "
          f"m/s^3 (limit {summary['jerk_max_m_s3']:.6g})")
    print(f"tool: max speed {summary['max_tool_speed_m_s'] * 1e3:.6g} mm/s, max acceleration "
          f"{summary['max_tool_acceleration_m_s2']:.6g} m/s^2 (normal included); constant-feed "
          f"spacing |chord - V Ts| <= {summary['cruise_spacing_error_m']:.3g} m over "
          f"{summary['cruise_samples']} samples at Ts = {experiment.period_s:g} s")
    print(f"actuators: fastest {fastest[0]} at {fastest[1]:.6g}"
          + (f" (rated {max(limit['values']):.6g}: {limit['source']})" if limit else
             f" (robot {robot.name} rates no actuator speed: not checked)"))
    if json_path is not None:
        points = {"task_names": list(robot.task_names),
                  "point_poses": trajectory.points.tolist(),
                  "point_lines": [0] + [m.line for m in trajectory.program.moves]}
        json_path.parent.mkdir(parents=True, exist_ok=True)
        json_path.write_text(json.dumps({**summary, **points}, indent=2) + "\n")
        print(f"json: {json_path}")
    if plot is not None:
        path_figure(trajectory, samples, plot,
                    f"{Path(args.file).name} on {robot.name}: seed 002 section 4 resampling")
        print(f"plot: {plot}")
    return 0


def _compare(args: argparse.Namespace) -> int:
    from pkm_ros.tools.compare import compare

    compare(args.experiments, args.layout, Path(args.json) if args.json else None,
            Path(args.plot) if args.plot else None, args.duration)
    return 0


def _bench(args: argparse.Namespace) -> int:
    from pkm_ros.tools.bench import run_bench

    results = run_bench(duration_s=args.duration,
                        rates_hz=tuple(args.rates) if args.rates else None,
                        only=tuple(args.only))
    if args.json:
        Path(args.json).write_text(json.dumps(results, indent=2) + "\n")
    return 0


def _replay(args: argparse.Namespace) -> int:
    from pkm_ros.tools.replay import main as replay_main

    return replay_main(args)


def _report(args: argparse.Namespace) -> int:
    from pkm_ros.tools.report import report

    return report(Path(args.bag), Path(args.metrics_json) if args.metrics_json else None,
                  Path(args.plot) if args.plot else None)


def _regress(args: argparse.Namespace) -> int:
    from pkm_ros.tools.regress import main as regress_main

    return regress_main(args)


def _add_bag_commands(sub: argparse._SubParsersAction) -> None:
    """``replay``, ``report`` and ``regress``: what a recorded bag is good for."""
    from pkm_ros.bags.arguments import add_regress_arguments, add_replay_arguments

    replay = sub.add_parser("replay", help="republish a bag's topics over ROS, paced by bag time")
    add_replay_arguments(replay)
    replay.set_defaults(handler=_replay)
    report = sub.add_parser("report", help="metrics and figure of a recorded run, from its bag")
    report.add_argument("bag", help="bag directory")
    report.add_argument("--metrics-json", help="write the metrics as JSON here")
    report.add_argument("--plot", help="write the paper-style figure (PNG) here")
    report.set_defaults(handler=_report)
    regress = sub.add_parser("regress", help="drive a controller with a bag's states and "
                                             "compare its commands with the recorded ones")
    add_regress_arguments(regress)
    regress.set_defaults(handler=_regress)


def build_parser() -> argparse.ArgumentParser:
    """The ``pkm`` argument parser."""
    parser = argparse.ArgumentParser(prog="pkm", description=__doc__.split("\n\n")[0])
    sub = parser.add_subparsers(dest="command", required=True)
    run = sub.add_parser("run", help="run one experiment through the ROS 2 node graph")
    run.add_argument("experiment", help="name in config/experiments or a YAML path")
    run.add_argument("--layout", choices=("composed", "processes", "core"), default="composed",
                     help="composed: one process; processes: one per node; core: no ROS")
    run.add_argument("--rate", type=float, help="control rate [Hz] (default: the experiment's)")
    run.add_argument("--duration", type=float, help="simulated time [s]")
    run.add_argument("--bag", help="bag directory to write (default: runs/<name>-<time>/bag)")
    run.add_argument("--storage", choices=("mcap", "sqlite3"), default="mcap")
    run.add_argument("--compression", choices=("none", "zstd"), default="none")
    run.add_argument("--metrics-json", help="write the metrics as JSON here")
    run.add_argument("--plot", help="write the paper-style figure (PNG) here")
    run.add_argument("--gcode", metavar="FILE.nc",
                     help="run this G-code program instead of the experiment's own (its "
                          "trajectory must be type gcode)")
    run.set_defaults(handler=_run)
    path = sub.add_parser("path", help="resample a G-code program as an experiment would run "
                                       "it, without running a robot")
    path.add_argument("file", metavar="FILE.nc", help="G-code program")
    path.add_argument("--experiment", required=True,
                      help="experiment with trajectory type gcode (robot, axes, limits)")
    path.add_argument("--plot", help="write the path, speed, acceleration and jerk figure "
                                     "(PNG) here")
    path.add_argument("--json", help="write the summary and the G-code points as JSON here")
    path.set_defaults(handler=_path)
    comparison = sub.add_parser("compare", help="run experiments and compare their metrics")
    comparison.add_argument("experiments", nargs="+", help="experiment names or YAML paths")
    comparison.add_argument("--layout", choices=("composed", "processes", "core"),
                            default="composed")
    comparison.add_argument("--duration", type=float, help="simulated time of each run [s]")
    comparison.add_argument("--json", help="write {experiment: metrics} as JSON here")
    comparison.add_argument("--plot", help="write the comparison figure (PNG) here")
    comparison.set_defaults(handler=_compare)
    bench = sub.add_parser("bench", help="steps/s and real-time factor of each layout")
    bench.add_argument("--json", help="write the figures as JSON here")
    bench.add_argument("--duration", type=float, default=0.5, help="simulated time per run [s]")
    bench.add_argument("--rates", type=float, nargs="+",
                       help="control rates [Hz] (default: each entry's, config/bench.yaml)")
    bench.add_argument("--only", nargs="+", default=[], help="entries of config/bench.yaml")
    bench.set_defaults(handler=_bench)
    _add_bag_commands(sub)
    return parser


def main(argv: list[str] | None = None) -> int:
    """Entry point of ``pkm``."""
    args = build_parser().parse_args(argv)
    start = time.perf_counter()
    try:
        return args.handler(args)
    except PkmError as error:
        print(f"pkm: error: {error}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print(f"pkm: interrupted after {time.perf_counter() - start:.1f} s", file=sys.stderr)
        return 130



if __name__ == "__main__":
    raise SystemExit(main())
