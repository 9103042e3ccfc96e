"""What every pkm node shares: the experiment parameters, diagnostics and the Jazzy main()."""

from __future__ import annotations

import contextlib
import faulthandler
import math
import os
import signal
import sys
import time
from collections.abc import Callable, Iterable, Iterator, Mapping
from typing import Any, NoReturn, Protocol

import rclpy
from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus
from rclpy.context import Context
from rclpy.event_handler import SubscriptionEventCallbacks
from rclpy.executors import ExternalShutdownException
from rclpy.node import Node
from rclpy.qos import QoSProfile
from rclpy.task import Future
from std_msgs.msg import Empty

from pkm_interfaces_py import cdr, channels, qos, topics
from pkm_interfaces_py.channels import Channel
from pkm_ros.core.errors import PkmError
from pkm_ros.core.experiment import Experiment, load_experiment
from pkm_ros.core.plant.base import Plant

OK = DiagnosticStatus.OK
WARN = DiagnosticStatus.WARN
ERROR = DiagnosticStatus.ERROR
# Exit status of a node whose run ended with the plant's ERROR (a safety stop, a missing
# command, a controller error): distinct from 1 (a crash) and 2 (a config error).
EXIT_RUN_FAILED = 3


def declare_experiment(node: Node) -> Experiment:
    """Declare ``experiment``, ``rate_hz``, ``duration_s``, ``timing`` and load the experiment,
    checked as ``pkm run`` checks its input (the same functions): the experiment file (unknown
    keys included), the rate, duration and timing mode (``rate_hz`` as ``--rate``: at most
    MAX_RATE_HZ), and the predicted size of the run (`check_run_fits`), before the node
    creates anything.

    ``rate_hz`` and ``duration_s`` of 0, and ``timing`` "", keep the experiment's values.

    Raises:
        PkmError: One line naming the node and the parameter or the file.
    """
    from pkm_ros.core.config import InvalidValueError
    from pkm_ros.core.experiment import (
        check_duration_s,
        check_rate_hz,
        check_run_fits,
        check_timing,
    )
    from pkm_ros.nodes.parameters import declare, required, zero_or

    name = declare(node, "experiment", "",
                   required("a name in config/experiments or a YAML path"))
    rate = declare(node, "rate_hz", 0.0, zero_or(check_rate_hz), "control rate [Hz]; 0: the "
                   "experiment's")
    duration = declare(node, "duration_s", 0.0, zero_or(check_duration_s),
                       "simulated time [s]; 0: the experiment's")
    timing = declare(node, "timing", "", lambda v: v if v == "" else check_timing(v),
                     "lockstep or realtime; \"\": the experiment's")
    try:
        experiment = load_experiment(name).with_overrides(rate_hz=rate or None,
                                                          duration_s=duration or None,
                                                          timing=timing or None)
    except InvalidValueError as error:
        raise error.parameter(node.get_name()) from None
    try:
        check_run_fits(experiment)
    except PkmError as error:
        raise PkmError(f"{node.get_name()}: {error}") from None
    return experiment


def truth_channels(plant: Plant) -> list[tuple[Channel, tuple[str, ...]]]:
    """The registry's plant truth channels ``plant`` has (at least one entry), each with the
    names of its entries."""
    present = [(c, tuple(getattr(plant, c.names))) for c in channels.plant_effort_channels()]
    return [(c, names) for c, names in present if names]


class Recording(Protocol):
    """A bag recorder in this process (the composed layout's): loop publishers hand it the
    bytes they publish instead of it subscribing over DDS."""

    def attach(self, topic: str, publisher: LoopPublisher) -> None:
        """Set ``publisher.record`` to the function that writes one serialized message of
        ``topic`` to the bag (and to None whenever the topic is recorded over DDS)."""
        ...

    def ready(self) -> bool:
        """Every declared publisher is recorded: the plant may start."""
        ...


