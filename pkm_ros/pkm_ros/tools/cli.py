"""``pkm``: run, benchmark and inspect experiments from the command line.

    pkm run EXPERIMENT [--layout composed|processes] [--rate HZ] [--duration S] [--bag DIR]
        [--external-controller NODE]
                       [--storage mcap|sqlite3] [--compression none|zstd]
                       [--metrics-json PATH] [--plot PATH] [--gcode FILE.nc]
    pkm path FILE.nc --experiment EXPERIMENT [--plot PATH] [--json PATH]
    pkm compare EXPERIMENT... [--layout composed|processes|core] [--json PATH] [--plot PATH]
    pkm bench [--json PATH] [--duration S] [--rates HZ...] [--only ENTRY...]
              [--timing realtime [--cpu-load N]]
    pkm replay BAG [--rate R | --as-fast-as-possible] [--topics TOPIC...]
    pkm report BAG [--metrics-json PATH] [--plot PATH]
    pkm render BAG [--at S] [--out FILE.png]
    pkm regress BAG --controller SCHEME|external|NODE [--experiment EXPERIMENT]
    pkm reproduce [--seed NNN...] [--quick] [--out DIR] [--readme README.md]
    pkm params EXPERIMENT --out DIR [--bag DIR] [--rate HZ] [--duration S]
        [--external-controller NODE]

Errors in the input (unknown names and keys, malformed YAML, unstable gains, unreachable
targets, a rate above MAX_RATE_HZ, a run too large for the memory, an output path that cannot
be written) are reported as one line, before any node starts or anything is written.

Exit status: 0 done; 1 the run stopped on an error (a safety stop, ...); 2 refused input (one
line on stderr); 130 interrupted; 141 stdout was closed by its reader (``pkm run ... | head``):
the rest of the output is dropped, the command still completes and writes its files.
"""

from __future__ import annotations

import argparse
import contextlib
import json
import math
import os
import sys
import tempfile
import time
from collections.abc import Iterator
from pathlib import Path
from typing import TYPE_CHECKING, Any, TextIO

from pkm_ros.core.config import (
    BAG_COMPRESSIONS,
    BAG_STORAGES,
    InvalidValueError,
    check_new_directory,
    check_output_file,
    check_plot_file,
    make_parents,
    named,
    remove_empty,
)
from pkm_ros.core.errors import ConfigError, PkmError, RunStoppedError

if TYPE_CHECKING:
    from pkm_ros.core.experiment import Experiment

# the flag of each experiment field a command overrides (its errors name the flag)
FLAGS = {"rate_hz": "--rate", "duration_s": "--duration", "timing": "--timing"}
# Exit status when stdout was closed by its reader: 128 + SIGPIPE (13), what a shell reports
# for a command killed by SIGPIPE, so ``set -o pipefail`` scripts see a cut pipe as usual.
EXIT_STDOUT_CLOSED = 141


def _json_file(value: str | None, option: str) -> Path | None:
    """A JSON output option, checked before anything runs (`check_output_file`)."""
    return None if value is None else named(option, check_output_file, value, (".json",))


def _plot_file(value: str | None, option: str = "--plot") -> Path | None:
    """A figure output option: a format matplotlib writes (`check_plot_file`)."""
    return None if value is None else named(option, check_plot_file, value)


def _overridden(experiment: Experiment, rate_hz: float | None = None,
                duration_s: float | None = None, timing: str | None = None) -> Experiment:
    """``experiment.with_overrides``, its errors naming the flags (``--rate``, ``--duration``,
    ``--timing``)."""
    try:
        return experiment.with_overrides(rate_hz, duration_s, timing)
    except InvalidValueError as error:
        flag = FLAGS.get(error.name or "")
        if flag is None:
            raise
        raise error.named(flag) from None


def _check_timing_flags(args: argparse.Namespace) -> None:
    """``--rate``, ``--duration``, ``--timing`` and ``--cpu-load``, by the rules the nodes
    apply to ``rate_hz``, ``duration_s`` and ``timing`` (`check_rate_hz`, `check_duration_s`,
    `check_timing`)."""
    from pkm_ros.core.experiment import check_duration_s, check_rate_hz, check_timing
    from pkm_ros.tools.cpu_load import check_cpu_load

    if getattr(args, "rate", None) is not None:
        named("--rate", check_rate_hz, args.rate)
    if getattr(args, "duration", None) is not None:
        named("--duration", check_duration_s, args.duration)
    if getattr(args, "timing", None) is not None:
        named("--timing", check_timing, args.timing)
    if getattr(args, "cpu_load", None) is not None:
        named("--cpu-load", check_cpu_load, args.cpu_load)


