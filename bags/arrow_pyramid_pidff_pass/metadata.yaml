rosbag2_bagfile_information:
  compression_format: ''
  compression_mode: ''
  custom_data:
    pkm/command_publishers: module_controller,turntable_controller
    pkm/contract_version: '2'
    pkm/experiment: arrow_pyramid_pidff_pass
    pkm/experiment_yaml: |
      # Embedded by the pkm recorder from arrow_pyramid_pidff_pass, as run (overrides applied, gains inlined).
      name: arrow_pyramid_pidff_pass
      robot: arrow
      controllers:
      - name: module_controller
        scheme: pidff
        gains: {kp: 5860796.8, kd: 8070.24, ki: 20425584.8, k_awp: 0.00166, output_limit: 2500.0,
          feedforward: true}
        actuators: [q1, q2, q3, q4, q5, q6]
      - name: turntable_controller
        scheme: pidff
        gains: {kp: 5550.0, kd: 25.9, ki: 7400.0, k_awp: 3.7e-05, output_limit: 127.0, feedforward: true}
        actuators: [qT1, qT2]
      trajectory:
        type: gcode
        file: gcode/arrow_pyramid_pass.nc
        axes: {X: x, Y: y, Z: z, A: roll, C: yaw}
        origin: [-0.03, 0.5, 0.03, 0.0, 0.0]
        acceleration_max_m_s2: 0.1
        jerk_max_m_s3: 1.0
        rotary_length_scale_m_per_rad: 0.05
        start_time_s: 0.0
        program: '%

          (arrow_pyramid_pass.nc: one finishing stroke of the seed 002 pyramid, notes pkm-parameters.md
          3.3:)

          (the top edge of the 60 mm top square, from the program zero at its corner X-30
          Z+30, the experiment origin,)

          (the table first tilts to A = 30 deg towards the tool, then the tool swivels C
          0 -> -10 deg along the edge;)

          (F600 = 10 mm/s, points every 5 mm, machine coordinates in mm / deg.)

          G21 G90

          G1 A5 C0 F600

          G1 A10 C0

          G1 A15 C0

          G1 A20 C0

          G1 A25 C0

          G1 A30 C0

          G1 X5 A30 C-0.833

          G1 X10 A30 C-1.667

          G1 X15 A30 C-2.5

          G1 X20 A30 C-3.333

          G1 X25 A30 C-4.167

          G1 X30 A30 C-5

          G1 X35 A30 C-5.833

          G1 X40 A30 C-6.667

          G1 X45 A30 C-7.5

          G1 X50 A30 C-8.333

          G1 X55 A30 C-9.167

          G1 X60 A30 C-10

          %

          '
      rate_hz: 5000.0
      duration_s: 0.02
      command_delay_steps: 0
      timing: lockstep
      metrics: {kind: machining}
      paper: {source: 'seed 002 Table 3, experimental (the whole machining program on the
          real ARROW, laser-free: from the encoders)', rmset_c_encoder_m: 7.0574e-06, rmser_c_encoder_deg: 0.017,
        rmset_j_m: 6.8796e-06, rmser_j_deg: 0.024}
    pkm/robot: arrow
  duration:
    nanoseconds: 20000000
  files:
  - duration:
      nanoseconds: 20000000
    message_count: 930
    path: arrow_pyramid_pidff_pass.mcap
    starting_time:
      nanoseconds_since_epoch: 0
  message_count: 930
  relative_file_paths:
  - arrow_pyramid_pidff_pass.mcap
  ros_distro: jazzy
  starting_time:
    nanoseconds_since_epoch: 0
  storage_identifier: mcap
  topics_with_message_count:
  - message_count: 21
    topic_metadata:
      name: /clock
      offered_qos_profiles:
      - avoid_ros_namespace_conventions: false
        deadline:
          nsec: 4294967295
          sec: 2147483647
        depth: 10000
        durability: transient_local
        history: keep_last
        lifespan:
          nsec: 4294967295
          sec: 2147483647
        liveliness: system_default
        liveliness_lease_duration:
          nsec: 4294967295
          sec: 2147483647
        reliability: reliable
      serialization_format: cdr
      type: rosgraph_msgs/msg/Clock
      type_description_hash: RIHS01_692f7a66e93a3c83e71765d033b60349ba68023a8c689a79e48078bcb5c58564
  - message_count: 101
    topic_metadata:
      name: /pkm/encoder_state
      offered_qos_profiles:
      - avoid_ros_namespace_conventions: false
        deadline:
          nsec: 4294967295
          sec: 2147483647
        depth: 10000
        durability: transient_local
        history: keep_last
        lifespan:
          nsec: 4294967295
          sec: 2147483647
        liveliness: system_default
        liveliness_lease_duration:
          nsec: 4294967295
          sec: 2147483647
        reliability: reliable
      serialization_format: cdr
      type: sensor_msgs/msg/JointState
      type_description_hash: RIHS01_a13ee3a330e346c9d87b5aa18d24e11690752bd33a0350f11c5882bc9179260e
  - message_count: 200
    topic_metadata:
      name: /pkm/command/effort
      offered_qos_profiles:
      - avoid_ros_namespace_conventions: false
        deadline:
          nsec: 4294967295
          sec: 2147483647
        depth: 10000
        durability: transient_local
        history: keep_last
        lifespan:
          nsec: 4294967295
          sec: 2147483647
        liveliness: system_default
        liveliness_lease_duration:
          nsec: 4294967295
          sec: 2147483647
        reliability: reliable
      serialization_format: cdr
      type: sensor_msgs/msg/JointState
      type_description_hash: RIHS01_a13ee3a330e346c9d87b5aa18d24e11690752bd33a0350f11c5882bc9179260e
  - message_count: 0
    topic_metadata:
      name: /pkm/effort_controller/commands
      offered_qos_profiles:
      - avoid_ros_namespace_conventions: false
        deadline:
          nsec: 4294967295
          sec: 2147483647
        depth: 10000
        durability: transient_local
        history: keep_last
        lifespan:
          nsec: 4294967295
          sec: 2147483647
        liveliness: system_default
        liveliness_lease_duration:
          nsec: 4294967295
          sec: 2147483647
        reliability: reliable
      serialization_format: cdr
      type: std_msgs/msg/Float64MultiArray
      type_description_hash: RIHS01_1025ddc6b9552d191f89ef1a8d2f60f3d373e28b283d8891ddcc974e8c55397f
  - message_count: 1
    topic_metadata:
      name: /pkm/reference/joint
      offered_qos_profiles:
      - avoid_ros_namespace_conventions: false
        deadline:
          nsec: 4294967295
          sec: 2147483647
        depth: 10000
        durability: transient_local
        history: keep_last
        lifespan:
          nsec: 4294967295
          sec: 2147483647
        liveliness: system_default
        liveliness_lease_duration:
          nsec: 4294967295
          sec: 2147483647
        reliability: reliable
      serialization_format: cdr
      type: trajectory_msgs/msg/JointTrajectory
      type_description_hash: RIHS01_179b33eba59d676f6d967ac71fe35e7ca2f64b2f3928f4a018cec115e213796e
  - message_count: 1
    topic_metadata:
      name: /pkm/reference/task
      offered_qos_profiles:
      - avoid_ros_namespace_conventions: false
        deadline:
          nsec: 4294967295
          sec: 2147483647
        depth: 10000
        durability: transient_local
        history: keep_last
        lifespan:
          nsec: 4294967295
          sec: 2147483647
        liveliness: system_default
        liveliness_lease_duration:
          nsec: 4294967295
          sec: 2147483647
        reliability: reliable
      serialization_format: cdr
      type: trajectory_msgs/msg/JointTrajectory
      type_description_hash: RIHS01_179b33eba59d676f6d967ac71fe35e7ca2f64b2f3928f4a018cec115e213796e
  - message_count: 101
    topic_metadata:
      name: /pkm/truth/pose
      offered_qos_profiles:
      - avoid_ros_namespace_conventions: false
        deadline:
          nsec: 4294967295
          sec: 2147483647
        depth: 10000
        durability: transient_local
        history: keep_last
        lifespan:
          nsec: 4294967295
          sec: 2147483647
        liveliness: system_default
        liveliness_lease_duration:
          nsec: 4294967295
          sec: 2147483647
        reliability: reliable
      serialization_format: cdr
      type: geometry_msgs/msg/PoseStamped
      type_description_hash: RIHS01_10f3786d7d40fd2b54367835614bff85d4ad3b5dab62bf8bca0cc232d73b4cd8
  - message_count: 101
    topic_metadata:
      name: /pkm/truth/twist
      offered_qos_profiles:
      - avoid_ros_namespace_conventions: false
        deadline:
          nsec: 4294967295
          sec: 2147483647
        depth: 10000
        durability: transient_local
        history: keep_last
        lifespan:
          nsec: 4294967295
          sec: 2147483647
        liveliness: system_default
        liveliness_lease_duration:
          nsec: 4294967295
          sec: 2147483647
        reliability: reliable
      serialization_format: cdr
      type: geometry_msgs/msg/TwistStamped
      type_description_hash: RIHS01_5f0fcd4f81d5d06ad9b4c4c63e3ea51b82d6ae4d0558f1d475229b1121db6f64
  - message_count: 101
    topic_metadata:
      name: /pkm/truth/actuators
      offered_qos_profiles:
      - avoid_ros_namespace_conventions: false
        deadline:
          nsec: 4294967295
          sec: 2147483647
        depth: 10000
        durability: transient_local
        history: keep_last
        lifespan:
          nsec: 4294967295
          sec: 2147483647
        liveliness: system_default
        liveliness_lease_duration:
          nsec: 4294967295
          sec: 2147483647
        reliability: reliable
      serialization_format: cdr
      type: sensor_msgs/msg/JointState
      type_description_hash: RIHS01_a13ee3a330e346c9d87b5aa18d24e11690752bd33a0350f11c5882bc9179260e
  - message_count: 101
    topic_metadata:
      name: /pkm/truth/internal_forces
      offered_qos_profiles:
      - avoid_ros_namespace_conventions: false
        deadline:
          nsec: 4294967295
          sec: 2147483647
        depth: 10000
        durability: transient_local
        history: keep_last
        lifespan:
          nsec: 4294967295
          sec: 2147483647
        liveliness: system_default
        liveliness_lease_duration:
          nsec: 4294967295
          sec: 2147483647
        reliability: reliable
      serialization_format: cdr
      type: sensor_msgs/msg/JointState
      type_description_hash: RIHS01_a13ee3a330e346c9d87b5aa18d24e11690752bd33a0350f11c5882bc9179260e
  - message_count: 200
    topic_metadata:
      name: /pkm/controller/state
      offered_qos_profiles:
      - avoid_ros_namespace_conventions: false
        deadline:
          nsec: 4294967295
          sec: 2147483647
        depth: 10000
        durability: transient_local
        history: keep_last
        lifespan:
          nsec: 4294967295
          sec: 2147483647
        liveliness: system_default
        liveliness_lease_duration:
          nsec: 4294967295
          sec: 2147483647
        reliability: reliable
      serialization_format: cdr
      type: sensor_msgs/msg/JointState
      type_description_hash: RIHS01_a13ee3a330e346c9d87b5aa18d24e11690752bd33a0350f11c5882bc9179260e
  - message_count: 2
    topic_metadata:
      name: /diagnostics
      offered_qos_profiles:
      - avoid_ros_namespace_conventions: false
        deadline:
          nsec: 4294967295
          sec: 2147483647
        depth: 100
        durability: transient_local
        history: keep_last
        lifespan:
          nsec: 4294967295
          sec: 2147483647
        liveliness: system_default
        liveliness_lease_duration:
          nsec: 4294967295
          sec: 2147483647
        reliability: reliable
      serialization_format: cdr
      type: diagnostic_msgs/msg/DiagnosticArray
      type_description_hash: RIHS01_5a8a36efb05fb25070fa0fb3810290c0e6cd4862b54a8fb975a1ee8dc55a333e
  version: 9