class LoopPublisher:
    """Publisher of one loop topic that publishes serialized messages (see pkm_interfaces_py.cdr)
    and hands each one to the in-process recording, if any.

    Recording at the publisher costs one bag write per message; a recorder subscribing in the
    same process costs a DDS delivery, an executor dispatch and a Python callback per message
    on top (measured: ``scripts/bench_recorder.py --overhead``, README Performance).
    """

    def __init__(self, node: Node, msg_type: type, topic: str, profile: QoSProfile,
                 recording: Recording | None = None) -> None:
        self.publisher = node.create_publisher(msg_type, topic, profile)
        self.record: Callable[[bytes], None] | None = None  # set by the recording
        if recording is not None:
            recording.attach(topic, self)

    def publish(self, data: bytes) -> None:
        """Publish one serialized message (and record it)."""
        self.publisher.publish(data)
        record = self.record
        if record is not None:
            record(data)


class Diagnostics:
    """Low-rate status publisher on /diagnostics."""

    def __init__(self, node: Node, recording: Recording | None = None) -> None:
        self._node = node
        self._publisher = LoopPublisher(node, DiagnosticArray, topics.DIAGNOSTICS,
                                        qos.DIAGNOSTICS, recording)

    def report(self, level: bytes, message: str, values: dict[str, str] | None = None,
               t_ns: int = 0, status_name: str | None = None, log: bool = True) -> None:
        """Publish one status (and, with ``log``, log it unless OK), named ``status_name``
        (default: the node's name, which the run's end statuses must carry:
        `topics.is_run_end`)."""
        self._publisher.publish(cdr.diagnostic(status_name or self._node.get_name(), level,
                                               message, values, t_ns))
        if not log:
            return
        if level == ERROR:
            self._node.get_logger().error(message)
        elif level == WARN:
            self._node.get_logger().warning(message)

    @property
    def publisher(self):
        """The underlying rclpy publisher (to wait for acknowledgements before exit)."""
        return self._publisher.publisher


def run_end_status(msg: DiagnosticArray) -> DiagnosticStatus | None:
    """The plant's end-of-run status in ``msg`` (OK "done" or ERROR), if there is one."""
    for status in msg.status:
        if topics.is_run_end(status.name, status.message, status.level):
            return status
    return None


# [s] after a watched node left cleanly, how long its last messages (the plant's end of run)
# may take to be handled before its leaving counts as the end of the run
LEFT_GRACE_S = 0.5


def announce_and_watch(node: Node, watched: Iterable[str],
                       on_gone: Callable[[str, str], None], *,
                       announce_once_watched_alive: bool = False) -> Mapping[str, bool]:
    """Carry ``node``'s liveliness on its alive topic, and call ``on_gone(name, why)`` when a
    watched node's process stops asserting its own (dies, or hangs in native code) for
    ``qos.ALIVE_LEASE_S``, or ``LEFT_GRACE_S`` after it exited cleanly (its publisher
    destroyed). The callee ignores it once the run is over: a node leaving after the end is
    the normal case.

    With ``announce_once_watched_alive`` the node announces itself only once it has seen
    every watched node alive: a plant that waits for its participants' liveliness before it
    starts then knows that each of them would see it die (a node that never matched the
    plant's liveliness cannot tell a dead plant from one not started yet, and waits).

    Returns:
        Whether each watched node is alive now, by name (kept up to date).
    """
    alive: dict[str, bool] = dict.fromkeys(watched, False)
    announced: list[Any] = []

    def announce() -> None:
        announced.append(node.create_publisher(Empty, topics.alive_topic(node.get_name()),
                                               qos.ALIVE))

    if not announce_once_watched_alive or not alive:
        announce()
    for name in alive:
        def on_liveliness(info: Any, name: str = name) -> None:
            alive[name] = info.alive_count > 0
            if alive[name] and not announced and all(alive.values()):
                announce()
            if info.not_alive_count_change > 0:
                on_gone(name, f"is gone (no liveliness for {qos.ALIVE_LEASE_S:g} s)")
            elif info.alive_count_change < 0 and info.alive_count == 0:
                def after_grace() -> None:
                    node.destroy_timer(timer)
                    on_gone(name, "exited")

                timer = node.create_timer(LEFT_GRACE_S, after_grace)

        node.create_subscription(
            Empty, topics.alive_topic(name), lambda _: None, qos.ALIVE,
            event_callbacks=SubscriptionEventCallbacks(liveliness=on_liveliness))
    return alive


