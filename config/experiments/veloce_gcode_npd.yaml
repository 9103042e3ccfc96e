# Seed 002 section 4 (eq 47-54) on VELOCE (seed 004): a G-code contour as a natural cubic
# spline (cscvn breaks) run at constant feed with constant-jerk starts and stops, tracked by
# the nonlinear PD of seed 004 (eq 7-8). Seed 002 reports no figures for such a run.
name: veloce_gcode_npd
robot: veloce
controller:
  scheme: npd
  gains: veloce_npd
trajectory:
  type: gcode
  file: gcode/veloce_pocket_contour.nc   # relative to config/; `pkm run ... --gcode FILE` swaps it
  axes: {X: x, Y: y, Z: z, C: theta_z}  # G-code letter -> VELOCE task coordinate
  origin: [0.0, 0.0, -0.70, 0.0]        # [m, m, m, rad] pose of the program zero (P0 of seed 004's cycle)
  acceleration_max_m_s2: 2.0            # [m/s^2] A of eq 52; assumed (seed 002 gives none): 0.2 g
  jerk_max_m_s3: 50.0                   # [m/s^3] J of eq 51; assumed: 0 -> 100 mm/s in 90 ms
  rotary_length_scale_m_per_rad: 0.05   # [m/rad] rho: C moves count rho |dC| of path; assumed: the tool radius scale
  rapid_feed_m_s: 0.2                   # [m/s] G0 speed; assumed (twice the contour feed)
  start_time_s: 0.0
rate_hz: 10000.0                 # seed 004's 10 kHz (seed 002 samples at 5 kHz)
duration_s: 5.6                  # the program's motion ends at 5.384 s (`pkm path`); 0.216 s at rest after it
command_delay_steps: 0
timing: lockstep
metrics:
  kind: rmse                     # seed 004 eq 12-13 over the motion
paper:
  source: "none: seed 002 section 4 reports no run of a G-code program"
