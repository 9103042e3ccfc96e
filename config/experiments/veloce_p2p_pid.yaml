# Seed 004 section 4.1: VELOCE pick-and-place sequence, joint PID (eq 6), nominal scenario (no payload).
name: veloce_p2p_pid
robot: veloce
controller:
  scheme: pid
  gains: veloce_pid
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
paper:                           # seed 004 Table 2 (numerical simulation, MATLAB/Simulink)
  source: "seed 004 Table 2, simulation"
  rmse_t_cm: 0.0078
  rmse_r_deg: 0.0983
  improvement_on_pd_pct: {rmse_t_cm: 17.02, rmse_r_deg: 24.90}
