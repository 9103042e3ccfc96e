# Impedance control with inner motion loop of seed 003 eq 9-11 for the H-4 (core/controllers/impedance.py).
# Inner loop: the Test 1 gains ("The gain for motion inner loop and the table is also use the same as the
# inverse dynamics control section", seed 003 section 3).
scheme: impedance
robot: h4
gains:
  kp: [8400.0, 8000.0, 8000.0, 7000.0]   # [1/s^2] seed 003 section 2
  kd: [90.0, 80.0, 80.0, 80.0]           # [1/s] seed 003 section 2
  table_kp: 550.0                        # [N*m/rad] seed 003 section 2
  table_kd: 4.0                          # [N*m*s/rad] seed 003 section 2
  friction_positive: [0.15, 0.15, 0.15, 0.3]
  friction_negative: [0.1, 0.1, 0.1, 0.2]
  friction_slope_positive: [0.0019743, -0.00112815, -0.0022563, -0.000112815]
  friction_slope_negative: [-0.0022429, -0.00338445, 0.00112815, 0.00112815]
  friction_position_offset: 0.47055825039047505
  friction_velocity_band: 0.005
  friction_scale: 1.0
  output_limit: 30.0
  # P_K, D_K of eq 9-10, seed 003 section 3, in the seed's units: N/mm and N*s/mm for x, y, z (the seed's
  # F/Delta check, 50/7.5 = 6.6 etc., only matches in N/mm: shared notes 4.3), N*mm/rad and N*mm*s/rad for the
  # fourth (unit not printed; read in the same N-mm system). Converted x1e3 (x, y, z) and x1e-3 (pitch) to SI.
  stiffness: [6.4, 8.0, 15.42, 37000.0]
  damping: [0.7, 3.6, 12.0, 9000.0]
  compensate_wrench: true                # J^T h in the inner loop's inverse dynamics
  sensor_index: 0                        # the table's sensor (h4.yaml plant.sensors.force_torque[0])
