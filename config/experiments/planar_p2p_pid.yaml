# Seed 001 section V point-to-point move of the planar stage (70 ms, 2 kHz), driven by the seed 002
# discrete joint PID (eq 35, back-calculation anti-windup eq 45, feedforward eq 46) instead of the
# paper's PID computed torque: the second scheme on the planar robot.
name: planar_p2p_pid
robot: planar2dof
controller:
  scheme: pid
  gains: planar2dof_pid
trajectory:
  type: p2p_quintic
  interpolation: joint          # seed 001: two 5th-order actuator profiles from IK of the end points
  waypoints:                    # [m] end-effector G = (x, y)
    - [0.1095, 0.073246]
    - [0.117, 0.074372]
  segment_duration_s: 0.070
rate_hz: 2000.0                 # seed 001 section V: DSP sampling at 2 kHz
duration_s: 0.200               # 70 ms motion + 130 ms to settle and measure the end point
command_delay_steps: 0
timing: lockstep
metrics:
  settling_band_m: 1.0e-5       # seed 001 section V: +-10 um required end-point accuracy
  endpoint_window_s: 0.010      # end-point error = largest |error| over the last 10 ms
# No paper block: seed 001 Table II measures the paper's PID computed torque
# (planar_p2p_computed_torque), not this scheme, so its figures are not printed beside it.
