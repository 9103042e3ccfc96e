"""Recorder benchmarks: memory over a synthetic 10 kHz stream, and the cost of recording.

The recorder runs in this process and samples its own resident memory (VmRSS of
/proc/self/status) from a background thread; a child process (``--publisher``) publishes,
for every control step, what the plant and a controller publish (encoder state, command,
truth actuators, pose, twist; /clock every 10 steps; joint and task reference chunks every
500 steps) from preallocated messages. Flow control keeps it from overrunning the
recorder's reader history: it never runs more than ``window`` messages ahead of the count
the recorder reports on ``/pkm_bench/recorded``. At the end it reports the plant's "done"
and the recorder closes the bag as after a real run.

    python scripts/bench_recorder.py --duration 60 --json runs/bench_recorder.json

``--overhead N`` instead runs the composed graph N times with and without the recorder,
alternating, each run in a fresh process, and reports the median real-time factors: on a
shared machine one pair of runs (what ``pkm bench`` does) varies by more than the cost.

    python scripts/bench_recorder.py --overhead 8 --experiment planar_p2p_computed_torque \
        --duration 1
"""

from __future__ import annotations

import argparse
import json
import subprocess
import sys
import tempfile
import threading
import time
from pathlib import Path
from typing import Any

import numpy as np
from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus
from geometry_msgs.msg import TwistStamped
from rclpy.duration import Duration
from rclpy.node import Node
from rclpy.parameter import Parameter
from rosgraph_msgs.msg import Clock
from std_msgs.msg import UInt64

from pkm_interfaces_py import cdr, convert, qos, topics
from pkm_ros.core.experiment import load_experiment
from pkm_ros.core.robots import load_robot
from pkm_ros.nodes.common import ros_context

FEEDBACK = "/pkm_bench/recorded"
REFERENCE_CHUNK = 500
_MODULE = "pkm_ros.tools.recorder_bench"  # children run this module (not __main__)


def rss_kib() -> int:
    """Resident set size of this process [KiB] (VmRSS)."""
    with open("/proc/self/status") as status:
        for line in status:
            if line.startswith("VmRSS:"):
                return int(line.split()[1])
    return 0


class _Sampler(threading.Thread):
    """VmRSS and the recorder's message count every ``period_s``."""

    def __init__(self, count: Any, period_s: float) -> None:
        super().__init__(daemon=True)
        self.samples: list[tuple[float, int, int]] = []
        self._count, self._period = count, period_s
        self._halt = threading.Event()
        self._start = time.perf_counter()

    def run(self) -> None:
        while not self._halt.wait(self._period):
            self.samples.append((time.perf_counter() - self._start, rss_kib(), self._count()))

    def stop(self) -> None:
        self._halt.set()
        self.join()
        self.samples.append((time.perf_counter() - self._start, rss_kib(), self._count()))


