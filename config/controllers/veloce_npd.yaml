# Nonlinear PD of seed 004 eq 7-8 for VELOCE. Gains: seed 004 Table 1 (NPD column), the same on all joints.
scheme: npd
robot: veloce
gains:
  kp: 2800.0          # [N*m/rad^alpha1] seed 004 Table 1
  alpha1: 0.5         # [-] seed 004 Table 1 (in [0.5, 1], section 3.3)
  delta1: 0.0062      # [rad] seed 004 Table 1 (the position gain saturates at kp delta1^-0.5 = 35.6e3 N*m/rad)
  kd: 10.0            # [N*m*s^1.5/rad^1.5] seed 004 Table 1
  alpha2: 1.5         # [-] seed 004 Table 1 (in [1, 1.5], section 3.3)
  delta2: 2.4131      # [rad/s] seed 004 Table 1 (the rate gain is at least kd delta2^0.5 = 15.5 N*m*s/rad)
  output_limit: 127.0 # [N*m] seed 004 section 4: TMB0140 peak torque
