"""The plant node driven by a foreign controller with default QoS, as a user's stack would."""

from __future__ import annotations

import time
from collections.abc import Callable

import numpy as np
import rclpy
from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus
from rclpy.context import Context
from rclpy.experimental import EventsExecutor
from rclpy.node import Node
from rclpy.parameter import Parameter
from sensor_msgs.msg import JointState
from std_msgs.msg import Float64MultiArray

from pkm_interfaces_py import topics
from pkm_ros.core.config import resolve
from pkm_ros.nodes.plant_node import PlantNode

EXPERIMENT = str(resolve("experiments", "planar_p2p_computed_torque"))


class RogueController(Node):
    """Answers every state with zero force, but sends NaN at step 3 and a wrong length at 5."""

    def __init__(self, context: Context) -> None:
        super().__init__("rogue", context=context)
        self.pub = self.create_publisher(JointState, topics.command_topic("effort"), 10)
        self.create_subscription(JointState, topics.ENCODER_STATE, self.on_state, 10)
        self.create_subscription(DiagnosticArray, topics.DIAGNOSTICS, self.on_diag, 10)
        self.warnings: list[str] = []
        self.steps = 0

    def on_state(self, msg: JointState) -> None:
        k = self.steps
        self.steps += 1
        command = JointState(header=msg.header, name=list(msg.name))
        command.effort = [float("nan"), 0.0] if k == 3 else [0.0] * (3 if k == 5 else 2)
        if k < 3:
            command.effort = [0.5, -0.5]
        self.pub.publish(command)

    def on_diag(self, msg: DiagnosticArray) -> None:
        self.warnings += [s.message for s in msg.status if s.level == DiagnosticStatus.WARN]


def test_bad_commands_are_held_and_reported(ros_domain: int) -> None:
    """NaN and wrong-length commands are rejected with a WARN; the run completes."""
    context = Context()
    rclpy.init(context=context, domain_id=ros_domain)
    try:
        plant = PlantNode(context=context, parameter_overrides=[
            Parameter("experiment", value=EXPERIMENT), Parameter("duration_s", value=0.005)])
        rogue = RogueController(context)
        executor = EventsExecutor(context=context)
        executor.add_node(plant)
        executor.add_node(rogue)
        executor.spin_until_future_complete(plant.done, timeout_sec=30.0)
        for _ in range(20):
            executor.spin_once(timeout_sec=0.05)
        assert plant.outcome is not None and plant.outcome[1] == "done"
        assert plant.rejected_commands == 2
        assert any("NaN" in w for w in rogue.warnings)
        assert any("2 names but 3 values" in w for w in rogue.warnings)
        assert np.allclose(plant.plant.truth().actuator_effort, [0.0, 0.0])
        rogue.destroy_node()
        plant.destroy_node()
    finally:
        rclpy.try_shutdown(context=context)


class NamedController(Node):
    """Answers every state for the actuators ``names`` (in that order) with ``force(name)``
    [N]; optionally adds an actuator the robot does not have, or sets one twice (on every
    step, or only on the steps ``extra_on``)."""

    def __init__(self, context: Context, node_name: str, names: list[str],
                 force: dict[str, float], extra: str = "",
                 extra_on: frozenset[int] | None = None) -> None:
        super().__init__(node_name, context=context)
        self.names, self.force, self.extra, self.extra_on = names, force, extra, extra_on
        self.pub = self.create_publisher(JointState, topics.command_topic("effort"), 10)
        self.create_subscription(JointState, topics.ENCODER_STATE, self.on_state, 10)

    def on_state(self, msg: JointState) -> None:
        step = (msg.header.stamp.sec * 10**9 + msg.header.stamp.nanosec) // 500_000  # 2 kHz
        extra = self.extra and (self.extra_on is None or step in self.extra_on)
        names = self.names + ([self.extra] if extra else [])
        command = JointState(header=msg.header, name=names)
        command.effort = [self.force.get(n, 0.0) for n in names]
        self.pub.publish(command)


