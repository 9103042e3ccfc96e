"""The plant node driven by a foreign controller with default QoS, as a user's stack would."""

from __future__ import annotations

import numpy as np
import rclpy
from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus
from rclpy.context import Context
from rclpy.experimental import EventsExecutor
from rclpy.node import Node
from rclpy.parameter import Parameter
from sensor_msgs.msg import JointState

from pkm_interfaces_py import topics
from pkm_ros.core.config import resolve
from pkm_ros.nodes.plant_node import PlantNode

EXPERIMENT = str(resolve("experiments", "planar_p2p_computed_torque"))


class RogueController(Node):
    """Answers every state with zero force, but sends NaN at step 3 and a wrong length at 5."""

    def __init__(self, context: Context) -> None:
        super().__init__("rogue", context=context)
        self.pub = self.create_publisher(JointState, topics.command_topic("force"), 10)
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
        assert plant.pipeline.rejected == 2
        assert any("NaN" in w for w in rogue.warnings)
        assert any("3 values, expected 2" in w for w in rogue.warnings)
        assert np.allclose(plant.plant.truth().actuator_effort, [0.0, 0.0])
        rogue.destroy_node()
        plant.destroy_node()
    finally:
        rclpy.try_shutdown(context=context)
