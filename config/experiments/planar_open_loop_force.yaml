# Open-loop identification run of the seed 001 planar stage (issue 9; not from a seed): constant
# forces (1.0, -0.5) N on (d1, d3) from rest at mid-stroke, no feedback, 50 ms at 2 kHz, the
# plant's truth (actuator positions, velocities, applied forces, platform pose) recorded.
name: planar_open_loop_force
robot: planar2dof
controller:
  scheme: open_loop
  gains: planar2dof_open_loop
trajectory:
  type: hold                    # open_loop reads no reference: the pose only sets the start at rest
  # [m] G = FK(d1, d3) of the mid-stroke actuators (79.5, 139.5) mm (strokes d1 59.5-99.5 mm,
  # d3 119.5-159.5 mm, config/robots/planar2dof.yaml), by load_robot("planar2dof").fk:
  # x = (d1 + d3)/2 = 109.5 mm, y = dy + sqrt(l^2 - ((d3 - d1)/2)^2) = 10 + sqrt(70^2 - 30^2) mm
  pose: [0.1095, 0.0732455532033676]
rate_hz: 2000.0                 # seed 001 section V: DSP sampling at 2 kHz
duration_s: 0.050
command_delay_steps: 0
timing: lockstep
metrics:
  kind: open_loop
paper:
  source: "none: an identification run, not from a seed"