def run(experiment_name: str, rate_hz: float, duration_s: float, bag: Path,
        storage: str = "mcap", compression: str = "none", sample_period_s: float = 0.5,
        window: int = 4000) -> dict[str, Any]:
    """Record a synthetic stream; return RSS samples and throughput figures."""
    from rclpy.experimental import EventsExecutor

    from pkm_ros.nodes.recorder_node import RecorderNode
    from pkm_ros.tools.ros_env import DomainLease

    experiment = load_experiment(experiment_name).with_overrides(rate_hz=rate_hz,
                                                                  duration_s=duration_s)
    with DomainLease(), ros_context() as context:
        recorder = RecorderNode(context=context, parameter_overrides=[
            Parameter("experiment", value=str(experiment.source)),
            Parameter("rate_hz", value=rate_hz), Parameter("duration_s", value=duration_s),
            Parameter("bag_path", value=str(bag)), Parameter("storage", value=storage),
            Parameter("compression", value=compression)])
        feedback = Node("pkm_bench_feedback", context=context)
        count_pub = feedback.create_publisher(UInt64, FEEDBACK, 10)
        count_msg = UInt64()

        def report_count() -> None:
            count_msg.data = recorder.messages
            count_pub.publish(count_msg)

        feedback.create_timer(0.005, report_count)
        executor = EventsExecutor(context=context)
        executor.add_node(recorder)
        executor.add_node(feedback)
        rss_start = rss_kib()
        sampler = _Sampler(lambda: recorder.messages, sample_period_s)
        sampler.start()
        child = subprocess.Popen([sys.executable, "-m", _MODULE, "--publisher",
                                  "--experiment", str(experiment.source), "--rate",
                                  repr(rate_hz), "--duration", repr(duration_s), "--window",
                                  str(window)], stdout=subprocess.PIPE, text=True)
        start = time.perf_counter()
        try:
            while not recorder.done.done():
                executor.spin_until_future_complete(recorder.done, timeout_sec=1.0)
                if child.poll() not in (None, 0):
                    raise RuntimeError(f"publisher exited with {child.returncode}")
            wall = time.perf_counter() - start
            sampler.stop()
            published = int((child.communicate(timeout=60)[0] or "0").strip().splitlines()[-1])
        finally:
            if child.poll() is None:
                child.kill()
            recorder.destroy_node()
            feedback.destroy_node()
    samples = sampler.samples
    rss = [s[1] for s in samples]
    recorded = recorder.messages
    after_warmup = [s for s in samples if s[2] >= 0.1 * recorded] or samples
    size = sum(f.stat().st_size for f in bag.iterdir())
    return {
        "experiment": experiment.name, "rate_hz": rate_hz, "duration_s": duration_s,
        "storage": storage, "compression": compression,
        "messages_published": published, "messages_recorded": recorded,
        "wall_s": wall, "messages_per_s": recorded / wall, "bag_bytes": size,
        "rss_start_mib": rss_start / 1024, "rss_peak_mib": max(rss) / 1024,
        "rss_at_10pct_mib": after_warmup[0][1] / 1024, "rss_end_mib": rss[-1] / 1024,
        "rss_growth_after_10pct_mib": (max(s[1] for s in after_warmup) - after_warmup[0][1])
        / 1024,
        "samples": [{"t_s": round(t, 3), "rss_mib": round(r / 1024, 2), "messages": n}
                    for t, r, n in samples],
    }


def publish(experiment_name: str, rate_hz: float, duration_s: float, window: int) -> int:
    """The synthetic plant + controller + trajectory stream (child process)."""
    experiment = load_experiment(experiment_name).with_overrides(rate_hz=rate_hz,
                                                                  duration_s=duration_s)
    robot = load_robot(experiment.robot)
    n, names, tasks = robot.n_actuators, robot.actuator_names, robot.task_names
    with ros_context() as context:
        node = Node("pkm_bench_publisher", context=context)
        recorded = [0]
        node.create_subscription(UInt64, FEEDBACK, lambda m: recorded.__setitem__(0, m.data), 10)
        pubs = {name: node.create_publisher(cls, name, qos.LOOP) for name, cls in (
            (topics.ENCODER_STATE, convert.JointState),
            (topics.TRUTH_ACTUATORS, convert.JointState),
            (topics.command_topic(robot.command_kind), convert.JointState),
            (topics.TRUTH_POSE, convert.PoseStamped), (topics.TRUTH_TWIST, TwistStamped),
            (topics.CLOCK, Clock), (topics.REFERENCE_JOINT, convert.JointTrajectory),
            (topics.REFERENCE_TASK, convert.JointTrajectory))}
        diagnostics = node.create_publisher(DiagnosticArray, topics.DIAGNOSTICS,
                                            qos.DIAGNOSTICS)
        from rclpy.executors import SingleThreadedExecutor

        executor = SingleThreadedExecutor(context=context)
        executor.add_node(node)
        state, command = cdr.JointStateCdr(names, n), cdr.JointStateCdr(names, 0, 0, n)
        truth = cdr.JointStateCdr(names, n, n, n)
        pose, twist = cdr.PoseStampedCdr(tasks), cdr.TwistStampedCdr(tasks)
        clock = cdr.ClockCdr()
        q = np.linspace(0.1, 0.2, n)
        zeros = np.zeros((REFERENCE_CHUNK, n))
        task_zeros = np.zeros((REFERENCE_CHUNK, len(tasks)))
        X = np.zeros(len(tasks))
        while pubs[topics.ENCODER_STATE].get_subscription_count() < 1:
            executor.spin_once(timeout_sec=0.05)
        diagnostics.publish(cdr.diagnostic("plant", DiagnosticStatus.OK, "started"))
        sent = 0
        publish_state = pubs[topics.ENCODER_STATE].publish
        publish_truth = pubs[topics.TRUTH_ACTUATORS].publish
        publish_command = pubs[topics.command_topic(robot.command_kind)].publish
        publish_pose = pubs[topics.TRUTH_POSE].publish
        publish_twist = pubs[topics.TRUTH_TWIST].publish
        for k in range(experiment.n_steps + 1):
            t_ns = k * experiment.period_ns
            if k % REFERENCE_CHUNK == 0:
                pubs[topics.REFERENCE_JOINT].publish(cdr.trajectory_chunk(
                    names, t_ns, experiment.period_ns, zeros, zeros, zeros))
                pubs[topics.REFERENCE_TASK].publish(cdr.trajectory_chunk(
                    tasks, t_ns, experiment.period_ns, task_zeros, task_zeros, task_zeros))
                sent += 2
            q[0] = k * 1e-7
            publish_state(state.serialize(t_ns, position=q))
            publish_truth(truth.serialize(t_ns, q, q, q))
            publish_pose(pose.serialize(t_ns, X))
            publish_twist(twist.serialize(t_ns, X))
            publish_command(command.serialize(t_ns, effort=q))
            sent += 5
            if k % 10 == 0:
                pubs[topics.CLOCK].publish(clock.serialize(t_ns))
                sent += 1
            while sent - recorded[0] > window:
                executor.spin_once(timeout_sec=0.01)
        diagnostics.publish(cdr.diagnostic("plant", DiagnosticStatus.OK, "done",
                                           {"steps": str(experiment.n_steps)},
                                           experiment.n_steps * experiment.period_ns))
        for publisher in (*pubs.values(), diagnostics):
            publisher.wait_for_all_acked(Duration(seconds=10.0))
        print(sent + 2, flush=True)  # + the two diagnostics
        node.destroy_node()
    return 0


