"""The in-place CDR writers against two independent serializers.

Bit for bit against rosbags' CDR serializer (which zeroes alignment padding, as ours does:
rclpy's serialize_message leaves padding bytes uninitialised, so its bytes are not
reproducible), and field for field through rclpy's deserializer (what a subscriber gets).
"""

from __future__ import annotations

import numpy as np
import pytest
from numpy.testing import assert_allclose
from rosbags.typesys import Stores, get_typestore

from pkm_interfaces_py import cdr, task_pose

serialization = pytest.importorskip("rclpy.serialization")
from geometry_msgs.msg import PoseStamped, TwistStamped, WrenchStamped  # noqa: E402
from rosgraph_msgs.msg import Clock  # noqa: E402
from sensor_msgs.msg import JointState  # noqa: E402

RNG = np.random.default_rng(7)
STAMPS_NS = (0, 1, 999_999_999, 1_000_000_000, 123_456_789_012)
STORE = get_typestore(Stores.ROS2_JAZZY)
T = STORE.types


def _header(t_ns: int, frame_id: str):
    sec, nanosec = divmod(t_ns, 1_000_000_000)
    return T["std_msgs/msg/Header"](stamp=T["builtin_interfaces/msg/Time"](sec=sec,
                                                                          nanosec=nanosec),
                                    frame_id=frame_id)


def _rosbags_bytes(msg, msgtype: str) -> bytes:
    return bytes(STORE.serialize_cdr(msg, msgtype))


@pytest.mark.parametrize("names, lengths, frame_id", [
    (("d1", "d3"), (2, 0, 0), ""),
    (("d1", "d3"), (2, 2, 2), ""),
    (("q1", "q2", "q3", "q4"), (0, 0, 4), ""),
    (("leg_1", "leg_2", "leg_3", "leg_4", "leg_5", "leg_6"), (6, 6, 0), "base"),
    (("phi_hat_MTP", "phi_hat_MUTP", "phi_hat_Ms", "x"), (4, 0, 0), "abc"),
    ((), (0, 0, 0), ""),
])
def test_joint_state_matches_both_serializers(names, lengths, frame_id):
    """A JointState written in place equals rosbags' bytes and decodes in rclpy to the values
    written, for any stamp, name lengths (padding), field lengths (also empty) and frame id."""
    writer = cdr.JointStateCdr(names, *lengths, frame_id=frame_id)
    for t_ns in STAMPS_NS:
        values = [RNG.normal(size=n) for n in lengths]
        data = writer.serialize(t_ns, *values)
        reference = T["sensor_msgs/msg/JointState"](
            header=_header(t_ns, frame_id), name=list(names), position=values[0],
            velocity=values[1], effort=values[2])
        assert data == _rosbags_bytes(reference, "sensor_msgs/msg/JointState")
        msg = serialization.deserialize_message(data, JointState)
        assert (msg.header.stamp.sec * 1_000_000_000 + msg.header.stamp.nanosec) == t_ns
        assert (msg.header.frame_id, list(msg.name)) == (frame_id, list(names))
        for field, expected in zip((msg.position, msg.velocity, msg.effort), values):
            assert_allclose(np.asarray(field), expected, rtol=0, atol=0)


def test_joint_state_keeps_fields_not_given():
    """Fields not passed keep their last values, as the message-filling writers did."""
    writer = cdr.JointStateCdr(("a", "b"), 2, 2)
    writer.serialize(5, position=np.array([1.0, 2.0]), velocity=np.array([3.0, 4.0]))
    msg = serialization.deserialize_message(writer.serialize(6, position=np.array([7.0, 8.0])),
                                            JointState)
    assert_allclose(msg.velocity, [3.0, 4.0], rtol=0, atol=0)
    assert (msg.header.stamp.sec, msg.header.stamp.nanosec) == (0, 6)


@pytest.mark.parametrize("task_names", [("x", "y"), ("x", "y", "z", "roll", "pitch", "yaw"),
                                        ("x", "y", "z", "theta_z")])
