# Discrete joint PID of seed 002 eq 35 with back-calculation anti-windup (eq 45) and the paper
# model's inverse-dynamics feedforward (eq 46), for the seed 001 planar stage (which itself ran
# PID computed torque). Seed 001 gives no independent-joint gains; these are ours, designed per
# joint on the moving mass each linear motor carries (slider 0.7 kg + about half a link:
# m ~ 0.8 kg) with the feedforward cancelling the nominal dynamics:
#   kp = m wn^2, kd = 2 zeta m wn, ki = kp wn / 10, wn = 2 pi 40 Hz, zeta = 1.
scheme: pid
robot: planar2dof
gains:
  kp: 5.0e+4         # [N/m] = 0.8 kg * (2 pi 40 Hz)^2: 40 Hz bandwidth, 1/25 of the 1 kHz Nyquist rate
  ki: 1.25e+6        # [N/(m*s)] = kp * wn / 10: integral time 10/wn = 40 ms, slow against the loop
  kd: 400.0          # [N*s/m] = 2 * 1.0 * 0.8 kg * wn: critically damped, no overshoot out of the +-10 um band
  k_awp: 2.0e-5      # [m/N] = 1/kp: back-calculation tracking time equal to the integral time
  output_limit: 40.0 # [N] the motors' force limit (config/robots/planar2dof.yaml force_limit)
  feedforward: true  # eq 46: inverse dynamics of the paper model at the reference
