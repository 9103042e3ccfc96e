# PIDFF of seed 002 (eq 35-46) for ARROW's parallel module alone (q1-q6): the controller `module_controller`
# once an experiment can run several controllers per robot. Shared by pidff and pid_noreg (no `scheme:`).
robot: arrow
gains:
  kp: 5860796.8      # [N/m] seed 002 Table 2
  kd: 8070.24        # [N*s/m] seed 002 Table 2
  ki: 20425584.8     # [N/(m*s)] seed 002 Table 2
  k_awp: 0.00166     # [m/N] seed 002 Table 2 (per step K_I Ts K_AWP = 6.78: see pidff.py)
  output_limit: 2500.0  # [N] seed 002 section 5.1 (ILM12-060 maximum force)
  feedforward: true  # eq 46 with eq 22
