# VELOCE pick-and-place sequence, augmented PD / PD+ (eq 9), with a 1 kg payload on the tool that the controller's
# model does not know (nominal m_load = 0): seed 004 section 1 motivates adaptation by time-varying
# parameters such as the payload mass; the seed reports no payload run (Table 2 is payload-free).
name: veloce_p2p_apd_payload
robot: veloce_payload_1kg
controller:
  scheme: apd
  gains: veloce_apd
trajectory:
  type: p2p_quintic
  interpolation: task            # straight Cartesian moves; eq 12-13 compare poses in task space
  # Proposed pick-and-place cycle (shared notes pkm-parameters.md 5.3; the seed gives none):
  # P0 = (0, 0, -0.70, 0), P1 = (0.1, 0.1, -0.65, +30 deg), P2 = (-0.1, 0.1, -0.75, -30 deg),
  # P3 = (-0.1, -0.1, -0.65, +30 deg), P4 = (0.1, -0.1, -0.75, -30 deg); 12 moves 0-1-2-3-4-0-2-4-1-3-0-1-0.
  waypoints:                     # [m, m, m, rad] (x, y, z, theta_z)
    - [0.0, 0.0, -0.70, 0.0]
    - [0.1, 0.1, -0.65, 0.5235987756]
    - [-0.1, 0.1, -0.75, -0.5235987756]
    - [-0.1, -0.1, -0.65, 0.5235987756]
    - [0.1, -0.1, -0.75, -0.5235987756]
    - [0.0, 0.0, -0.70, 0.0]
    - [-0.1, 0.1, -0.75, -0.5235987756]
    - [0.1, -0.1, -0.75, -0.5235987756]
    - [0.1, 0.1, -0.65, 0.5235987756]
    - [-0.1, -0.1, -0.65, 0.5235987756]
    - [0.0, 0.0, -0.70, 0.0]
    - [0.1, 0.1, -0.65, 0.5235987756]
    - [0.0, 0.0, -0.70, 0.0]
  segment_duration_s: 0.5        # seed 004 section 4.1: T = 0.5 s per point-to-point motion
rate_hz: 10000.0                 # seed 004 section 4: Ts = 0.1 ms (Simulink fixed step, xPC Target at 10 kHz)
duration_s: 6.0                  # 12 moves of 0.5 s (seed Fig. 3 shows t = 4-6 s)
command_delay_steps: 0
timing: lockstep
metrics:
  kind: rmse                     # seed 004 eq 12-13 over the whole trajectory
paper:                        # the seed has no payload experiment
  source: "none: the seed has no payload experiment"
