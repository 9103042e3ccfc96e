# Open-loop identification input for the seed 001 planar stage (issue 9; not from a seed): a
# constant force on each linear motor, no feedback, for identifying the plant from its truth
# record. The law of each signal is in pkm_ros/pkm_ros/core/controllers/open_loop.py. Other
# signals, per actuator: step (amplitude, step_time_s), chirp (amplitude, f0_hz, f1_hz,
# chirp_duration_s), prbs (amplitude, prbs_bit_s, prbs_seed), each around `offset`.
scheme: open_loop
robot: planar2dof
gains:
  signal: [constant, constant]  # (d1, d3): u = offset, from t = 0
  offset: [1.0, -0.5]           # [N] d1 pushed to +x, d3 to -x: the sliders close in; 1/40 and 1/80 of the 40 N force limit