def run_plant_with(ros_domain: int, controllers: list[Callable[[Context], Node]]) -> PlantNode:
    """Run 5 ms of the planar experiment with the plant and the given controller nodes."""
    context = Context()
    rclpy.init(context=context, domain_id=ros_domain)
    try:
        plant = PlantNode(context=context, parameter_overrides=[
            Parameter("experiment", value=EXPERIMENT), Parameter("duration_s", value=0.005),
            Parameter("min_state_subscribers", value=len(controllers)),
            Parameter("command_timeout_s", value=3.0)])
        nodes = [make(context) for make in controllers]
        executor = EventsExecutor(context=context)
        for node in (plant, *nodes):
            executor.add_node(node)
        executor.spin_until_future_complete(plant.done, timeout_sec=30.0)
        for node in nodes:
            node.destroy_node()
        plant.destroy_node()
        return plant
    finally:
        rclpy.try_shutdown(context=context)


FORCE = {"d1": 0.7, "d3": -0.4}


def test_a_controller_listing_its_joints_in_reverse_drives_the_right_motors(
        ros_domain: int) -> None:
    """Commands are matched by name: (d3, d1) order applies 0.7 N to d1 and -0.4 N to d3."""
    plant = run_plant_with(ros_domain, [
        lambda c: NamedController(c, "reverse", ["d3", "d1"], FORCE)])
    assert plant.outcome is not None and plant.outcome[1] == "done"
    np.testing.assert_allclose(plant.plant.truth().actuator_effort, [0.7, -0.4], rtol=0)
    assert plant.rejected_commands == 0


def test_two_controllers_each_owning_a_joint_share_the_robot(ros_domain: int) -> None:
    """Two nodes, one commanding d1 and one d3, make one command per stamp between them."""
    plant = run_plant_with(ros_domain, [
        lambda c: NamedController(c, "left", ["d1"], FORCE),
        lambda c: NamedController(c, "right", ["d3"], FORCE)])
    assert plant.outcome is not None and plant.outcome[1] == "done", plant.outcome
    assert plant.k == 10
    np.testing.assert_allclose(plant.plant.truth().actuator_effort, [0.7, -0.4], rtol=0)


def test_unknown_joint_names_are_rejected_and_held(ros_domain: int) -> None:
    """A command naming an actuator the robot does not have is rejected (reported, held at
    the last safe command) and never applied."""
    plant = run_plant_with(ros_domain, [
        lambda c: NamedController(c, "stranger", ["d1", "d3"], FORCE, extra="wrist")])
    assert plant.outcome is not None and plant.outcome[1] == "done"
    assert plant.rejected_commands == 10
    np.testing.assert_allclose(plant.plant.truth().actuator_effort, [0.0, 0.0], atol=0)


def test_one_bad_message_of_a_controller_is_rejected_not_a_second_claim(ros_domain: int) -> None:
    """A controller that names (d1, d3) and, at steps 3 and 6, (d1, d3, wrist): those two
    messages are rejected and held, and the run goes on to its end (not "claimed by two
    controllers")."""
    plant = run_plant_with(ros_domain, [
        lambda c: NamedController(c, "slip", ["d1", "d3"], FORCE, extra="wrist",
                                  extra_on=frozenset({3, 6}))])
    assert plant.outcome is not None and plant.outcome[1] == "done", plant.outcome
    assert plant.rejected_commands == 2


def test_a_joint_claimed_by_two_controllers_is_refused(ros_domain: int) -> None:
    """Two controllers that both command d1 end the run at step 0 with an error naming the
    actuator, whichever message comes first; nothing of theirs is applied."""
    plant = run_plant_with(ros_domain, [
        lambda c: NamedController(c, "first", ["d1"], FORCE),
        lambda c: NamedController(c, "second", ["d1", "d3"], {"d1": 9.0, "d3": 9.0})])
    assert plant.outcome is not None and plant.outcome[0] == b"\x02", plant.outcome
    assert "actuator d1 is claimed by two controllers" in plant.outcome[1]
    assert plant.k == 0


