"""``pkm regress``: drive a controller open-loop with a bag's recorded loop, in lockstep.

The regress node takes the plant's place: it publishes the recorded encoder state stamped
t_k (raw bytes, exactly as recorded), waits for the controller's command stamped t_k,
compares it with the recorded one, and only then publishes t_k+1. Before each state it
publishes every recorded reference chunk, /clock sample and command stamped up to t_k, so the
controller sees what it saw in the run. The lockstep is event-driven: the command callback
publishes the next state (no polling loop); a 10 ms watchdog re-publishes an unanswered
state (liveness, as the plant does) and enforces the timeout.

Controllers:
    a scheme name: our ControllerNode for it runs in this process, on a private ROS domain,
        with the bag's experiment (or ``--experiment``: its gains, the bag's rate);
    ``external`` or a node name: a controller already running in the caller's ROS graph
        (ROS_DOMAIN_ID); a node name is first looked for in the graph.
"""

from __future__ import annotations

import argparse
import os
import tempfile
import time
from collections.abc import Iterator
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus
from geometry_msgs.msg import WrenchStamped
from rclpy.duration import Duration
from rclpy.node import Node
from rclpy.task import Future
from rosgraph_msgs.msg import Clock
from sensor_msgs.msg import JointState
from trajectory_msgs.msg import JointTrajectory

from pkm_interfaces_py import cdr, qos, topics
from pkm_interfaces_py.channels import CONTRACT_VERSION
from pkm_ros.bags.contents import NS, ROBOT, bag_experiment, iter_raw, recorded_switches
from pkm_ros.bags.reader import custom_data
from pkm_ros.core.errors import ConfigError, PkmError
from pkm_ros.core.experiment import Experiment, load_experiment
from pkm_ros.core.plant.assembly import force_sensor_frames
from pkm_ros.core.robots import load_robot
from pkm_ros.nodes.common import close_nodes, ros_context

EXTERNAL = "external"


class CommandComparison:
    """Compares a controller's commands with recorded ones, stamp by stamp.

    Equal means bitwise equal effort arrays (same length, same float64 bit patterns). The
    raw CDR bytes are compared first (the common, identical case costs one bytes compare).
    """

    def __init__(self) -> None:
        from rosbags.typesys import Stores, get_typestore

        self._typestore = get_typestore(Stores.ROS2_JAZZY)
        self.compared = 0
        self.identical = 0
        self.first_divergence_ns: int | None = None
        self.max_difference = 0.0
        self.max_difference_ns: int | None = None
        self.max_difference_joint = ""

    def effort(self, raw: bytes) -> tuple[np.ndarray, list[str]]:
        """Effort array and joint names of a serialized JointState."""
        msg = self._typestore.deserialize_cdr(raw, "sensor_msgs/msg/JointState")
        return np.asarray(msg.effort, dtype=float), list(msg.name)

    def compare(self, t_ns: int, produced: bytes, recorded: bytes) -> bool:
        """Compare one pair; return whether it is identical."""
        self.compared += 1
        if produced == recorded:
            self.identical += 1
            return True
        (new, names), (old, _) = self.effort(produced), self.effort(recorded)
        if new.shape == old.shape and np.array_equal(new.view(np.uint64), old.view(np.uint64)):
            self.identical += 1
            return True
        if self.first_divergence_ns is None:
            self.first_divergence_ns = t_ns
        if new.shape == old.shape:
            difference = np.abs(new - old)
            difference[np.isnan(difference)] = np.inf
            joint = int(np.argmax(difference))
            if difference[joint] > self.max_difference or self.max_difference_ns is None:
                self.max_difference = float(difference[joint])
                self.max_difference_ns = t_ns
                self.max_difference_joint = names[joint] if joint < len(names) else str(joint)
        else:
            self.max_difference, self.max_difference_ns = float("inf"), t_ns
            self.max_difference_joint = f"{len(new)} efforts instead of {len(old)}"
        return False

    @property
    def ok(self) -> bool:
        """Every compared command was identical (and there was at least one)."""
        return self.compared > 0 and self.identical == self.compared

    def summary(self, unit: str = "") -> str:
        """One line: ``identical: N commands`` or where and how much they diverge."""
        if self.ok:
            return f"identical: {self.compared} commands"
        if self.compared == 0:
            return "no commands compared"
        first = (self.first_divergence_ns or 0) / NS
        where = (self.max_difference_ns or 0) / NS
        return (f"differs: {self.compared - self.identical} of {self.compared} commands; first "
                f"diverging stamp t = {first:.6f} s; largest difference "
                f"{self.max_difference:.6g}{unit} ({self.max_difference_joint}) at "
                f"t = {where:.6f} s")


