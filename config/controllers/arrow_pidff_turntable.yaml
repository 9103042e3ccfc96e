# PIDFF of seed 002 (eq 35-46) for ARROW's turntable alone (qT1, qT2, regularised with J_T = (1, -1)^T): the
# controller `turntable_controller` once an experiment can run several controllers per robot.
robot: arrow
gains:
  kp: 5550.0         # [N*m/rad] seed 002 Table 2
  kd: 25.9           # [N*m*s/rad] seed 002 Table 2
  ki: 7400.0         # [N*m/(rad*s)] seed 002 Table 2
  k_awp: 0.000037    # [rad/(N*m)] seed 002 Table 2
  output_limit: 127.0  # [N*m] seed 002 section 5.1 (TMB0140 peak torque)
  feedforward: true  # eq 46 with eq 24: (I_T/2, -I_T/2) theta_x_ddot_d