# [s] how long a node's last samples may wait for their readers' acknowledgements at exit:
# a recorder in another process can lag seconds behind at 10 kHz; a run that ended because a
# node is gone waits briefly, since the dead node's readers stay matched until DDS's lease ends.
ACK_BUDGET_S = 30.0
# key of the plant's final /diagnostics value naming the node whose loss ended the run
LOST_PARTICIPANT = "lost_participant"
ACK_BUDGET_AFTER_LOSS_S = 0.2

# the real-time statistics' /diagnostics status (not the node's name: that status ends runs)
TIMING_STATUS = "plant/timing"
T0_KEY = "t0_monotonic_ns"  # in TIMING_STATUS: the deadline of step 0 [ns, time.monotonic_ns()]
# in the real-time end status: the states published for the steps before the last (the
# controllers count those they never received as lost)
PUBLISHED_STATES_KEY = "published_states"
# a real-time controller's last line on stdout: its arrival statistics, for a supervisor
ARRIVALS_TAG = "pkm-controller-arrivals "


def wait_for_acks(publishers: Iterable[Any], budget_s: float) -> None:
    """Wait, within one ``budget_s`` for all of them, until every reader of each publisher
    has acknowledged its samples."""
    from rclpy.duration import Duration

    deadline = time.monotonic() + budget_s
    for publisher in publishers:
        left = deadline - time.monotonic()
        if left <= 0.0:
            return
        publisher.wait_for_all_acked(Duration(seconds=left))


def end_when_plant_gone(node: Node, done: Future) -> None:
    """Announce ``node``'s liveliness and complete ``done`` with ERROR (exit status
    EXIT_RUN_FAILED) when the plant's process is gone, saying so on stderr."""

    def on_gone(name: str, why: str) -> None:
        if not done.done():
            print(f"{node.get_name()}: error: {name} {why} before the end of the run",
                  file=sys.stderr, flush=True)
            done.set_result(ERROR)
            node.lost_participant = name

    announce_and_watch(node, ("plant",), on_gone, announce_once_watched_alive=True)


def finish_with_plant(node: Node, done: Future) -> None:
    """Complete ``done`` when the plant reports the end of the run on /diagnostics."""

    def on_diagnostics(msg: DiagnosticArray) -> None:
        status = run_end_status(msg)
        if status is not None and not done.done():
            node.run_end_values = {entry.key: entry.value for entry in status.values}
            # the node whose loss ended the run: its readers will never acknowledge
            node.lost_participant = node.run_end_values.get(LOST_PARTICIPANT)
            done.set_result(status.level)

    node.create_subscription(DiagnosticArray, topics.DIAGNOSTICS, on_diagnostics,
                             qos.DIAGNOSTICS)


@contextlib.contextmanager
def ros_context() -> Iterator[Context]:
    """A private rclpy Context on this process's ROS_DOMAIN_ID (0 if unset), shut down on exit
    (what an in-process graph, replay or regress runs its nodes in)."""
    context = Context()
    rclpy.init(context=context, domain_id=int(os.environ.get("ROS_DOMAIN_ID", "0")))
    try:
        yield context
    finally:
        rclpy.try_shutdown(context=context)


def close_nodes(nodes: Iterable[Node]) -> None:
    """Close what a node holds open (a recorder's bag) and destroy it, for each node."""
    for node in nodes:
        close = getattr(node, "close", None)
        if close is not None:
            close()
        node.destroy_node()