@contextlib.contextmanager
def _output_folders(*paths: Path | None) -> Iterator[None]:
    """Create the missing folders of the (already checked) output ``paths``; remove those
    still empty if the command then fails (nothing left behind by a refused input)."""
    created = make_parents(paths)
    try:
        yield
    except BaseException:
        remove_empty(created)
        raise


def _run(args: argparse.Namespace) -> int:
    from pkm_ros.core.experiment import load_experiment, with_faults
    from pkm_ros.core.faults import parse_fault_option
    from pkm_ros.tools.cpu_load import cpu_load
    from pkm_ros.tools.report import print_metrics, timing_lines
    from pkm_ros.tools.run import execute

    metrics_json = _json_file(args.metrics_json, "--metrics-json")
    plot = _plot_file(args.plot)
    bag = named("--bag", check_new_directory, args.bag) if args.bag else None
    if args.layout == "core" and bag is not None:
        raise ConfigError("--bag: the core layout records no bag (use --layout composed or "
                          "processes to write one)")
    _check_timing_flags(args)
    faults = tuple(parse_fault_option(text) for text in args.fault)
    experiment = load_experiment(args.experiment)
    with contextlib.ExitStack() as stack:
        if args.gcode:
            workdir = stack.enter_context(tempfile.TemporaryDirectory(prefix="pkm-gcode-"))
            experiment = _with_gcode(experiment, args.gcode, Path(workdir),
                                     keep_hold=args.duration is None)
        experiment = _overridden(experiment, args.rate, args.duration, args.timing)
        if args.fault:
            workdir = stack.enter_context(tempfile.TemporaryDirectory(prefix="pkm-faults-"))
            experiment = with_faults(experiment, faults, Path(workdir))
        if args.cpu_load:
            stack.enter_context(cpu_load(args.cpu_load))
        done = execute(experiment, args.layout, bag, args.storage, args.compression,
                       tuple(args.external_controller))
    external = ", ".join(args.external_controller)
    driver = f"driven by {external}" if external else experiment.scheme
    timing = "real time, " if experiment.timing == "realtime" else ""
    ran = f"{done.steps} steps in {done.wall_s:.3f} s wall (real-time factor " \
          f"{done.real_time_factor:.2f})" if done.steps >= 0 and math.isfinite(done.wall_s) \
        else "steps and wall time unknown (no outcome from the plant)"
    print(f"{experiment.name}: {done.run.robot.name}, {driver}, "
          f"{experiment.rate_hz:g} Hz, {args.layout} layout, {timing}{ran}"
          + (f", {args.cpu_load} busy processes beside it" if args.cpu_load else ""))
    for fault in experiment.faults:
        print(f"fault: {fault.describe()} (seed {experiment.fault_seed})")
    if "fault_events" in done.record.status:
        print(f"faults acted on {done.record.status['fault_events']} receiver steps")
    if done.timing is not None:
        print("\n".join(timing_lines(done.timing)))
    if "safe_action_at_s" in done.record.status:
        print(f"safe action from t = {float(done.record.status['safe_action_at_s']):.6f} s to "
              f"the end: {done.record.status['safe_action_reason']}")
    if done.bag is not None:
        print(f"bag: {done.bag}")
    if not done.ok:
        kept = f" (bag written so far: {done.bag})" if done.bag is not None else ""
        print(f"pkm: run stopped: {done.message}{kept}", file=sys.stderr)
        return 1
    make_parents([metrics_json, plot])
    print_metrics(experiment, done.run.trajectory, done.record, metrics_json, plot, "the run",
                  paper_withheld=f"driven by {external}, not the experiment's "
                                 f"{experiment.scheme}" if external else None,
                  timing=done.timing)
    return 0


def _params(args: argparse.Namespace) -> int:
    from pkm_ros.core.experiment import load_experiment
    from pkm_ros.tools.params import parameter_files, write_parameter_files

    out = named("--out", check_new_directory, args.out)
    bag = named("--bag", check_new_directory, args.bag) if args.bag else None
    _check_timing_flags(args)
    experiment = _overridden(load_experiment(args.experiment), args.rate, args.duration)
    files = parameter_files(experiment, None if bag is None else bag.absolute(),
                            tuple(args.external_controller))
    for node, path in write_parameter_files(files, out).items():
        print(f"{node}: {path}")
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
    return _overridden(variant, duration_s=end + hold)


