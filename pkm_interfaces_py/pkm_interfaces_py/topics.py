"""Topic names of the control loop (absolute; remap them with ROS remapping rules)."""

from __future__ import annotations

CLOCK = "/clock"  # rosgraph_msgs/Clock, plant -> all (decimated)
ENCODER_STATE = "/pkm/encoder_state"  # sensor_msgs/JointState, plant -> controllers
REFERENCE_JOINT = "/pkm/reference/joint"  # trajectory_msgs/JointTrajectory chunks, actuator space
REFERENCE_TASK = "/pkm/reference/task"  # trajectory_msgs/JointTrajectory chunks, task names
TRUTH_POSE = "/pkm/truth/pose"  # geometry_msgs/PoseStamped, plant -> metrics, RViz
TRUTH_TWIST = "/pkm/truth/twist"  # geometry_msgs/TwistStamped
TRUTH_ACTUATORS = "/pkm/truth/actuators"  # sensor_msgs/JointState: exact q, q_dot, applied effort
# Truth channels a plant has when its parts give them: sensor_msgs/JointState, values in effort,
# one named entry each (the plant's ``*_names``).
TRUTH_MOTOR_CURRENT = "/pkm/truth/motor_current"  # [A] per actuator with electrics
TRUTH_INTERNAL_FORCES = "/pkm/truth/internal_forces"  # [N] loop-closure forces, closure<i>_<axis>
TRUTH_ENVIRONMENT_WRENCH = "/pkm/truth/environment_wrench"  # [N, N*m] <frame><i>_<fx..mz>
TRUTH_SENSOR_WRENCH = "/pkm/truth/sensor_wrench"  # [N, N*m] exact wrench, <sensor>_<fx..mz>
TRUTH_CHANNELS = (TRUTH_MOTOR_CURRENT, TRUTH_INTERNAL_FORCES, TRUTH_ENVIRONMENT_WRENCH,
                  TRUTH_SENSOR_WRENCH)
CONTROLLER_STATE = "/pkm/controller/state"  # sensor_msgs/JointState: scheme internals (estimates)
DIAGNOSTICS = "/diagnostics"  # diagnostic_msgs/DiagnosticArray, all nodes, low rate

_COMMAND = {
    "force": "/pkm/command/force",  # sensor_msgs/JointState effort [N]
    "torque": "/pkm/command/torque",  # effort [N*m]
    "voltage": "/pkm/command/voltage",  # effort [V]
}


def command_topic(command_kind: str) -> str:
    """Command topic for ``force``, ``torque`` or ``voltage`` actuators."""
    try:
        return _COMMAND[command_kind]
    except KeyError:
        raise ValueError(f"unknown command kind {command_kind!r} (expected one of "
                         f"{', '.join(_COMMAND)})") from None


def loop_topics(command_kind: str, truth_channels: tuple[str, ...] = ()) -> dict[str, str]:
    """Every topic a run records: name -> message type (rosbag2 type string), with the
    ``truth_channels`` (of TRUTH_CHANNELS) the robot's plant has."""
    return {
        CLOCK: "rosgraph_msgs/msg/Clock",
        ENCODER_STATE: "sensor_msgs/msg/JointState",
        command_topic(command_kind): "sensor_msgs/msg/JointState",
        REFERENCE_JOINT: "trajectory_msgs/msg/JointTrajectory",
        REFERENCE_TASK: "trajectory_msgs/msg/JointTrajectory",
        TRUTH_POSE: "geometry_msgs/msg/PoseStamped",
        TRUTH_TWIST: "geometry_msgs/msg/TwistStamped",
        TRUTH_ACTUATORS: "sensor_msgs/msg/JointState",
        CONTROLLER_STATE: "sensor_msgs/msg/JointState",
        DIAGNOSTICS: "diagnostic_msgs/msg/DiagnosticArray",
        **dict.fromkeys(truth_channels, "sensor_msgs/msg/JointState"),
    }


def is_run_end(name: str, message: str, level: int | bytes) -> bool:
    """Whether a /diagnostics status is the plant's end of the run: its "done" (OK) or the
    error that stopped it (ERROR); the plant's OK "started" and its warnings are not.
    ``level`` as rclpy (bytes) or rosbags (int) gives it."""
    value = level[0] if isinstance(level, bytes) else int(level)
    return name == "plant" and message != "started" and value in (0, 2)  # OK, ERROR
