"""Conversions between numpy arrays and common_interfaces messages.

Writers fill preallocated messages in place (no per-step message construction); readers
return numpy views of the message buffers where the layout allows.
"""

from __future__ import annotations

import array
from collections.abc import Sequence

import numpy as np
from builtin_interfaces.msg import Duration, Time
from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus, KeyValue
from geometry_msgs.msg import PoseStamped, TwistStamped
from sensor_msgs.msg import JointState
from trajectory_msgs.msg import JointTrajectory, JointTrajectoryPoint

from pkm_interfaces_py.task_pose import (
    LINEAR,
    position_quaternion_to_task,
    task_to_position_quaternion,
)

NS_PER_S = 1_000_000_000



def set_stamp(stamp: Time, t_ns: int) -> None:
    """Write integer nanoseconds into a builtin_interfaces/Time in place."""
    stamp.sec, stamp.nanosec = divmod(int(t_ns), NS_PER_S)


def stamp_ns(stamp: Time | Duration) -> int:
    """Integer nanoseconds of a Time or Duration."""
    return stamp.sec * NS_PER_S + stamp.nanosec


def doubles(values: np.ndarray | Sequence[float]) -> array.array:
    """array('d') copy of ``values``: the type rclpy stores float64[] fields in."""
    return array.array("d", np.ascontiguousarray(values, dtype=float).tobytes())


def as_numpy(field: Sequence[float]) -> np.ndarray:
    """float64[] message field as a numpy array (a view when the field is an array('d'))."""
    if isinstance(field, array.array):
        return np.frombuffer(field, dtype=float) if len(field) else np.zeros(0)
    return np.asarray(field, dtype=float)


def joint_state(names: Sequence[str]) -> JointState:
    """A JointState with ``names`` set, for a writer to reuse every step."""
    msg = JointState()
    msg.name = list(names)
    return msg


def fill_joint_state(msg: JointState, t_ns: int, position: np.ndarray | None = None,
                     velocity: np.ndarray | None = None, effort: np.ndarray | None = None) -> None:
    """Stamp ``msg`` and overwrite the fields given (others keep their values)."""
    set_stamp(msg.header.stamp, t_ns)
    if position is not None:
        msg.position = doubles(position)
    if velocity is not None:
        msg.velocity = doubles(velocity)
    if effort is not None:
        msg.effort = doubles(effort)


def fill_pose(msg: PoseStamped, t_ns: int, task_names: Sequence[str], X: np.ndarray) -> None:
    """Platform pose from task coordinates (see task_pose for the convention)."""
    set_stamp(msg.header.stamp, t_ns)
    (px, py, pz), (qx, qy, qz, qw) = task_to_position_quaternion(task_names, X)
    p, o = msg.pose.position, msg.pose.orientation
    p.x, p.y, p.z = px, py, pz
    o.x, o.y, o.z, o.w = qx, qy, qz, qw


def pose_to_task(msg: PoseStamped, task_names: Sequence[str]) -> np.ndarray:
    """Task coordinates of a PoseStamped (rclpy or rosbags message)."""
    p, o = msg.pose.position, msg.pose.orientation
    return position_quaternion_to_task(task_names, (p.x, p.y, p.z), (o.x, o.y, o.z, o.w))


def fill_twist(msg: TwistStamped, t_ns: int, task_names: Sequence[str], X_dot: np.ndarray) -> None:
    """Platform twist from task velocities (rates of roll/pitch/yaw placed as angular x/y/z)."""
    set_stamp(msg.header.stamp, t_ns)
    values = dict(zip(task_names, (float(v) for v in X_dot)))
    lin, ang = msg.twist.linear, msg.twist.angular
    lin.x, lin.y, lin.z = (values.get(axis, 0.0) for axis in LINEAR)
    ang.x, ang.y = values.get("roll", 0.0), values.get("pitch", 0.0)
    ang.z = values.get("yaw", values.get("theta_z", 0.0))


def trajectory_chunk(names: Sequence[str], t0_ns: int, period_ns: int, positions: np.ndarray,
                     velocities: np.ndarray, accelerations: np.ndarray) -> JointTrajectory:
    """A stamped chunk: header.stamp = t0, point i at t0 + i * period (time_from_start)."""
    msg = JointTrajectory()
    set_stamp(msg.header.stamp, t0_ns)
    msg.joint_names = list(names)
    points = []
    for i in range(positions.shape[0]):
        point = JointTrajectoryPoint()
        point.positions = doubles(positions[i])
        point.velocities = doubles(velocities[i])
        point.accelerations = doubles(accelerations[i])
        point.time_from_start.sec, point.time_from_start.nanosec = divmod(i * period_ns, NS_PER_S)
        points.append(point)
    msg.points = points
    return msg


def chunk_points(msg: JointTrajectory) -> list[tuple[int, np.ndarray, np.ndarray, np.ndarray]]:
    """(stamp_ns, positions, velocities, accelerations) of every point of a chunk."""
    t0 = stamp_ns(msg.header.stamp)
    return [(t0 + stamp_ns(p.time_from_start), as_numpy(p.positions), as_numpy(p.velocities),
             as_numpy(p.accelerations)) for p in msg.points]


def diagnostic(node_name: str, level: bytes, message: str,
               values: dict[str, str] | None = None, t_ns: int = 0) -> DiagnosticArray:
    """A one-status DiagnosticArray (level: DiagnosticStatus.OK / WARN / ERROR)."""
    msg = DiagnosticArray()
    set_stamp(msg.header.stamp, t_ns)
    status = DiagnosticStatus()
    status.level = level
    status.name = node_name
    status.message = message
    status.values = [KeyValue(key=k, value=str(v)) for k, v in (values or {}).items()]
    msg.status = [status]
    return msg
