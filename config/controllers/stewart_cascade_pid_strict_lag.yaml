# Cascade PID + the seed's compensator (1 + T1 s)/(1 + T2 s) of eq 50 as a strict lag (T2 > T1), the variant
# the seed's words ("lag compensator") name; stewart_cascade_pid_lag.yaml ships a phase lead (T1 > T2) instead.
# The 18 PID gains are those of stewart_cascade_pid.yaml; only T1 and T2 differ from stewart_cascade_pid_lag.yaml.
# Assumed: T1 = 0.1 s, T2 = 0.2 s, the strict-lag example of stewart_cascade_pid_lag.yaml (not in the seed).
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
  t1_s: 0.1           # [s] compensator zero at 10 rad/s: T1 < T2, a strict lag
  t2_s: 0.2           # [s] compensator pole at 5 rad/s (the example of stewart_cascade_pid_lag.yaml)
