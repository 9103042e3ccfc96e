# PID computed-torque gains for the seed 001 stage (eq 15-19). The paper gives the design rule
# (Kp = wn^2, Kd = 2 zeta wn, Ki < Kd Kp) but not wn and zeta; these are ours.
scheme: computed_torque
robot: planar2dof
gains:
  natural_frequency_rad_s: 377.0   # [rad/s] = 2 pi 60 Hz: ~1/9 of the 2 kHz Nyquist rate, so the sampled loop keeps its continuous behaviour (spectral radius 0.83)
  damping_ratio: 1.0               # [-] critically damped: no overshoot out of the +-10 um band
  ki: 4.3e+6                       # [1/s^3] = 0.1 Kd Kp: removes steady offsets while the third pole (~ -Ki/Kp = -30 rad/s) barely slows settling
