# Augmented PD (PD+) of seed 004 eq 9 for VELOCE. Gains: seed 004 Table 1 (PD/APD column).
# Model: the robot's nominal paper parameters Phi = [MTP, MUTP, Ms, Ia, ma_ra, m_load]
# = [0.6 kg, 0.25 kg, 0.6 kg, 0.03 kg m^2, 0.05 kg m, 0 kg] (split-mass lumping of config/robots/veloce.yaml,
# no payload). The plant differs by the forearm inertia (uniform bars) and by any payload it carries.
scheme: apd
robot: veloce
gains:
  kp: 4000.0          # [N*m/rad] seed 004 Table 1
  kd: 6.0             # [N*m*s/rad] seed 004 Table 1
  output_limit: 127.0 # [N*m] seed 004 section 4: TMB0140 peak torque
  # model_phi: [0.6, 0.25, 0.6, 0.03, 0.05, 0.0]   # default: the robot's nominal Phi (eq 4)