def graph_run(experiment_name: str, rate_hz: float, duration_s: float, record: bool) -> int:
    """One composed run (child process of `overhead`): print its real-time factor as JSON."""
    from pkm_ros.tools.bench import graph_figures
    from pkm_ros.tools.ros_env import DomainLease

    experiment = load_experiment(experiment_name).with_overrides(rate_hz=rate_hz,
                                                                  duration_s=duration_s)
    with DomainLease():
        figures = graph_figures(experiment, "composed_recording" if record else "composed")
    print(json.dumps(figures))
    return 1 if "error" in figures else 0


def overhead(experiment_name: str, rate_hz: float, duration_s: float,
             pairs: int) -> dict[str, Any]:
    """Interleaved composed runs without and with recording; medians and the cost [%], by
    real-time factor (wall clock) and by the process's CPU time per step (what recording
    costs whatever else the machine runs: a shared machine's wall figures vary by more)."""
    import statistics

    layouts = ("composed", "composed_recording")
    runs: dict[str, list[float]] = {layout: [] for layout in layouts}
    cpu: dict[str, list[float]] = {layout: [] for layout in layouts}
    for i in range(pairs):
        for layout in layouts if i % 2 == 0 else layouts[::-1]:
            command = [sys.executable, "-m", _MODULE, "--graph-run", "--experiment",
                       experiment_name, "--rate", repr(rate_hz), "--duration", repr(duration_s)]
            if layout == "composed_recording":
                command.append("--record")
            out = subprocess.run(command, capture_output=True, text=True, timeout=600)
            figures = json.loads(out.stdout.strip().splitlines()[-1])
            if "error" in figures:
                raise RuntimeError(f"{layout} run failed: {figures['error']}")
            runs[layout].append(figures["real_time_factor"])
            cpu[layout].append(figures["cpu_us_per_step"])
    medians = {layout: statistics.median(values) for layout, values in runs.items()}
    cpu_medians = {layout: statistics.median(values) for layout, values in cpu.items()}
    return {"experiment": experiment_name, "rate_hz": rate_hz, "duration_s": duration_s,
            "pairs": pairs, "runs": runs, "median_real_time_factor": medians,
            "recording_cost_pct": 100.0 * (1.0 - medians["composed_recording"]
                                           / medians["composed"]),
            "cpu_us_per_step": cpu, "median_cpu_us_per_step": cpu_medians,
            "recording_cpu_cost_pct": 100.0 * (cpu_medians["composed_recording"]
                                               / cpu_medians["composed"] - 1.0)}


