"""A foreign controller for pkm, written from the README's "Bring your own controller" alone.

A joint PD for the planar stage (``planar2dof``: actuators d1, d3, forces in N), with every
QoS left at rclpy's default (reliable, volatile, depth 10). Run it, then the graph that waits
for it::

    python examples/pd_controller.py --ros-args -r __node:=my_pd &
    pkm run planar_p2p_pid --external-controller my_pd --bag runs/my_pd/bag

With ``--forward`` it publishes as a ros2_control forward_command_controller takes commands
instead: std_msgs/Float64MultiArray on /pkm/effort_controller/commands, no stamp, in the
actuator order of the encoder state. It exits when the plant reports the end of the run on
/diagnostics.
"""

from __future__ import annotations

import sys

import rclpy
from diagnostic_msgs.msg import DiagnosticArray
from rclpy.duration import Duration
from rclpy.executors import ExternalShutdownException
from rclpy.node import Node
from rclpy.qos import LivelinessPolicy, QoSProfile
from rclpy.utilities import remove_ros_args
from sensor_msgs.msg import JointState
from std_msgs.msg import Empty, Float64MultiArray
from trajectory_msgs.msg import JointTrajectory

KP = 5.0e4  # [N/m]
KD = 400.0  # [N s/m]
FORCE_LIMIT_N = 40.0  # [N] the planar stage's motor force limit


def stamp_ns(stamp) -> int:
    """A builtin_interfaces/Time as integer nanoseconds."""
    return stamp.sec * 1_000_000_000 + stamp.nanosec


class PdController(Node):
    """Answers every encoder state with the command of the same stamp."""

    def __init__(self, forward: bool = False) -> None:
        super().__init__("my_pd")
        self.forward = forward
        self.reference: dict[int, dict[str, tuple[float, float]]] = {}  # stamp -> name -> (q, v)
        self.waiting: list[JointState] = []  # states whose reference has not arrived yet
        self.previous: dict[str, tuple[int, float]] = {}  # name -> (stamp, position)
        self.finished = False
        self.commands = self.create_publisher(
            *((Float64MultiArray, "/pkm/effort_controller/commands") if forward else
              (JointState, "/pkm/command/effort")), 10)
        self.create_subscription(JointState, "/pkm/encoder_state", self.on_state, 10)
        self.create_subscription(JointTrajectory, "/pkm/reference/joint", self.on_reference, 10)
        self.create_subscription(DiagnosticArray, "/diagnostics", self.on_diagnostics, 10)
        # optional: announce liveliness, so that the plant ends the run within 2 s if we die
        self.alive = self.create_publisher(Empty, f"/pkm/alive/{self.get_name()}", QoSProfile(
            depth=1, liveliness=LivelinessPolicy.AUTOMATIC,
            liveliness_lease_duration=Duration(seconds=1.5)))

    def on_reference(self, chunk: JointTrajectory) -> None:
        """Keep every point by its absolute stamp (chunk stamp + time_from_start)."""
        t0 = stamp_ns(chunk.header.stamp)
        for point in chunk.points:
            t = t0 + stamp_ns(point.time_from_start)
            self.reference[t] = {name: (point.positions[i], point.velocities[i])
                                 for i, name in enumerate(chunk.joint_names)}
        waiting, self.waiting = self.waiting, []
        for state in waiting:
            self.on_state(state)

    def on_state(self, state: JointState) -> None:
        """PD on the reference of the state's stamp; velocity by finite difference."""
        t = stamp_ns(state.header.stamp)
        reference = self.reference.pop(t, None)
        if reference is None:
            self.waiting.append(state)
            return
        command = JointState()
        command.header.stamp = state.header.stamp
        command.name = list(state.name)
        for name, q in zip(state.name, state.position, strict=True):
            t_prev, q_prev = self.previous.get(name, (t, q))
            v = (q - q_prev) / ((t - t_prev) * 1e-9) if t > t_prev else 0.0
            self.previous[name] = (t, q)
            q_ref, v_ref = reference[name]
            u = KP * (q_ref - q) + KD * (v_ref - v)
            command.effort.append(max(-FORCE_LIMIT_N, min(FORCE_LIMIT_N, u)))
        self.commands.publish(Float64MultiArray(data=command.effort) if self.forward else
                              command)

    def on_diagnostics(self, msg: DiagnosticArray) -> None:
        """The plant's OK "done" or its ERROR ends the run."""
        for status in msg.status:
            if status.name == "plant" and status.message != "started" and \
                    status.level in (b"\x00", b"\x02"):
                self.finished = True


def main(args: list[str] | None = None) -> int:
    """Spin until the plant reports the end of the run."""
    rclpy.init(args=args)
    node = PdController(forward="--forward" in remove_ros_args(args or sys.argv)[1:])
    try:
        while rclpy.ok() and not node.finished:
            rclpy.spin_once(node, timeout_sec=0.1)
    except (KeyboardInterrupt, ExternalShutdownException):
        pass
    finally:
        node.destroy_node()
        rclpy.try_shutdown()
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
