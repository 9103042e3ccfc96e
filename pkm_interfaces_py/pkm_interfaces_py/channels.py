"""The channel registry: every topic a run has, its message type, which fields carry what,
who fills it, and where it lands in a run's record.

One table, read by the plant node (what it publishes), the recorder (what it records), the
bag reader (how a bag becomes a RunRecord) and the core loop (how a step becomes a record
row). Adding a channel is one entry here (and, for a new kind of value, its field in
`pkm_ros.core.types` and `pkm_ros.core.record`). Plain data, no ROS import: the core may
read it.

``record`` maps a RunRecord attribute to the message field it comes from (JointState:
position / velocity / effort; JointTrajectory: positions / velocities of the chunk points;
PoseStamped: the task pose). ``value`` names the attribute the plant fills the message from:
``measurement.X`` or ``truth.X`` (`pkm_ros.core.types`). ``names`` says what the JointState's
``name`` lists: ``actuators`` or a plant attribute (``internal_force_names`` ...).
"""

from __future__ import annotations

from dataclasses import dataclass, field

from pkm_interfaces_py import topics

CONTRACT_VERSION = "2"  # 2: effort/voltage commands by name, truth channels (2026-12)


@dataclass(frozen=True)
class Channel:
    """One topic of the loop.

    Attributes:
        topic: Topic name.
        msgtype: rosbag2 type string.
        source: Who publishes it: plant, controller, trajectory or all.
        content: What it carries, for people (README, DESIGN).
        record: RunRecord attribute -> message field.
        value: For plant JointState channels: the Measurement or Truth attribute published in
            ``effort`` (``truth.motor_current``), or "" for fixed-layout channels.
        names: What the JointState names list: ``actuators`` or a plant attribute.
        optional: Present only when the robot's plant has it (e.g. motor currents).
        per_step: Published once per control step (else decimated or on events).
        stamp_offset: Byte offset of the message's stamp in its CDR (after the 4-byte
            encapsulation; a MarkerArray's first marker stamp follows the sequence length);
            -1 for a message without one (the recorder stamps it with its step).
    """

    topic: str
    msgtype: str
    source: str
    content: str
    record: dict[str, str] = field(default_factory=dict)
    value: str = ""
    names: str = "actuators"
    optional: bool = False
    per_step: bool = True
    stamp_offset: int = 4


JOINT_STATE = "sensor_msgs/msg/JointState"
WRENCH_STAMPED = "geometry_msgs/msg/WrenchStamped"
TRAJECTORY = "trajectory_msgs/msg/JointTrajectory"
FLOAT64_ARRAY = "std_msgs/msg/Float64MultiArray"
HEADER = "std_msgs/msg/Header"


def _truth_effort(topic: str, attribute: str, names: str, content: str,
                  optional: bool) -> Channel:
    """A plant truth channel whose values travel in a JointState's effort."""
    return Channel(topic, JOINT_STATE, "plant", content, {attribute: "effort"},
                   value=f"truth.{attribute}", names=names, optional=optional)