class ForwardController(Node):
    """Answers every state as a ros2_control forward_command_controller's client would: a
    default-QoS Float64MultiArray in actuator order, no stamp; three values at step 2 and a
    NaN at step 4."""

    def __init__(self, context: Context) -> None:
        super().__init__("forward", context=context)
        self.pub = self.create_publisher(Float64MultiArray,
                                         topics.forward_command_topic("effort"), 10)
        self.create_subscription(JointState, topics.ENCODER_STATE, self.on_state, 10)
        self.create_subscription(DiagnosticArray, topics.DIAGNOSTICS, self.on_diag, 10)
        self.steps = 0
        self.warnings: list[str] = []

    def on_state(self, msg: JointState) -> None:
        k = self.steps
        self.steps += 1
        data = {2: [0.7, -0.4, 1.0], 4: [float("nan"), -0.4]}.get(k, [0.7, -0.4])
        self.pub.publish(Float64MultiArray(data=data))

    def on_diag(self, msg: DiagnosticArray) -> None:
        self.warnings += [s.message for s in msg.status if s.level == DiagnosticStatus.WARN]


def test_forward_commands_in_actuator_order_drive_the_plant(ros_domain: int) -> None:
    """Float64MultiArray commands (d1, d3 order) drive all 10 steps; a wrong length and a NaN
    are each rejected with a WARN, the last safe command held."""
    nodes: list[ForwardController] = []

    def make(context: Context) -> ForwardController:
        nodes.append(ForwardController(context))
        return nodes[-1]

    plant = run_plant_with(ros_domain, [make])
    assert plant.outcome is not None and plant.outcome[1] == "done", plant.outcome
    assert plant.k == 10 and plant.rejected_commands == 2
    np.testing.assert_allclose(plant.plant.truth().actuator_effort, [0.7, -0.4], rtol=0)
    warnings = " | ".join(nodes[0].warnings)
    assert "2 names but 3 values" in warnings, warnings
    assert "NaN" in warnings, warnings


def test_a_plant_whose_run_ends_in_error_exits_with_status_3(ros_domain: int) -> None:
    """``python -m pkm_ros.nodes.plant_node`` with no controller stops on its command timeout
    and exits 3 (the run failed), not 0."""
    import subprocess
    import sys

    out = subprocess.run(
        [sys.executable, "-m", "pkm_ros.nodes.plant_node", "--ros-args", "-p",
         f"experiment:={EXPERIMENT}", "-p", "min_state_subscribers:=0", "-p",
         "command_timeout_s:=0.3"], capture_output=True, text=True, timeout=120)
    assert out.returncode == 3, out.stdout + out.stderr
    assert "no command for t = 0.000000 s within 0.3 s" in out.stdout + out.stderr


def test_a_plant_that_lost_a_participant_exits_without_waiting_for_readers(
        ros_domain: int) -> None:
    """A started run that ends because a participant is gone does not wait at exit for the
    diagnostics readers it had at the start: the survivors leave as soon as they read the end,
    and the lost one never comes back (it waited READERS_AT_EXIT_WAIT_S, failing the 2 s
    end-of-graph promise when the survivors were quicker than the plant)."""
    import time

    context = Context()
    rclpy.init(context=context, domain_id=ros_domain)
    try:
        plant = PlantNode(context=context, parameter_overrides=[
            Parameter("experiment", value=EXPERIMENT), Parameter("min_state_subscribers", value=0),
            Parameter("min_diagnostics_subscribers", value=1),
            Parameter("participants", value=["controller"])])
        listener = Node("listener", context=context)
        listener.create_subscription(DiagnosticArray, topics.DIAGNOSTICS, lambda _: None, 10)
        executor = EventsExecutor(context=context)
        executor.add_node(plant)
        executor.add_node(listener)
        deadline = time.monotonic() + 20.0
        while not plant.started and time.monotonic() < deadline:
            executor.spin_once(timeout_sec=0.05)
        assert plant.started
        executor.remove_node(listener)
        listener.destroy_node()
        while plant.diagnostics.publisher.get_subscription_count() and \
                time.monotonic() < deadline:
            executor.spin_once(timeout_sec=0.05)
        plant.on_gone("controller", "is gone (test)")
        start = time.monotonic()
        plant.finish_before_exit()
        assert time.monotonic() - start < 1.0
        assert plant.outcome is not None and "controller is gone" in plant.outcome[1]
        plant.destroy_node()
    finally:
        rclpy.try_shutdown(context=context)


