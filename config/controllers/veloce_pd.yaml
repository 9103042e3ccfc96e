# Joint PD of seed 004 eq 5 for VELOCE. Gains: seed 004 Table 1 (PD/APD column), the same on all joints.
scheme: pd
robot: veloce
gains:
  kp: 4000.0          # [N*m/rad] seed 004 Table 1
  kd: 6.0             # [N*m*s/rad] seed 004 Table 1
  output_limit: 127.0 # [N*m] seed 004 section 4: TMB0140 peak torque (the drive clips there anyway)