def main(argv: list[str] | None = None) -> int:
    """``scripts/bench_recorder.py``: print the RSS figures; optionally write them as JSON."""
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--experiment", default="veloce_p2p_pd",
                        help="experiment whose robot gives the topics (default veloce_p2p_pd)")
    parser.add_argument("--rate", type=float, default=10000.0, help="control rate [Hz]")
    parser.add_argument("--duration", type=float, default=60.0, help="simulated time [s]")
    parser.add_argument("--storage", choices=("mcap", "sqlite3"), default="mcap")
    parser.add_argument("--compression", choices=("none", "zstd"), default="none")
    parser.add_argument("--window", type=int, default=4000,
                        help="messages the publisher may run ahead of the recorder")
    parser.add_argument("--json", type=Path, help="write the figures and samples here")
    parser.add_argument("--overhead", type=int, metavar="PAIRS",
                        help="measure the cost of recording instead (PAIRS runs of each)")
    parser.add_argument("--publisher", action="store_true", help=argparse.SUPPRESS)
    parser.add_argument("--graph-run", action="store_true", help=argparse.SUPPRESS)
    parser.add_argument("--record", action="store_true", help=argparse.SUPPRESS)
    args = parser.parse_args(argv)
    if args.publisher:
        return publish(args.experiment, args.rate, args.duration, args.window)
    if args.graph_run:
        return graph_run(args.experiment, args.rate, args.duration, args.record)
    if args.overhead:
        figures = overhead(args.experiment, args.rate, args.duration, args.overhead)
        for layout, values in figures["runs"].items():
            print(f"{layout:<19} RTF {' '.join(f'{v:.3f}' for v in values)}  median "
                  f"{figures['median_real_time_factor'][layout]:.3f}")
            print(f"{'':<19} CPU us/step "
                  f"{' '.join(f'{v:.0f}' for v in figures['cpu_us_per_step'][layout])}  "
                  f"median {figures['median_cpu_us_per_step'][layout]:.1f}")
        print(f"recording costs {figures['recording_cost_pct']:.1f} % of the composed real-time "
              f"factor and {figures['recording_cpu_cost_pct']:.1f} % more CPU per step "
              f"({figures['experiment']}, {args.rate:g} Hz, {args.duration:g} s, "
              f"{args.overhead} interleaved pairs)")
        if args.json:
            args.json.parent.mkdir(parents=True, exist_ok=True)
            args.json.write_text(json.dumps(figures, indent=2) + "\n")
        return 0
    with tempfile.TemporaryDirectory(prefix="pkm-bench-recorder-") as tmp:
        figures = run(args.experiment, args.rate, args.duration, Path(tmp) / "bag",
                      args.storage, args.compression, window=args.window)
    print(f"recorded {figures['messages_recorded']} of {figures['messages_published']} messages "
          f"({args.duration:g} s at {args.rate:g} Hz, {args.storage}/{args.compression}) in "
          f"{figures['wall_s']:.1f} s wall ({figures['messages_per_s']:.0f} msg/s), bag "
          f"{figures['bag_bytes'] / 2**20:.1f} MiB")
    print(f"recorder RSS [MiB]: start {figures['rss_start_mib']:.1f}, at 10 % of the messages "
          f"{figures['rss_at_10pct_mib']:.1f}, peak {figures['rss_peak_mib']:.1f}, end "
          f"{figures['rss_end_mib']:.1f}; growth after 10 %: "
          f"{figures['rss_growth_after_10pct_mib']:.1f}")
    step = max(1, len(figures["samples"]) // 10)
    for sample in figures["samples"][::step]:
        print(f"  t = {sample['t_s']:7.1f} s  RSS {sample['rss_mib']:7.1f} MiB  "
              f"{sample['messages']:>9} messages")
    if args.json:
        args.json.parent.mkdir(parents=True, exist_ok=True)
        args.json.write_text(json.dumps(figures, indent=2) + "\n")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
