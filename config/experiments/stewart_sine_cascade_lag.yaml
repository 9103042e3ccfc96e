# Seed 000 section 4: eq-51 sinusoids on all six DOF at once, cascade PID + eq-50 compensator (WC).
name: stewart_sine_cascade_lag
robot: stewart
controller:
  scheme: cascade_pid_lag
  gains: stewart_cascade_pid_lag
trajectory:
  type: sinusoid
  # [m, m, m, rad, rad, rad]: surge/sway 15 mm, heave 12 mm, roll/pitch 5 deg, yaw 15 deg (eq 51)
  amplitude: [0.015, 0.015, 0.012, 0.08726646259971647, 0.08726646259971647, 0.2617993877991494]
  frequency_hz: 0.2             # [Hz] eq 51
  phase_rad: 0.0                # [rad] eq 51: all sin(2 pi 0.2 t)
  duration_s: 10.0              # [s] two periods (the seed gives no duration)
  ramp_in_s: 2.5                # [s] quintic fade-in of eq 51 over half a period: the platform starts
                                # at rest at home, and without it the reference would start at full
                                # speed (a velocity step: 3.3 A peak with the compensator, close to the
                                # 3.4 A limit). Over 2.5 s the faded reference is never faster than
                                # eq 51 itself (over 1 s it would be 44 % faster); the metrics skip
                                # the first period (5 s)
rate_hz: 10000.0                # all 18 loops at 10 kHz (the seed gives no rate)
duration_s: 10.0
command_delay_steps: 0
timing: lockstep
metrics:
  kind: amplitude
  skip_s: 5.0                   # [s] one period: evaluate the second period only
paper:                          # seed 000 Table 3 is missing from the text: only the claim
  source: "seed 000: Table 3 missing from the extracted text, no figures"
  claim: "WC (with compensator) error (eq 52) lower than NC on every DOF"