CHANNELS: tuple[Channel, ...] = (
    Channel(topics.CLOCK, "rosgraph_msgs/msg/Clock", "plant",
            "sim time, every clock_period_s", per_step=False),
    Channel(topics.ENCODER_STATE, JOINT_STATE, "plant",
            "position: quantized actuator positions [m or rad]; velocity: drive speeds where "
            "the drives measure them; effort: motor currents [A] where measured",
            {"encoder": "position"}),
    Channel(topics.command_topic("effort"), JOINT_STATE, "controller",
            "effort [N on prismatic, N*m on revolute actuators], by actuator name",
            {"command": "effort"}),
    Channel(topics.command_topic("voltage"), JOINT_STATE, "controller",
            "effort = motor voltages [V], by actuator name", {"command": "effort"}),
    Channel(topics.forward_command_topic("effort"), FLOAT64_ARRAY, "controller",
            "data = efforts in actuator order, no stamp: the answer to the last state "
            "(ros2_control forward_command_controller style)", {"command": "data"},
            stamp_offset=-1),
    Channel(topics.forward_command_topic("voltage"), FLOAT64_ARRAY, "controller",
            "data = motor voltages [V] in actuator order, no stamp", {"command": "data"},
            stamp_offset=-1),
    Channel(topics.REFERENCE_JOINT, TRAJECTORY, "trajectory",
            "stamped chunks of actuator references",
            {"reference_q": "positions", "reference_q_dot": "velocities"}, per_step=False),
    Channel(topics.REFERENCE_TASK, TRAJECTORY, "trajectory",
            "the same chunks in task coordinates", {"reference_X": "positions"},
            per_step=False),
    Channel(topics.TRUTH_POSE, "geometry_msgs/msg/PoseStamped", "plant",
            "exact platform pose (frame base)", {"truth_X": "pose"}),
    Channel(topics.TRUTH_TWIST, "geometry_msgs/msg/TwistStamped", "plant",
            "exact platform velocity"),
    Channel(topics.TRUTH_TASK, JOINT_STATE, "plant",
            "exact task coordinates by name, for tasks a pose cannot hold (H-4's alpha)",
            {"truth_X": "position"}, optional=True),
    Channel(topics.TRUTH_ACTUATORS, JOINT_STATE, "plant",
            "exact actuator position and velocity, effort applied after saturation",
            {"truth_q": "position", "truth_q_dot": "velocity", "effort": "effort"}),
    _truth_effort(topics.TRUTH_MOTOR_CURRENT, "motor_current", "motor_current_names",
                  "exact motor currents [A]", True),
    _truth_effort(topics.TRUTH_INTERNAL_FORCES, "internal_force", "internal_force_names",
                  "loop-closure forces [N], closure<i>_<axis>", False),
    _truth_effort(topics.TRUTH_ENVIRONMENT_WRENCH, "environment_wrench",
                  "environment_wrench_names", "environment wrenches [N, N*m]", True),
    _truth_effort(topics.TRUTH_SENSOR_WRENCH, "sensor_wrench", "sensor_wrench_names",
                  "exact force/torque sensor wrenches [N, N*m]", True),
    Channel(topics.CONTROLLER_STATE, JOINT_STATE, "controller",
            "scheme internals (e.g. adaptive estimates) in position",
            {"controller_state": "position"}, names="controller_state_names", optional=True),
    Channel(topics.DIAGNOSTICS, "diagnostic_msgs/msg/DiagnosticArray", "all",
            "started / done / error events, rejected commands, run summary",
            per_step=False),
    Channel(topics.MARKERS, "visualization_msgs/msg/MarkerArray", "plant",
            "links (LINE_LIST), named frames (SPHERE_LIST) and obstacles (SPHERE) in frame "
            "world, every markers_rate_hz", per_step=False, stamp_offset=8),
)

BY_TOPIC = {channel.topic: channel for channel in CHANNELS}


def stamp_offset(topic: str) -> int:
    """Where a recorded topic's messages carry their stamp (`Channel.stamp_offset`; 4 for
    the topics the registry does not list: each sensor's WrenchStamped)."""
    channel = BY_TOPIC.get(topic)
    return 4 if channel is None else channel.stamp_offset


def plant_effort_channels() -> tuple[Channel, ...]:
    """The plant's JointState channels that carry a Truth attribute in effort."""
    return tuple(c for c in CHANNELS if c.value.startswith("truth."))


def recorded_topics(command_kind: str, present: tuple[str, ...] = (),
                    force_sensors: tuple[str, ...] = (),
                    switching_controllers: tuple[str, ...] = (),
                    faults: bool = False) -> dict[str, str]:
    """topic -> type of every channel a run of a robot with ``command_kind`` commands records:
    the fixed ones, the optional ones in ``present``, the measured wrench of each sensor
    named in ``force_sensors`` (`topics.force_sensor_topic`, WrenchStamped), the switch
    events of each controller named in ``switching_controllers``
    (`topics.switch_events_topic`, Header) and, for a run with ``faults``, the injected
    faults (`topics.FAULTS`, Header)."""
    command = topics.command_topic(command_kind)
    forward = topics.forward_command_topic(command_kind)
    recorded = {c.topic: c.msgtype for c in CHANNELS
                if (c.source != "controller" or
                    c.topic in (command, forward, topics.CONTROLLER_STATE))
                and (not c.optional or c.topic in present or c.topic == topics.CONTROLLER_STATE)}
    recorded.update((topics.force_sensor_topic(name), WRENCH_STAMPED) for name in force_sensors)
    recorded.update((topics.switch_events_topic(name), HEADER) for name in switching_controllers)
    if faults:
        recorded[topics.FAULTS] = HEADER
    return recorded
