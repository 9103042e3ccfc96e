# Cascade PID + compensator (1 + T1 s)/(1 + T2 s) on each speed reference (seed 000 eq 50).
# The 18 PID gains are exactly those of stewart_cascade_pid.yaml (the seed's WC vs NC
# comparison changes only the compensator); see that file for their tuning.
# Compensator (not in the seed), designed in the frequency domain for the 0.2 Hz trajectory
# of eq 51 on the loop L(s) = Kp1 C(s) / s (the speed loop, 100 Hz, is ideal at 0.2 Hz):
#   * high-frequency gain T1/T2 = 25, so the position loop's crossover rises from 5 to at most
#     125 rad/s, still 5x under the 628 rad/s speed loop (phase margin > 75 deg);
#   * pole at the trajectory frequency, T2 = 1 / (2 pi 0.2 Hz) = 0.8 s, zero 25x lower,
#     T1 = 20 s: at 0.2 Hz |C| = 17.7 at +43 deg, so |1 - T(j w)| falls from 24 % to ~1.4 %
#     and the closed-loop amplitude ratio from 0.970 to 0.991 (eq-52 error 3.0 % -> 0.93 %
#     on a linear one-motor model, phase lag 14 deg -> 0.6 deg).
# With T1 > T2 the section is a phase lead (the seed says "lag compensator" but describes the
# "removal of lag between desired and actual trajectories"). A strict lag (T2 > T1, e.g.
# T1 = 0.1 s, T2 = 0.2 s) also lowers the eq-52 error (0.2 %: it raises the closed-loop
# resonance to cancel the amplitude droop) but increases the phase lag and the tracking error
# (25.6 % of the amplitude instead of 24.4 %), so it is not used.
scheme: cascade_pid_lag
robot: stewart
gains:
  kp1: 5.0
  ki1: 0.0
  kd1: 0.0
  kp2: 0.0100
  ki2: 1.2566
  kd2: 0.0
  kp3: 1.3823
  ki3: 22619.5
  kd3: 0.0
  current_limit_a: 3.4
  voltage_limit_v: 48.0
  speed_filter_tau_s: 0.0
  t1_s: 20.0          # [s] compensator zero at 0.05 rad/s
  t2_s: 0.8           # [s] compensator pole at 1.25 rad/s (= 2 pi 0.2 Hz)