def _path(args: argparse.Namespace) -> int:
    from pkm_ros.core.experiment import gcode_trajectory, load_experiment
    from pkm_ros.core.robots import load_robot
    from pkm_ros.core.trajectories import build_trajectory
    from pkm_ros.core.trajectories.gcode import path_figure, path_summary, sample_path

    plot = _plot_file(args.plot)
    json_path = _json_file(args.json, "--json")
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
    from pkm_ros.core.experiment import check_timing, load_experiment
    from pkm_ros.tools.compare import compare

    json_path = _json_file(args.json, "--json")
    plot = _plot_file(args.plot)
    _check_timing_flags(args)
    for timing in args.timings:
        named("--timings", check_timing, timing)
    if "realtime" in args.timings and args.layout == "core":
        raise ConfigError("--timings realtime: the core layout has no wall clock to keep (use "
                          "--layout composed or processes)")
    for name in args.experiments:  # every file checked before the first run
        _overridden(load_experiment(name), duration_s=args.duration)
    with _output_folders(json_path, plot):
        compare(args.experiments, args.layout, json_path, plot, args.duration,
                tuple(dict.fromkeys(args.timings)))
    return 0


def _bench(args: argparse.Namespace) -> int:
    from pkm_ros.core.experiment import check_rate_hz
    from pkm_ros.tools.bench import run_bench, run_realtime_bench

    json_path = _json_file(args.json, "--json")
    _check_timing_flags(args)
    for rate in args.rates or ():
        named("--rates", check_rate_hz, rate)
    if args.cpu_load and args.timing != "realtime":
        raise ConfigError("--cpu-load: measures real-time figures (add --timing realtime)")
    with _output_folders(json_path):
        if args.timing == "realtime":
            results = run_realtime_bench(duration_s=args.duration,
                                         rates_hz=tuple(args.rates) if args.rates else None,
                                         only=tuple(args.only), cpu_load=args.cpu_load or 0)
        else:
            results = run_bench(duration_s=args.duration,
                                rates_hz=tuple(args.rates) if args.rates else None,
                                only=tuple(args.only))
        if json_path is not None:
            json_path.write_text(json.dumps(results, indent=2) + "\n")
    return 0


def _replay(args: argparse.Namespace) -> int:
    from pkm_ros.tools.replay import main as replay_main

    return replay_main(args)


def _report(args: argparse.Namespace) -> int:
    from pkm_ros.tools.report import report

    metrics_json = _json_file(args.metrics_json, "--metrics-json")
    plot = _plot_file(args.plot)
    with _output_folders(metrics_json, plot):
        return report(Path(args.bag), metrics_json, plot)


def _render(args: argparse.Namespace) -> int:
    from pkm_ros.tools.render import markers_at, render

    out = _plot_file(args.out, "--out")
    assert out is not None
    markers_at(Path(args.bag), args.at)  # the bag and --at checked before anything is written
    with _output_folders(out):
        return render(Path(args.bag), args.at, out)


def _regress(args: argparse.Namespace) -> int:
    from pkm_ros.tools.regress import main as regress_main

    return regress_main(args)


def _reproduce(args: argparse.Namespace) -> int:
    from pkm_ros.tools.reproduce import reproduce
    from pkm_ros.tools.reproduce_claims import load_seeds
    from pkm_ros.tools.reproduce_readme import check_readme

    seeds = load_seeds()
    selected = args.seed or list(seeds)
    for seed in selected:
        if seed not in seeds:
            raise ConfigError(f"--seed: unknown seed '{seed}' (expected one of "
                              f"{', '.join(seeds)})")
    report = named("--out", check_output_file, Path(args.out) / "report.json", (".json",))
    readme = Path(args.readme) if args.readme else None
    if readme is not None:
        if args.quick or set(selected) != set(seeds):
            raise ConfigError("--readme: the README's tables come from a full run of every "
                              "seed (no --quick, no --seed)")
        check_readme(readme)
    with _output_folders(report):
        return reproduce(list(dict.fromkeys(selected)), args.quick, report.parent, readme)