def test_a_participant_that_announces_liveliness_is_awaited(ros_domain: int) -> None:
    """A declared participant with a publisher on its alive topic that the plant has not seen
    alive (MANUAL_BY_TOPIC liveliness, never asserted) holds step 0; one without such a
    publisher does not (it is watched through the command timeout only)."""
    import time

    from rclpy.duration import Duration
    from rclpy.qos import LivelinessPolicy, QoSProfile
    from std_msgs.msg import Empty

    started = {}
    for announces in (True, False):
        plant_context, user_context = Context(), Context()
        rclpy.init(context=plant_context, domain_id=ros_domain)
        rclpy.init(context=user_context, domain_id=ros_domain)  # its own DDS participant
        try:
            user = Node("my_ctrl", context=user_context)
            if announces:
                user.create_publisher(Empty, topics.alive_topic("my_ctrl"), QoSProfile(
                    depth=1, liveliness=LivelinessPolicy.MANUAL_BY_TOPIC,
                    liveliness_lease_duration=Duration(seconds=1.5)))
            plant = PlantNode(context=plant_context, parameter_overrides=[
                Parameter("experiment", value=EXPERIMENT), Parameter("min_state_subscribers",
                                                                     value=0),
                Parameter("participants", value=["my_ctrl"])])
            deadline = time.monotonic() + 10.0  # discovery, before the plant's first tick
            while announces and not plant.count_publishers(topics.alive_topic("my_ctrl")):
                assert time.monotonic() < deadline
                time.sleep(0.01)
            executors = [EventsExecutor(context=c) for c in (plant_context, user_context)]
            executors[0].add_node(plant)
            executors[1].add_node(user)
            deadline = time.monotonic() + 3.0
            while time.monotonic() < deadline and not plant.started:
                for executor in executors:
                    executor.spin_once(timeout_sec=0.02)
            started[announces] = plant.started
            plant.destroy_node()
            user.destroy_node()
        finally:
            rclpy.try_shutdown(context=plant_context)
            rclpy.try_shutdown(context=user_context)
    assert started == {True: False, False: True}


def test_a_plant_that_cannot_start_says_what_it_waits_for(
        ros_domain: int, monkeypatch, capfd) -> None:
    """A plant declared to wait for one state reader, with none there, does not start, and
    says so in its log at the report period (shortened to 0.2 s here): "not started after
    ... waiting for: state readers 0 of 1"; once a reader comes, nothing blocks it."""
    import pkm_ros.nodes.plant_node as plant_node

    monkeypatch.setattr(plant_node, "START_WAIT_REPORT_PERIOD_S", 0.2)
    context = Context()
    rclpy.init(context=context, domain_id=ros_domain)
    try:
        plant = PlantNode(context=context, parameter_overrides=[
            Parameter("experiment", value=EXPERIMENT), Parameter("duration_s", value=0.005),
            Parameter("min_state_subscribers", value=1)])
        executor = EventsExecutor(context=context)
        executor.add_node(plant)
        executor.spin_until_future_complete(plant.done, timeout_sec=1.0)
        assert not plant.started
        assert plant._start_blockers() == ["state readers 0 of 1"]
        reader = Node("reader", context=context)
        reader.create_subscription(JointState, topics.ENCODER_STATE, lambda msg: None, 10)
        deadline = time.monotonic() + 10.0
        while plant._start_blockers() and time.monotonic() < deadline:
            executor.spin_once(timeout_sec=0.05)
        assert plant._start_blockers() == []
        reader.destroy_node()
        plant.destroy_node()
    finally:
        rclpy.try_shutdown(context=context)
    assert "waiting for: state readers 0 of 1" in capfd.readouterr().err
