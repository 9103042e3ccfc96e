# h4_inverse_dynamics.yaml with the friction table 20 % too high (friction_scale 1.2): a feed-forward that is off.
scheme: inverse_dynamics
robot: h4
gains:
  kp: [8400.0, 8000.0, 8000.0, 7000.0]   # K_P on (x, y, z, pitch) [1/s^2], seed 003 section 2 (eq 8)
  kd: [90.0, 80.0, 80.0, 80.0]           # K_D [1/s], seed 003 section 2
  table_kp: 550.0                        # k_p of the table [N*m/rad], seed 003 section 2 (no unit printed; read at the table joint)
  table_kd: 4.0                          # k_D [N*m*s/rad], seed 003 section 2
  # Friction feed-forward, seed 003 section 2: t_friction1 = s1 q + c1 (q_dot > 0), t_friction2 = s2 q + c2 (q_dot < 0),
  # motors 1-4; levels [N*m], slopes [N*m/deg] as printed (q read in deg, from the encoder zero = the home pose).
  friction_positive: [0.15, 0.15, 0.15, 0.3]
  friction_negative: [0.1, 0.1, 0.1, 0.2]
  friction_slope_positive: [0.0019743, -0.00112815, -0.0022563, -0.000112815]
  friction_slope_negative: [-0.0022429, -0.00338445, 0.00112815, 0.00112815]
  friction_position_offset: 0.47055825039047505  # [rad] motor angle at the home pose (0, 0, 0.12 m, 0, 0): assumed encoder zero
  friction_velocity_band: 0.005          # [rad/s] branch blend width on q_dot_d (assumed: 2 % of the circle's motor speeds)
  friction_scale: 1.2                    # [-] both lines 20 % above the seed's
  output_limit: 30.0                     # [N*m] the drives' limit (h4.yaml)