def _add_bag_commands(sub: argparse._SubParsersAction) -> None:
    """``replay``, ``report`` and ``regress``: what a recorded bag is good for."""
    from pkm_ros.bags.arguments import add_regress_arguments, add_replay_arguments

    replay = sub.add_parser("replay", help="republish a bag's topics over ROS, paced by bag time")
    add_replay_arguments(replay)
    replay.set_defaults(handler=_replay)
    report = sub.add_parser("report", help="metrics and figure of a recorded run, from its bag")
    report.add_argument("bag", help="bag directory")
    report.add_argument("--metrics-json", help="write the metrics as JSON here")
    report.add_argument("--plot", help="write the paper-style figure here (PNG, PDF, SVG, "
                                       "... any format matplotlib writes)")
    report.set_defaults(handler=_report)
    render = sub.add_parser("render", help="draw one instant of a recorded run from its "
                                           "/pkm/markers, as RViz would show it")
    render.add_argument("bag", help="bag directory")
    render.add_argument("--at", type=float, help="sim time [s]: the last markers at or before "
                                                 "it (default: the run's last)")
    render.add_argument("--out", default="frame.png", help="the image (PNG, PDF, SVG, ...)")
    render.set_defaults(handler=_render)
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
    run.add_argument("--rate", type=float, help="control rate [Hz], at most 1e5 (default: the "
                                                "experiment's)")
    run.add_argument("--duration", type=float, help="simulated time [s]")
    run.add_argument("--timing", metavar="lockstep|realtime",
                     help="lockstep (the plant waits for every command; the default of every "
                          "shipped experiment) or realtime (the plant is paced by the wall "
                          "clock and holds the latest command)")
    run.add_argument("--fault", metavar="SPEC", action="append", default=[],
                     help="inject a fault, after the experiment's own (repeatable): "
                          "drop:TOPIC:p=P[@AT_S[+DURATION_S]], delay:TOPIC:steps=N[@...], "
                          "freeze[:NODE]:ms=T[@AT_S], kill:NODE[@AT_S] (TOPIC: command or "
                          "state; kill is real time only)")
    run.add_argument("--cpu-load", type=int, metavar="N",
                     help="N busy processes beside the run (how timing degrades under load)")
    run.add_argument("--bag", help="bag directory to write (default: runs/<name>-<time>/bag)")
    run.add_argument("--storage", choices=BAG_STORAGES, default="mcap")
    run.add_argument("--compression", choices=BAG_COMPRESSIONS, default="none")
    run.add_argument("--metrics-json", help="write the metrics as JSON here")
    run.add_argument("--plot", help="write the paper-style figure here (PNG, PDF, SVG, ... any "
                                    "format matplotlib writes)")
    run.add_argument("--gcode", metavar="FILE.nc",
                     help="run this G-code program instead of the experiment's own (its "
                          "trajectory must be type gcode)")
    run.add_argument("--external-controller", metavar="NODE", action="append", default=[],
                     help="your controller node (repeat for several) drives the run instead "
                          "of the experiment's; the graph waits for it (README: Bring your "
                          "own controller)")
    run.set_defaults(handler=_run)
    params = sub.add_parser("params", help="write the ROS parameter file of each node of an "
                                           "experiment (for ros2 run, containers, launchers)")
    params.add_argument("experiment", help="name in config/experiments or a YAML path")
    params.add_argument("--out", required=True, help="directory to create for the files")
    params.add_argument("--rate", type=float, help="control rate [Hz] (default: the "
                                                   "experiment's)")
    params.add_argument("--duration", type=float, help="simulated time [s]")
    params.add_argument("--bag", help="the recorder's bag directory (default: no recorder)")
    params.add_argument("--external-controller", metavar="NODE", action="append", default=[],
                        help="your controller node instead of the experiment's (repeatable)")
    params.set_defaults(handler=_params)
    path = sub.add_parser("path", help="resample a G-code program as an experiment would run "
                                       "it, without running a robot")
    path.add_argument("file", metavar="FILE.nc", help="G-code program")
    path.add_argument("--experiment", required=True,
                      help="experiment with trajectory type gcode (robot, axes, limits)")
    path.add_argument("--plot", help="write the path, speed, acceleration and jerk figure "
                                     "here (any format matplotlib writes)")
    path.add_argument("--json", help="write the summary and the G-code points as JSON here")
    path.set_defaults(handler=_path)
    comparison = sub.add_parser("compare", help="run experiments and compare their metrics")
    comparison.add_argument("experiments", nargs="+", help="experiment names or YAML paths")
    comparison.add_argument("--layout", choices=("composed", "processes", "core"),
                            default="composed")
    comparison.add_argument("--duration", type=float, help="simulated time of each run [s]")
    comparison.add_argument("--timings", nargs="+", default=[], metavar="MODE",
                            help="run each experiment in each timing mode, side by side (e.g. "
                                 "--timings lockstep realtime: what real time costs in "
                                 "tracking)")
    comparison.add_argument("--json", help="write {experiment: metrics} as JSON here")
    comparison.add_argument("--plot", help="write the comparison figure here (any format "
                                           "matplotlib writes)")
    comparison.set_defaults(handler=_compare)
    bench = sub.add_parser("bench", help="steps/s and real-time factor of each layout")
    bench.add_argument("--json", help="write the figures as JSON here")
    bench.add_argument("--duration", type=float, default=0.5, help="simulated time per run [s]")
    bench.add_argument("--rates", type=float, nargs="+",
                       help="control rates [Hz] (default: each entry's, config/bench.yaml)")
    bench.add_argument("--only", nargs="+", default=[], help="entries of config/bench.yaml")
    bench.add_argument("--timing", metavar="lockstep|realtime",
                       help="realtime: each entry paced by the wall clock in the composed and "
                            "processes layouts, with its deadline statistics")
    bench.add_argument("--cpu-load", type=int, metavar="N",
                       help="N busy processes beside each real-time run")
    bench.set_defaults(handler=_bench)
    _add_bag_commands(sub)
    reproduce = sub.add_parser("reproduce", help="run every seed's experiments, decide each "
                                                 "claim, write the report")
    reproduce.add_argument("--seed", nargs="+", metavar="NNN",
                           help="seeds to reproduce (default: all; ../shared/seeds/README.md)")
    reproduce.add_argument("--quick", action="store_true",
                           help="shorter runs; the claims they cannot decide are listed as "
                                "skipped")
    reproduce.add_argument("--out", default="runs/reproduce",
                           help="folder of report.md, report.json and the PNGs")
    reproduce.add_argument("--readme", metavar="README.md",
                           help="rewrite the tables between the reproduce markers of this "
                                "file (full run of every seed only)")
    reproduce.set_defaults(handler=_reproduce)
    return parser


