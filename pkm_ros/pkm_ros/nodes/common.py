"""What every pkm node shares: the experiment parameters, diagnostics and the Jazzy main()."""

from __future__ import annotations

import contextlib
import os
import sys
from collections.abc import Callable, Iterable, Iterator
from typing import Protocol

import rclpy
from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus
from rclpy.context import Context
from rclpy.executors import ExternalShutdownException
from rclpy.node import Node
from rclpy.qos import QoSProfile
from rclpy.task import Future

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
    """Declare ``experiment``, ``rate_hz``, ``duration_s`` and load the experiment.

    ``rate_hz`` and ``duration_s`` of 0 keep the experiment's values.
    """
    name = node.declare_parameter("experiment", "").value
    if not name:
        raise PkmError(f"{node.get_name()}: parameter 'experiment' is required "
                       "(a name in config/experiments or a YAML path)")
    rate = node.declare_parameter("rate_hz", 0.0).value
    duration = node.declare_parameter("duration_s", 0.0).value
    return load_experiment(name).with_overrides(rate_hz=rate or None, duration_s=duration or None)


def truth_channels(plant: Plant) -> list[tuple[Channel, tuple[str, ...]]]:
    """The registry's plant truth channels ``plant`` has (at least one entry), each with the
    names of its entries."""
    present = [(c, tuple(getattr(plant, c.names))) for c in channels.plant_effort_channels()]
    return [(c, names) for c, names in present if names]


class Recording(Protocol):
    """A bag recorder in this process (the composed layout's): loop publishers hand it the
    bytes they publish instead of it subscribing over DDS."""

    def sink(self, topic: str) -> Callable[[bytes], None]:
        """The function that writes one serialized message of ``topic`` to the bag."""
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
        self._record = recording.sink(topic) if recording is not None else None

    def publish(self, data: bytes) -> None:
        """Publish one serialized message (and record it)."""
        self.publisher.publish(data)
        if self._record is not None:
            self._record(data)


class Diagnostics:
    """Low-rate status publisher on /diagnostics."""

    def __init__(self, node: Node, recording: Recording | None = None) -> None:
        self._node = node
        self._publisher = LoopPublisher(node, DiagnosticArray, topics.DIAGNOSTICS,
                                        qos.DIAGNOSTICS, recording)

    def report(self, level: bytes, message: str, values: dict[str, str] | None = None,
               t_ns: int = 0) -> None:
        """Publish one status (and log it, except OK)."""
        self._publisher.publish(cdr.diagnostic(self._node.get_name(), level, message, values,
                                               t_ns))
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


def finish_with_plant(node: Node, done: Future) -> None:
    """Complete ``done`` when the plant reports the end of the run on /diagnostics."""

    def on_diagnostics(msg: DiagnosticArray) -> None:
        status = run_end_status(msg)
        if status is not None and not done.done():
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


def spin_node(factory: Callable[[], Node], args: list[str] | None = None) -> int:
    """Create a node and spin it until it reports done or the process is interrupted.

    Config errors become one line on stderr and exit code 2, no traceback; a run that ended
    with the plant's ERROR exits with EXIT_RUN_FAILED.
    """
    from rclpy.experimental import EventsExecutor

    rclpy.init(args=args)
    node = None
    executor = None
    try:
        node = factory()
        executor = EventsExecutor()
        executor.add_node(node)
        done = getattr(node, "done", None)
        if done is not None:
            # EventsExecutor busy-waits without dispatching callbacks when given no timeout.
            while not done.done() and rclpy.ok():
                executor.spin_until_future_complete(done, timeout_sec=60.0)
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
