# Seed 002 section 5 on ARROW: one finishing stroke of the pyramid program (config/gcode/arrow_pyramid_pass.nc)
# tracked by PIDFF (eq 35-46) with the regularisation of section 3.2, one controller per part of ARROW as eq 46
# says: the parallel module's six sliders and the turntable's two motors, each with its Table 2 gains. The plant
# has the assembly offsets of config/robots/arrow.yaml against the controllers' nominal geometry.
name: arrow_pyramid_pidff_pass
robot: arrow
controllers:
  - {name: module_controller, scheme: pidff, gains: arrow_pidff_module, actuators: [q1, q2, q3, q4, q5, q6]}
  - {name: turntable_controller, scheme: pidff, gains: arrow_pidff_turntable, actuators: [qT1, qT2]}
trajectory:
  type: gcode
  file: gcode/arrow_pyramid_pass.nc     # relative to config/; `pkm run ... --gcode FILE` swaps it
  axes: {X: x, Y: y, Z: z, A: roll, C: yaw}   # G-code letter -> ARROW task coordinate (roll = theta_x, yaw = theta_z)
  origin: [-0.03, 0.50, 0.03, 0.0, 0.0] # [m, m, m, rad, rad] program zero: corner of the 60 mm top square, 0.1 m in front of the table axis (y0 = 0.6 m)
  acceleration_max_m_s2: 0.1            # [m/s^2] A of eq 52: notes pkm-parameters.md 3.3 (proposed)
  jerk_max_m_s3: 1.0                    # [m/s^3] J of eq 51: notes 3.3 (proposed); t1 = A/J = 0.1 s
  rotary_length_scale_m_per_rad: 0.05   # [m/rad] rho: A and C moves count 50 mm of path per rad (assumed, the tool-tip radius scale)
  start_time_s: 0.0
rate_hz: 5000.0                  # seed 002 section 5.1: 5 kHz (Ts = 0.2 ms) for the resampling and the control
duration_s: 9.1                  # the stroke's motion ends at 8.906 s (`pkm path`); 0.19 s at rest after it
command_delay_steps: 0
timing: lockstep
metrics:
  kind: machining                # seed 002 eq 55-58 and the redundancy figures (core/metric_sets/machining.py)
paper:
  source: "seed 002 Table 3, experimental (the whole machining program on the real ARROW, laser-free: from the encoders)"
  # the machine measured its Cartesian error from its encoders (no external sensor): beside
  # our encoder-based RMSET_C / RMSER_C, not the plant-truth ones
  rmset_c_encoder_m: 7.0574e-06
  rmser_c_encoder_deg: 0.0170
  rmset_j_m: 6.8796e-06
  rmser_j_deg: 0.0240
