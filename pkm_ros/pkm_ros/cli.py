"""``pkm``: run, benchmark and inspect experiments from the command line.

    pkm run EXPERIMENT [--layout composed|processes] [--rate HZ] [--duration S] [--bag DIR]
                       [--storage mcap|sqlite3] [--compression none|zstd]
                       [--metrics-json PATH] [--plot PATH]
    pkm bench [--json PATH] [--duration S]

Errors in the input (unknown names, malformed YAML, unstable gains, unreachable targets)
are reported as one line, before any node starts.
"""

from __future__ import annotations

import argparse
import datetime
import json
import sys
import time
from pathlib import Path

from pkm_ros.core.errors import PkmError


def _run(args: argparse.Namespace) -> int:
    from pkm_ros.bag_io import read_record
    from pkm_ros.core.experiment import load_experiment
    from pkm_ros.core.metrics import experiment_metrics, experiment_plot
    from pkm_ros.core.simulate import build_run
    from pkm_ros.nodes.graph import run_composed, run_processes
    from pkm_ros.report import metrics_table
    from pkm_ros.ros_env import DomainLease

    experiment = load_experiment(args.experiment).with_overrides(args.rate, args.duration)
    run = build_run(experiment)
    stamp = datetime.datetime.now(datetime.UTC).strftime("%Y%m%dT%H%M%S%fZ")
    out_dir = Path("runs") / f"{experiment.name}-{stamp}"
    bag = Path(args.bag) if args.bag else out_dir / "bag"
    if bag.exists():
        raise PkmError(f"--bag: {bag} already exists (choose a new directory)")
    bag.parent.mkdir(parents=True, exist_ok=True)
    runner = run_composed if args.layout == "composed" else run_processes
    with DomainLease():
        result = runner(experiment, bag, storage=args.storage, compression=args.compression)
    record = read_record(bag, run.robot.task_names, run.robot.command_kind)
    print(f"{experiment.name}: {run.robot.name}, {experiment.scheme}, {experiment.rate_hz:g} Hz, "
          f"{args.layout} layout, {result.steps} steps in {result.wall_s:.3f} s wall "
          f"(real-time factor {experiment.period_s * max(result.steps, 0) / result.wall_s:.2f})")
    print(f"bag: {bag}")
    if not result.ok:
        print(f"pkm: run stopped: {result.message} (bag written so far: {bag})", file=sys.stderr)
        return 1
    metrics = experiment_metrics(experiment, run.trajectory, record)
    source = experiment.paper.get("source", "the paper")
    print(metrics_table(f"{experiment.name} (paper figures: {source})", metrics,
                        experiment.paper))
    if args.metrics_json:
        Path(args.metrics_json).write_text(json.dumps(metrics, indent=2) + "\n")
    if args.plot:
        experiment_plot(experiment, run.trajectory, record, Path(args.plot))
        print(f"plot: {args.plot}")
    return 0


def _bench(args: argparse.Namespace) -> int:
    from pkm_ros.bench import run_bench

    results = run_bench(duration_s=args.duration, rates_hz=tuple(args.rates))
    if args.json:
        Path(args.json).write_text(json.dumps(results, indent=2) + "\n")
    return 0


def build_parser() -> argparse.ArgumentParser:
    """The ``pkm`` argument parser."""
    parser = argparse.ArgumentParser(prog="pkm", description=__doc__.split("\n\n")[0])
    sub = parser.add_subparsers(dest="command", required=True)
    run = sub.add_parser("run", help="run one experiment through the ROS 2 node graph")
    run.add_argument("experiment", help="name in config/experiments or a YAML path")
    run.add_argument("--layout", choices=("composed", "processes"), default="composed")
    run.add_argument("--rate", type=float, help="control rate [Hz] (default: the experiment's)")
    run.add_argument("--duration", type=float, help="simulated time [s]")
    run.add_argument("--bag", help="bag directory to write (default: runs/<name>-<time>/bag)")
    run.add_argument("--storage", choices=("mcap", "sqlite3"), default="mcap")
    run.add_argument("--compression", choices=("none", "zstd"), default="none")
    run.add_argument("--metrics-json", help="write the metrics as JSON here")
    run.add_argument("--plot", help="write the paper-style figure (PNG) here")
    run.set_defaults(handler=_run)
    bench = sub.add_parser("bench", help="steps/s and real-time factor of each layout")
    bench.add_argument("--json", help="write the figures as JSON here")
    bench.add_argument("--duration", type=float, default=0.5, help="simulated time per run [s]")
    bench.add_argument("--rates", type=float, nargs="+", default=[2000.0, 10000.0],
                       help="control rates [Hz]")
    bench.set_defaults(handler=_bench)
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