def test_pose_and_twist_match_both_serializers(task_names):
    """PoseStamped and TwistStamped of any task-coordinate set equal rosbags' bytes and decode
    in rclpy to the task pose's position/quaternion and the rates in their slots."""
    pose_writer = cdr.PoseStampedCdr(task_names, "base")
    twist_writer = cdr.TwistStampedCdr(task_names, "base")
    point, quat, vector = (T[f"geometry_msgs/msg/{n}"] for n in ("Point", "Quaternion",
                                                                  "Vector3"))
    for t_ns in STAMPS_NS:
        X, X_dot = RNG.normal(size=len(task_names)), RNG.normal(size=len(task_names))
        (px, py, pz), (qx, qy, qz, qw) = task_pose.task_to_position_quaternion(task_names, X)
        pose = T["geometry_msgs/msg/PoseStamped"](
            header=_header(t_ns, "base"), pose=T["geometry_msgs/msg/Pose"](
                position=point(x=px, y=py, z=pz), orientation=quat(x=qx, y=qy, z=qz, w=qw)))
        data = pose_writer.serialize(t_ns, X)
        assert data == _rosbags_bytes(pose, "geometry_msgs/msg/PoseStamped")
        decoded = serialization.deserialize_message(data, PoseStamped).pose.orientation
        assert_allclose([decoded.x, decoded.y, decoded.z, decoded.w], [qx, qy, qz, qw],
                        rtol=0, atol=0)
        rates = dict(zip(["yaw" if n == "theta_z" else n for n in task_names], X_dot))
        lin = [float(rates.get(a, 0.0)) for a in ("x", "y", "z")]
        ang = [float(rates.get(a, 0.0)) for a in ("roll", "pitch", "yaw")]
        twist = T["geometry_msgs/msg/TwistStamped"](
            header=_header(t_ns, "base"), twist=T["geometry_msgs/msg/Twist"](
                linear=vector(*lin), angular=vector(*ang)))
        data = twist_writer.serialize(t_ns, X_dot)
        assert data == _rosbags_bytes(twist, "geometry_msgs/msg/TwistStamped")
        decoded = serialization.deserialize_message(data, TwistStamped).twist.angular
        assert_allclose([decoded.x, decoded.y, decoded.z], ang, rtol=0, atol=0)


@pytest.mark.parametrize("frame_id", ["table", "a_longer_sensor_frame"])
def test_wrench_matches_both_serializers(frame_id):
    """A WrenchStamped written in place equals rosbags' bytes (whatever the frame name's
    padding) and decodes in rclpy to its force, torque and frame."""
    writer = cdr.WrenchStampedCdr(frame_id)
    vector = T["geometry_msgs/msg/Vector3"]
    for t_ns in STAMPS_NS:
        wrench = RNG.normal(size=6)
        expected = T["geometry_msgs/msg/WrenchStamped"](
            header=_header(t_ns, frame_id), wrench=T["geometry_msgs/msg/Wrench"](
                force=vector(*wrench[:3]), torque=vector(*wrench[3:])))
        data = writer.serialize(t_ns, wrench)
        assert data == _rosbags_bytes(expected, "geometry_msgs/msg/WrenchStamped")
        msg = serialization.deserialize_message(data, WrenchStamped)
        assert msg.header.frame_id == frame_id
        assert_allclose([msg.wrench.force.x, msg.wrench.force.y, msg.wrench.force.z,
                         msg.wrench.torque.x, msg.wrench.torque.y, msg.wrench.torque.z],
                        wrench, rtol=0, atol=0)


def test_clock_matches_both_serializers():
    """A Clock written in place equals rosbags' bytes and decodes in rclpy to its stamp."""
    writer = cdr.ClockCdr()
    for t_ns in STAMPS_NS:
        sec, nanosec = divmod(t_ns, 1_000_000_000)
        reference = T["rosgraph_msgs/msg/Clock"](
            clock=T["builtin_interfaces/msg/Time"](sec=sec, nanosec=nanosec))
        data = writer.serialize(t_ns)
        assert data == _rosbags_bytes(reference, "rosgraph_msgs/msg/Clock")
        msg = serialization.deserialize_message(data, Clock)
        assert (msg.clock.sec, msg.clock.nanosec) == (sec, nanosec)


@pytest.mark.parametrize("frame_id", ["", "1", "12", "123", "stage 1"])
def test_header_matches_both_serializers(frame_id: str):
    """A Header equals rosbags' bytes padded to 4 (as DDS delivers it) and decodes in rclpy to
    its stamp and frame id."""
    from std_msgs.msg import Header

    for t_ns in STAMPS_NS:
        data = cdr.header(t_ns, frame_id)
        expected = _rosbags_bytes(_header(t_ns, frame_id), "std_msgs/msg/Header")
        assert data == expected + bytes(-len(expected) % 4)
        msg = serialization.deserialize_message(data, Header)
        assert (msg.stamp.sec * 1_000_000_000 + msg.stamp.nanosec, msg.frame_id) == \
            (t_ns, frame_id)


def test_wrong_length_is_refused():
    """Writing a field of another length than the layout's raises instead of corrupting it."""
    writer = cdr.JointStateCdr(("a", "b"), 2)
    with pytest.raises(ValueError):
        writer.serialize(0, position=np.zeros(3))