class PipeSafeStdout:
    """sys.stdout while a command runs. Once its reader has gone (``pkm run ... | head -1``:
    BrokenPipeError), further output is dropped instead of raising, so that the command still
    completes and writes its files (``--metrics-json``); the stream's descriptor is pointed at
    /dev/null (the Python documentation's recipe for SIGPIPE) so that the interpreter's flush
    at exit fails no more.

    Attributes:
        reader_gone: The reader closed the pipe.
    """

    def __init__(self, stream: TextIO) -> None:
        self._stream = stream
        self.reader_gone = False

    def write(self, text: str) -> int:
        """Write ``text`` (dropped once the reader has gone)."""
        if not self.reader_gone:
            try:
                return self._stream.write(text)
            except BrokenPipeError:
                self._drop()
        return len(text)

    def flush(self) -> None:
        """Flush (nothing once the reader has gone)."""
        if not self.reader_gone:
            try:
                self._stream.flush()
            except BrokenPipeError:
                self._drop()

    def _drop(self) -> None:
        self.reader_gone = True
        with contextlib.suppress(AttributeError, OSError, ValueError):
            devnull = os.open(os.devnull, os.O_WRONLY)
            os.dup2(devnull, self._stream.fileno())
            os.close(devnull)

    def __getattr__(self, name: str) -> Any:
        return getattr(self._stream, name)


def main(argv: list[str] | None = None) -> int:
    """Entry point of ``pkm`` (exit statuses in the module docstring)."""
    args = build_parser().parse_args(argv)
    start = time.perf_counter()
    stream = sys.stdout
    guard = PipeSafeStdout(stream) if stream is not None else None
    if guard is not None:
        sys.stdout = guard  # type: ignore[assignment]
    try:
        status = args.handler(args)
    except RunStoppedError as error:
        print(f"pkm: run stopped: {error}", file=sys.stderr)
        status = 1
    except PkmError as error:
        print(f"pkm: error: {error}", file=sys.stderr)
        status = 2
    except KeyboardInterrupt:
        print(f"pkm: interrupted after {time.perf_counter() - start:.1f} s", file=sys.stderr)
        status = 130
    finally:
        if guard is not None:
            guard.flush()
            sys.stdout = stream
    if guard is not None and guard.reader_gone and status == 0:
        return EXIT_STDOUT_CLOSED
    return status



if __name__ == "__main__":
    raise SystemExit(main())