class RegressError(PkmError):
    """The regression cannot run: wrong robot, no controller, a controller error."""


@dataclass
class RegressResult:
    """Outcome of a regression.

    Attributes:
        comparison: The command comparison (counts, first divergence, largest difference).
        states: Encoder states published.
        unanswered: Recorded commands the controller never produced a counterpart for.
        wall_s: Wall time of the lockstep loop [s].
    """

    comparison: CommandComparison
    states: int
    unanswered: int
    wall_s: float


class RegressNode(Node):
    """Plays the plant from a bag and compares the controller's commands with the bag's."""

    def __init__(self, stream: Iterator[tuple[str, int, bytes]], command_kind: str,
                 final_stamp_ns: int, actuator_names: tuple[str, ...], timeout_s: float,
                 controllers: int = 1, force_sensor_topics: tuple[str, ...] = (),
                 period_ns: int = 1, **kwargs: Any) -> None:
        super().__init__("pkm_regress", **kwargs)
        self._period_ns = period_ns
        self._stream = stream
        self._command_topic = topics.command_topic(command_kind)
        self._recorded_commands = {self._command_topic,
                                   *topics.LEGACY_COMMAND_TOPICS.get(command_kind, ())}
        self._final_ns = final_stamp_ns
        self._names = list(actuator_names)
        self._timeout_s = timeout_s
        self.comparison = CommandComparison()
        self.done = Future()
        self.error: str | None = None
        self.states = 0
        self.started = False
        self._peeked: tuple[str, int, bytes] | None = None
        self._waiting_ns: int | None = None
        self._last_state_ns = -1
        self._state_raw = b""
        # stamp -> actuator names -> serialized command (one message per controller)
        self._produced: dict[int, dict[tuple[str, ...], bytes]] = {}
        self._expected: dict[int, dict[tuple[str, ...], bytes]] = {}
        self._answered: dict[int, set[tuple[str, ...]]] = {}
        self._controllers = controllers
        self._last_progress = time.monotonic()
        self._resends = 0
        self._wall_start = 0.0
        self.wall_s = 0.0
        self.state_pub = self.create_publisher(JointState, topics.ENCODER_STATE, qos.LOOP)
        self._publish = {
            topics.ENCODER_STATE: self.state_pub.publish,
            topics.REFERENCE_JOINT: self.create_publisher(
                JointTrajectory, topics.REFERENCE_JOINT, qos.LOOP).publish,
            topics.REFERENCE_TASK: self.create_publisher(
                JointTrajectory, topics.REFERENCE_TASK, qos.LOOP).publish,
            topics.CLOCK: self.create_publisher(Clock, topics.CLOCK, qos.LOOP).publish,
            **{topic: self.create_publisher(WrenchStamped, topic, qos.LOOP).publish
               for topic in force_sensor_topics},
        }
        self.diagnostics_pub = self.create_publisher(DiagnosticArray, topics.DIAGNOSTICS,
                                                     qos.DIAGNOSTICS)
        for kind in ("effort", "voltage"):
            topic = topics.command_topic(kind)
            self.create_subscription(JointState, topic, self._on_command_for(topic),
                                     qos.COMMAND_READER, raw=True)
        self.create_subscription(DiagnosticArray, topics.DIAGNOSTICS, self.on_diagnostics,
                                 qos.DIAGNOSTICS)
        self.create_timer(0.01, self.on_watchdog)

    # -- lockstep -------------------------------------------------------------------------------
    def _advance(self) -> None:
        """Publish up to the next state the controller must answer, and everything stamped
        at the same time; complete ``done`` when the bag is exhausted."""
        waiting: int | None = None
        while True:
            try:
                item = self._peeked if self._peeked is not None else next(self._stream, None)
            except PkmError as error:  # a damaged bag: end the run with its one-line message
                self._fail(str(error))
                return
            self._peeked = None
            if item is None:
                break
            topic, t_ns, raw = item
            if waiting is not None and t_ns > waiting:
                self._peeked = item
                break
            if topic in self._recorded_commands:
                if t_ns >= self._final_ns:
                    continue  # an answer to the final state, which ends the run unanswered
                names = tuple(self.comparison.effort(raw)[1])
                self._expected.setdefault(t_ns, {}).setdefault(names, raw)
                self._match(t_ns)
            elif topic == topics.ENCODER_STATE:
                if t_ns <= self._last_state_ns:
                    continue  # a state the plant re-published for liveness
                self._last_state_ns = t_ns
                self._publish[topic](raw)
                self.states += 1
                if t_ns < self._final_ns and waiting is None:
                    waiting = t_ns
                    self._state_raw = raw
            else:
                self._publish[topic](raw)
        self._waiting_ns = waiting
        self._last_progress = time.monotonic()
        self._resends = 0
        if waiting is None:
            self._finish()

    def _match(self, t_ns: int) -> None:
        """Compare every produced command of ``t_ns`` that has its recorded counterpart (the
        recorded message naming the same actuators)."""
        produced, expected = self._produced.get(t_ns, {}), self._expected.get(t_ns, {})
        for names in [n for n in produced if n in expected]:
            self.comparison.compare(t_ns, produced.pop(names), expected.pop(names))
        for table in (self._produced, self._expected):
            if t_ns in table and not table[t_ns]:
                del table[t_ns]

    def _on_command_for(self, topic: str):
        def on_command(raw: bytes) -> None:
            if self.done.done():
                return
            if topic != self._command_topic:
                self._fail(f"the controller commands on {topic}; the bag's robot is driven on "
                           f"{self._command_topic}: a controller for another robot?")
                return
            t_ns = cdr.stamp_ns(raw)
            names = tuple(self.comparison.effort(raw)[1])
            if t_ns != self._waiting_ns or names in self._answered.get(t_ns, ()):
                return  # an answer to a re-published state
            if not set(names) <= set(self._names):
                self._fail(f"the controller commands joints {list(names)}; the bag's robot "
                           f"has {self._names}: a controller for another robot?")
                return
            self._produced.setdefault(t_ns, {})[names] = raw
            self._answered.setdefault(t_ns, set()).add(names)
            self._match(t_ns)
            if len(self._answered[t_ns]) >= self._controllers:
                del self._answered[t_ns]
                self._advance()

        return on_command

    def on_diagnostics(self, msg: DiagnosticArray) -> None:
        """A controller that reports an error ends the regression with its message."""
        for status in msg.status:
            if status.level == DiagnosticStatus.ERROR and status.name != "plant" and \
                    not self.done.done():
                self._fail(f"{status.name}: {status.message}")

    def on_watchdog(self) -> None:
        """Start once a controller listens; re-publish an unanswered state; time out."""
        if self.done.done():
            return
        now = time.monotonic()
        if not self.started:
            if self.state_pub.get_subscription_count() >= 1:
                self.started = True
                self._wall_start = time.perf_counter()
                # what the plant says at step 0: a foreign controller learns N from it
                self.diagnostics_pub.publish(cdr.diagnostic(
                    "plant", DiagnosticStatus.OK, "started",
                    {"steps": str(self._final_ns // self._period_ns),
                     "contract_version": CONTRACT_VERSION}, 0))
                self._advance()
            elif now - self._last_progress > self._timeout_s:
                self._fail(f"no controller subscribed to {topics.ENCODER_STATE} within "
                           f"{self._timeout_s:g} s (ROS_DOMAIN_ID="
                           f"{os.environ.get('ROS_DOMAIN_ID', '0')})")
            return
        idle = now - self._last_progress
        if idle > self._timeout_s:
            t = (self._waiting_ns or 0) * 1e-9
            self._fail(f"no command for the state at t = {t:.6f} s within {self._timeout_s:g} s")
        elif idle > 0.5 * (self._resends + 1):
            self._resends += 1
            self.state_pub.publish(self._state_raw)

    def _fail(self, message: str) -> None:
        if not self.done.done():
            self.error = message
            self.wall_s = time.perf_counter() - self._wall_start
            self.done.set_result(False)

    def _finish(self) -> None:
        """Tell the controller the run is over (as the plant would) and complete ``done``."""
        self.wall_s = time.perf_counter() - self._wall_start
        self.diagnostics_pub.publish(cdr.diagnostic(
            "plant", DiagnosticStatus.OK, "done",
            {"steps": str(self.states), "final_stamp_ns": str(self._last_state_ns)},
            max(self._last_state_ns, 0)))
        if not self.done.done():
            self.done.set_result(True)

    @property
    def unanswered(self) -> int:
        """Recorded commands left without a produced counterpart."""
        return sum(len(commands) for commands in self._expected.values())

    def finish_before_exit(self) -> None:
        """Let external readers acknowledge the last samples."""
        for publisher in (self.state_pub, self.diagnostics_pub):
            publisher.wait_for_all_acked(Duration(seconds=2.0))


def _controller_kind(name: str) -> str:
    """``scheme``, ``external`` or ``node`` for a ``--controller`` value."""
    from pkm_ros.core.controllers import load_scheme

    if name == EXTERNAL:
        return EXTERNAL
    try:
        load_scheme(name)
    except ConfigError:
        return "node"
    return "scheme"


def _known_schemes() -> list[str]:
    import pkgutil

    import pkm_ros.core.controllers as package
    from pkm_ros.core.controllers import load_scheme

    names = []
    for module in pkgutil.iter_modules(package.__path__):
        try:
            load_scheme(module.name)
        except (ConfigError, ImportError):
            continue
        names.append(module.name)
    return sorted(names)


def regress(bag: Path, controller: str, experiment_name: str | None = None,
            timeout_s: float = 10.0) -> RegressResult:
    """Drive ``controller`` with the bag's states and references; compare its commands.

    Raises:
        BagError: Bad bag.
        RegressError: Robot mismatch, no controller, a controller error or timeout.
    """
    bag = Path(bag)
    recorded_robot = custom_data(bag).get(ROBOT, "")
    with tempfile.TemporaryDirectory(prefix="pkm-regress-") as workdir:
        experiment, experiment_path = bag_experiment(bag, Path(workdir))
        robot = load_robot(experiment.robot)
        if recorded_robot and robot.name != recorded_robot:
            raise RegressError(f"bag {bag} was recorded on robot '{recorded_robot}' but its "
                               f"experiment names robot '{robot.name}'")
        if experiment_name is not None:
            chosen = load_experiment(experiment_name)
            chosen_robot = load_robot(chosen.robot).name
            if chosen_robot != robot.name:
                raise RegressError(f"bag {bag} was recorded on robot '{robot.name}'; "
                                   f"experiment {chosen.name} is for robot '{chosen_robot}'")
            assert chosen.source is not None
            experiment_path = chosen.source
        kind = _controller_kind(controller)
        specs = experiment.controller_specs()
        if kind != "scheme":
            return _run(bag, experiment, robot, timeout_s,
                        node_name=None if kind == EXTERNAL else controller)
        gains_from = chosen if experiment_name is not None else experiment
        specs = gains_from.controller_specs()
        if controller not in {spec.scheme for spec in specs}:
            raise RegressError(
                f"experiment {gains_from.name} is for scheme '{gains_from.scheme}', not "
                f"'{controller}': name an experiment with {controller} gains (--experiment)")
        from pkm_ros.tools.ros_env import DomainLease

        # Each controller loads the experiment file (its gains), at the bag's rate and
        # duration; an experiment with several controllers runs them all (one command each).
        common = {"experiment": str(experiment_path), "rate_hz": experiment.rate_hz,
                  "duration_s": experiment.duration_s}
        nodes = [(spec.name, {**common, "scheme": spec.scheme, "controller_name": spec.name})
                 for spec in specs]
        with DomainLease():
            return _run(bag, experiment, robot, timeout_s, controllers=nodes)


def _run(bag: Path, experiment: Experiment, robot: Any, timeout_s: float,
         controllers: list[tuple[str, dict[str, Any]]] | None = None,
         node_name: str | None = None) -> RegressResult:
    """Regress in-process ``controllers`` ((node name, parameters) each) or, without them,
    a running node (``node_name``, or any for external)."""
    from rclpy.experimental import EventsExecutor
    from rclpy.parameter import Parameter

    sensors = tuple(topics.force_sensor_topic(name) for name, _ in force_sensor_frames(robot))
    wanted = {topics.ENCODER_STATE, topics.REFERENCE_JOINT, topics.REFERENCE_TASK,
              topics.CLOCK, topics.command_topic(robot.command_kind), *sensors,
              *topics.LEGACY_COMMAND_TOPICS.get(robot.command_kind, ())}
    nodes: list[Node] = []
    with ros_context() as context:
        try:
            node = RegressNode(iter_raw(bag, wanted), robot.command_kind,
                               experiment.n_steps * experiment.period_ns, robot.actuator_names,
                               timeout_s, controllers=len(experiment.controller_specs()),
                               force_sensor_topics=sensors, period_ns=experiment.period_ns,
                               context=context)
            nodes.append(node)
            executor = EventsExecutor(context=context)
            executor.add_node(node)
            if controllers:
                from pkm_ros.nodes.controller_node import ControllerNode

                for name, parameters in controllers:
                    controller = ControllerNode(parameters["scheme"], name=name,
                                                context=context, parameter_overrides=[
                                                    Parameter(k, value=v)
                                                    for k, v in parameters.items()])
                    nodes.append(controller)
                    executor.add_node(controller)
                    _request_recorded_switches(bag, controller, name)
            elif node_name is not None:
                _wait_for_node(node, executor, node_name, timeout_s)
            while not node.done.done():
                executor.spin_until_future_complete(node.done, timeout_sec=1.0)
            if node.error is not None:
                raise RegressError(node.error)
            if not controllers:
                node.finish_before_exit()
            return RegressResult(node.comparison, node.states, node.unanswered, node.wall_s)
        finally:
            close_nodes(nodes)


def _request_recorded_switches(bag: Path, controller: Any, name: str) -> None:
    """Ask ``controller`` (ours, in this process) for every switch its namesake made in the
    bag (its ``switch`` parameter, as a user asks for one), so that a run switched on request
    regresses as recorded; a switch its experiment schedules is that switch again.

    Raises:
        RegressError: The controller refuses one (another experiment's stages).
    """
    from rclpy.parameter import Parameter

    for t_ns, stage in recorded_switches(bag, name):
        if not controller.has_parameter("switch"):
            raise RegressError(f"{name}: the bag holds its switch to stage {stage} at t = "
                               f"{t_ns / NS:.6f} s; its experiment here has no switches")
        result = controller.set_parameters([Parameter("switch", value=f"{stage}@{t_ns / NS!r}")])
        if not result[0].successful:
            raise RegressError(f"{name}: the bag's switch to stage {stage} at t = "
                               f"{t_ns / NS:.6f} s: {result[0].reason}")


def _wait_for_node(node: Node, executor: Any, name: str, timeout_s: float) -> None:
    deadline = time.monotonic() + timeout_s
    while time.monotonic() < deadline:
        if name in {n for n, _ in node.get_node_names_and_namespaces()}:
            return
        executor.spin_once(timeout_sec=0.1)
    raise RegressError(f"no control scheme or running node named '{name}' (schemes: "
                       f"{', '.join(_known_schemes())}; no such node in the ROS graph on "
                       f"ROS_DOMAIN_ID={os.environ.get('ROS_DOMAIN_ID', '0')} after "
                       f"{timeout_s:g} s)")


def main(args: argparse.Namespace) -> int:
    """``pkm regress`` handler: 0 if every command is bitwise identical, else 1."""
    if not args.timeout > 0.0:
        raise RegressError(f"--timeout: must be > 0, got {args.timeout}")
    bag = Path(args.bag)
    result = regress(bag, args.controller, args.experiment, args.timeout)
    comparison = result.comparison
    line = comparison.summary(_command_unit(bag))
    if result.unanswered and comparison.ok:
        line = f"differs: {result.unanswered} recorded commands were never produced"
    print(line)
    return 0 if comparison.ok and not result.unanswered else 1


def _command_unit(bag: Path) -> str:
    """" N", " N*m", " V" or " N or N*m": the unit of the bag's robot's commands."""
    robot = custom_data(bag).get(ROBOT, "")
    try:
        units = sorted(set(load_robot(robot).command_units)) if robot else []
    except PkmError:
        return ""
    return (" " + " or ".join(units)) if units else ""
