"""Topic names of the control loop (absolute; remap them with ROS remapping rules)."""

from __future__ import annotations

CLOCK = "/clock"  # rosgraph_msgs/Clock, plant -> all (decimated)
ENCODER_STATE = "/pkm/encoder_state"  # sensor_msgs/JointState, plant -> controllers
REFERENCE_JOINT = "/pkm/reference/joint"  # trajectory_msgs/JointTrajectory chunks, actuator space
REFERENCE_TASK = "/pkm/reference/task"  # trajectory_msgs/JointTrajectory chunks, task names
TRUTH_POSE = "/pkm/truth/pose"  # geometry_msgs/PoseStamped, plant -> metrics, RViz
TRUTH_TWIST = "/pkm/truth/twist"  # geometry_msgs/TwistStamped
# sensor_msgs/JointState position: every task coordinate by name, when the task has one a pose
# cannot hold (e.g. the H-4's table angle alpha)
TRUTH_TASK = "/pkm/truth/task"
TRUTH_ACTUATORS = "/pkm/truth/actuators"  # sensor_msgs/JointState: exact q, q_dot, applied effort
# Truth channels a plant has when its parts give them: sensor_msgs/JointState, values in effort,
# one named entry each (the plant's ``*_names``).
TRUTH_MOTOR_CURRENT = "/pkm/truth/motor_current"  # [A] per actuator with electrics
TRUTH_INTERNAL_FORCES = "/pkm/truth/internal_forces"  # [N] loop-closure forces, closure<i>_<axis>
TRUTH_ENVIRONMENT_WRENCH = "/pkm/truth/environment_wrench"  # [N, N*m] <frame><i>_<fx..mz>
TRUTH_SENSOR_WRENCH = "/pkm/truth/sensor_wrench"  # [N, N*m] exact wrench, <sensor>_<fx..mz>
TRUTH_CHANNELS = (TRUTH_MOTOR_CURRENT, TRUTH_INTERNAL_FORCES, TRUTH_ENVIRONMENT_WRENCH,
                  TRUTH_SENSOR_WRENCH)
FORCE_SENSOR_WRENCH = "/pkm/sensors/{name}/wrench"  # geometry_msgs/WrenchStamped, measured
CONTROLLER_STATE = "/pkm/controller/state"  # sensor_msgs/JointState: scheme internals (estimates)
DIAGNOSTICS = "/diagnostics"  # diagnostic_msgs/DiagnosticArray, all nodes, low rate
# sensor_msgs/JointState, plant -> RViz, Foxglove: every joint coordinate, active and passive
# (exact, decimated: `joint_states_rate_hz`, 100 Hz by default)
JOINT_STATES = "/joint_states"
# visualization_msgs/MarkerArray, plant -> RViz, Foxglove, bags: the mechanism's links, named
# frames and obstacles in frame ``world`` (exact, decimated: `markers_rate_hz`, 30 Hz)
MARKERS = "/pkm/markers"

_COMMAND = {
    # sensor_msgs/JointState effort: N on prismatic, N*m on revolute actuators (as JointState
    # defines effort; a robot may mix them), matched to the actuators by name
    "effort": "/pkm/command/effort",
    "voltage": "/pkm/command/voltage",  # effort [V]: motor voltages
}
# Command topics of bags recorded before the effort interface (2026-12): read, never written.
LEGACY_COMMAND_TOPICS = {"effort": ("/pkm/command/force", "/pkm/command/torque")}


def force_sensor_topic(sensor_name: str) -> str:
    """Topic of one force/torque sensor's measured (tared, noisy, quantized) wrench,
    geometry_msgs/WrenchStamped in the sensor's frame (header.frame_id), plant -> controllers."""
    return FORCE_SENSOR_WRENCH.format(name=sensor_name)


def alive_topic(node_name: str) -> str:
    """The topic whose publisher (std_msgs/Empty, never written to) carries a pkm node's
    DDS liveliness: AUTOMATIC with a short lease, so the others notice within the lease
    when the node's process dies (DDS itself forgets a dead participant at the end of its
    lease, 20 s by Fast DDS's default)."""
    return f"/pkm/alive/{node_name}"


def command_topic(command_kind: str) -> str:
    """Command topic for ``effort`` or ``voltage`` actuators."""
    try:
        return _COMMAND[command_kind]
    except KeyError:
        raise ValueError(f"unknown command kind {command_kind!r} (expected one of "
                         f"{', '.join(_COMMAND)})") from None


def forward_command_topic(command_kind: str) -> str:
    """The stampless command topic for ``effort`` or ``voltage`` actuators: std_msgs/
    Float64MultiArray ``data`` in the robot's actuator order, as ros2_control's
    forward_command_controller takes them (``/<controller name>/commands``)."""
    command_topic(command_kind)  # the same kinds, the same error
    return f"/pkm/{command_kind}_controller/commands"


def switch_events_topic(controller_name: str) -> str:
    """Where a controller that switches schemes (an experiment's ``switches:``) says each
    switch as it happens: std_msgs/Header, stamp the switch step's, frame_id the index of the
    stage now in force. Recorded, and replayed as requests by ``pkm regress``."""
    return f"/pkm/{controller_name}/switches"


# Every fault a receiver injected (`pkm_ros.core.faults`): std_msgs/Header, stamp the step's,
# frame_id what was done ("drop command from controller"). Recorded when a run has faults.
FAULTS = "/pkm/faults"


def is_run_end(name: str, message: str, level: int | bytes) -> bool:
    """Whether a /diagnostics status is the plant's end of the run: its "done" (OK) or the
    error that stopped it (ERROR); the plant's OK "started" and its warnings are not.
    ``level`` as rclpy (bytes) or rosbags (int) gives it."""
    value = level[0] if isinstance(level, bytes) else int(level)
    return name == "plant" and message != "started" and value in (0, 2)  # OK, ERROR
