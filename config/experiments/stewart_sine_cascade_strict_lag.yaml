# Seed 000 section 4 with the compensator of eq 50 as a strict lag (T2 > T1, stewart_cascade_pid_strict_lag.yaml):
# the seed's "lag compensator" read literally, beside stewart_sine_cascade_lag's phase lead (pkm reproduce --seed 000).
name: stewart_sine_cascade_strict_lag
extends: stewart_sine_cascade_lag
controller:
  scheme: cascade_pid_lag
  gains: stewart_cascade_pid_strict_lag
paper: inherit