def spin_until_done(executor: Any, node: Any, ok: Callable[[], bool],
                    timeout_s: float = math.inf,
                    progress: Callable[[int], None] | None = None) -> None:
    """Spin ``executor`` until ``node.done`` completes, ``ok()`` turns false or ``timeout_s``
    [s] has passed. A node with a ``paced`` Future (the real-time plant) runs its own loop,
    ``node.run_paced``, once that completes, its waits spinning the executor.

    Args:
        progress: Called with ``node.k`` about once a second.
    """
    deadline = time.monotonic() + timeout_s
    while not node.done.done() and ok() and time.monotonic() < deadline:
        paced = getattr(node, "paced", None)  # (a managed node has it once configured)
        if paced is not None and paced.done() and not node.done.done():
            node.run_paced(lambda t: executor.spin_once(timeout_sec=t), progress)
            continue
        # EventsExecutor busy-waits without dispatching callbacks when given no timeout.
        executor.spin_until_future_complete(node.done if paced is None else paced,
                                            timeout_sec=min(1.0, timeout_s))
        if progress is not None:
            progress(node.k)


class _Process:
    """Whether this process runs one node of its own (`spin_node`: ``ros2 run``, the
    processes layout) rather than several (the composed layout, a test's executor)."""

    own = False


def kill_time_ns(experiment: Experiment, node_name: str) -> int | None:
    """When a kill fault ends ``node_name`` [ns of sim time], if the node runs in a process
    of its own; None without such a fault, or in a shared process (there the composed
    runner removes the node from its executor instead)."""
    if not _Process.own:
        return None
    times = [fault.window_ns()[0] for fault in experiment.faults
             if fault.kind == "kill" and fault.node == node_name]
    return min(times) if times else None


def die_of_kill(node_name: str, t_ns: int) -> NoReturn:
    """End this process as a crash does (SIGKILL: no cleanup, no goodbye on any topic)."""
    print(f"{node_name}: killed by a fault at t = {t_ns * 1e-9:.6f} s", file=sys.stderr,
          flush=True)
    os.kill(os.getpid(), signal.SIGKILL)
    raise AssertionError("unreachable: SIGKILL cannot be caught")


def spin_node(factory: Callable[[], Node], args: list[str] | None = None) -> int:
    """Create a node and spin it until it reports done or the process is interrupted.

    Config errors become one line on stderr and exit code 2, no traceback; a run that ended
    with the plant's ERROR exits with EXIT_RUN_FAILED.
    """
    from rclpy.experimental import EventsExecutor

    # A native crash (rclpy, the rmw, numpy) then leaves its Python stack on stderr, which a
    # supervisor prints as the node's last lines, instead of dying with no output at all.
    faulthandler.enable()
    rclpy.init(args=args)
    node = None
    executor = None
    _Process.own = True
    try:
        node = factory()
        executor = EventsExecutor()
        executor.add_node(node)
        done = getattr(node, "done", None)
        if done is not None:
            spin_until_done(executor, node, rclpy.ok)
            finish = getattr(node, "finish_before_exit", None)
            if finish is not None:
                finish()
            if done.done() and done.result() == ERROR:
                return EXIT_RUN_FAILED
        else:
            executor.spin()
        return 0
    except PkmError as error:
        print(f"{sys.argv[0].rsplit('/', 1)[-1]}: error: {error}", file=sys.stderr)
        return 2
    except (KeyboardInterrupt, ExternalShutdownException):
        return 0
    except RuntimeError as error:
        # SIGTERM (docker stop, compose down) shuts the context down from rclpy's signal
        # handler; a callback caught in the middle then fails on the invalid context
        # (RCLError). That is the stop asked for, not a crash.
        if rclpy.ok():
            raise
        print(f"{sys.argv[0].rsplit('/', 1)[-1]}: stopped by a signal ({error})",
              file=sys.stderr)
        return 0
    finally:
        # Tear down in dependency order, each step while the next still exists: the executor
        # (it holds the node's callbacks), then the node, then the context.
        if executor is not None:
            if node is not None:
                executor.remove_node(node)
            executor.shutdown()
            del executor
        if node is not None:
            close_nodes([node])
        rclpy.try_shutdown()
