"""Trajectory node: streams the experiment's joint and task references ahead of the clock.

References are sampled at the control instants t_k = k*Ts and published in stamped chunks
(trajectory_msgs/JointTrajectory, point i at header.stamp + i*Ts) so the loop never waits:
the first ``lookahead_chunks`` at start, then one more whenever /clock passes a chunk.
"""

from __future__ import annotations

from typing import Any

import numpy as np
from rosgraph_msgs.msg import Clock

from pkm_interfaces_py import cdr, convert, qos, topics
from pkm_ros.core.robots import load_robot
from pkm_ros.core.trajectories import build_trajectory
from pkm_ros.nodes.common import (
    ACK_BUDGET_AFTER_LOSS_S,
    ACK_BUDGET_S,
    LoopPublisher,
    Recording,
    declare_experiment,
    die_of_kill,
    end_when_plant_gone,
    finish_with_plant,
    kill_time_ns,
    spin_node,
    wait_for_acks,
)
from pkm_ros.nodes.lifecycle import ManagedNode
from pkm_ros.nodes.parameters import at_least, declare, positive


class TrajectoryNode(ManagedNode):
    """rclpy adapter around a core ReferenceTrajectory; a managed node
    (`pkm_ros.nodes.lifecycle`) that streams only while active."""

    def __init__(self, recording: Recording | None = None, **kwargs: Any) -> None:
        self._recording = recording
        super().__init__("trajectory", **kwargs)

    def watch(self) -> None:
        """Announce liveliness; end when the plant is gone."""
        end_when_plant_gone(self, self.done)

    def configure(self) -> None:
        """Read the experiment, build the trajectory (checked against the run), create the
        reference publishers."""
        recording = self._recording
        experiment = declare_experiment(self)
        self._kill_at_ns = kill_time_ns(experiment, "trajectory")
        chunk_s = declare(self, "chunk_duration_s", 0.05, positive)
        self.lookahead_chunks = declare(self, "lookahead_chunks", 2, at_least(1))
        self.robot = load_robot(experiment.robot)
        self.trajectory = build_trajectory(experiment.trajectory, self.robot)
        self.trajectory.validate(experiment.period_s, experiment.duration_s)
        self.period_ns = experiment.period_ns
        self.chunk_steps = max(1, round(chunk_s * 1e9 / self.period_ns))
        self.total_steps = experiment.n_steps + 1
        self.next_step = 0
        self.joint_pub = LoopPublisher(self, convert.JointTrajectory, topics.REFERENCE_JOINT,
                                       qos.LOOP, recording)
        self.task_pub = LoopPublisher(self, convert.JointTrajectory, topics.REFERENCE_TASK,
                                      qos.LOOP, recording)
        self.create_subscription(Clock, topics.CLOCK, self.on_clock,
                                 qos.LATEST if experiment.timing == "realtime" else qos.LOOP)
        finish_with_plant(self, self.done)
        # Declared readers of the joint reference (controllers, a recorder): the first chunks
        # wait for them, so a VOLATILE reader (a user's node with default QoS) misses nothing.
        self.min_reference_subscribers = declare(self, "min_reference_subscribers", 0,
                                                 at_least(0))
        self._start_timer = self.create_timer(0.005, self.on_start)

    def activate(self) -> None:
        """Stream from now on (the first chunks once the readers have matched)."""
        self.on_start()

    def on_start(self) -> None:
        """Publish the first chunks once active and the declared reference readers have
        matched."""
        if self._start_timer is None or not self.active or \
                self.joint_pub.publisher.get_subscription_count() < self.min_reference_subscribers:
            return
        self.destroy_timer(self._start_timer)
        self._start_timer = None
        self.publish_until(self.lookahead_chunks * self.chunk_steps)

    def publish_until(self, step: int) -> None:
        """Publish chunks until every step below ``step`` is covered."""
        step = min(step, self.total_steps)
        while self.next_step < step:
            first = self.next_step
            count = min(self.chunk_steps, self.total_steps - first)
            samples = [self.trajectory.sample((first + i) * self.period_ns * 1e-9)
                       for i in range(count)]
            t0_ns = first * self.period_ns
            self.joint_pub.publish(cdr.trajectory_chunk(
                self.robot.actuator_names, t0_ns, self.period_ns,
                np.array([s.position for s in samples]), np.array([s.velocity for s in samples]),
                np.array([s.acceleration for s in samples])))
            self.task_pub.publish(cdr.trajectory_chunk(
                self.robot.task_names, t0_ns, self.period_ns,
                np.array([s.task_position for s in samples]),
                np.array([s.task_velocity for s in samples]),
                np.array([s.task_acceleration for s in samples])))
            self.next_step = first + count

    def on_clock(self, msg: Clock) -> None:
        """Keep ``lookahead_chunks`` chunks ahead of sim time."""
        if self._start_timer is not None or not self.active:
            return  # the declared readers have not all matched yet: on_start publishes first
        t_ns = convert.stamp_ns(msg.clock)
        if self._kill_at_ns is not None and t_ns >= self._kill_at_ns:
            die_of_kill(self.get_name(), t_ns)
        step = t_ns // self.period_ns
        self.publish_until(step + self.lookahead_chunks * self.chunk_steps)


    def finish_before_exit(self) -> None:
        """Let readers acknowledge the chunks before the process exits."""
        wait_for_acks((self.joint_pub.publisher, self.task_pub.publisher),
                      ACK_BUDGET_AFTER_LOSS_S if getattr(self, "lost_participant", None)
                      else ACK_BUDGET_S)


def main(args: list[str] | None = None) -> int:
    """Entry point of ``ros2 run pkm_ros trajectory``."""
    return spin_node(TrajectoryNode, args)


if __name__ == "__main__":
    raise SystemExit(main())
