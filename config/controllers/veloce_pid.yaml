# Joint PID of seed 004 eq 6 for VELOCE, run by the existing pid scheme (seed 002 eq 35 discretisation:
# derivative of the error by backward difference, integral by forward Euler at Ts).
# Gains: seed 004 Table 1 (PID column), the same on all joints.
scheme: pid
robot: veloce
gains:
  kp: 4000.0          # [N*m/rad] seed 004 Table 1
  ki: 500.0           # [N*m/(rad*s)] seed 004 Table 1
  kd: 6.0             # [N*m*s/rad] seed 004 Table 1
  k_awp: 0.0          # [rad/(N*m)] seed 004 has no anti-windup (eq 6); the torque stays far below the limit
  output_limit: 127.0 # [N*m] seed 004 section 4: TMB0140 peak torque
