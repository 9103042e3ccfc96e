# Seed 003 Test 2 (section 3): an ellipse through the spherical workpiece (the obstruction), impedance control
# (eq 9-11) with the inner motion loop of Test 1, force sensor on the table. The contact hold at hold_angle_rad
# (5 s > 5 D/P = 3.9 s of the slowest axis, z) gives the steady force/deviation ratio beside the seed's
# max-force/max-deviation one.
name: h4_ellipse_impedance
robot: h4_workpiece
controller:
  scheme: impedance
  gains: h4_impedance
trajectory:
  type: ellipse
  # Proposed (the seed gives no ellipse, obstacle or feed): the tool-tip centre runs 112 mm above the table axis,
  # 11 mm below the top of the contact surface (R + r_t = 153 mm about the sphere centre), so the surface lifts
  # it by up to about 11 mm (seed: 7 mm); the start (phi = 0) is 3.4 mm outside.
  centre_m: [0.0, 0.01, 0.112]
  semi_axes_m: [0.07, 0.035]
  sphere_centre_m: [0.0, 0.0, -0.027554]     # the workpiece sphere (h4_workpiece.yaml): the tool stays normal to it
  sphere_radius_m: 0.150
  feed_m_s: 0.0273273                        # proposed: Test 1's feed (seed 003 section 2)
  ramp_s: 0.5
  revolutions: 1.0
  start_angle_rad: 0.0
  hold_angle_rad: 3.9269908170               # 225 deg: contact normal about (-0.33, -0.10, 0.94), all three axes loaded
  hold_s: 5.0
  start_time_s: 0.2
rate_hz: 1000.0                              # proposed: 1 kHz (notes 4.3)
duration_s: 19.5
command_delay_steps: 0
timing: lockstep
metrics:
  kind: contact
  contact_wrench: contact0                   # truth columns contact0_fx, _fy, _fz: force on the tool, world axes
  contact_threshold_n: 0.5                   # |f| above which the tool counts as in contact
  steady_settle_s: 3.9                       # steady window: the hold after 5 D/P of z (12 / 15.42 s)
paper:
  source: "seed 003 section 3, experimental (Fig. 12-13)"
  max_deviation_w_mm: {xw: 7.5, yw: 3.5, zw: 7.0}
  max_force_w_n: {xw: 50.0, yw: 30.0, zw: 140.0}
  ratio_motion_n_per_mm: {xw: 6.6, yw: 8.6, zw: 20.0}   # printed as "N/m"; the numbers are N/mm (notes 4.3)
  max_error_orientation_deg: 0.17
  max_error_table_deg: 0.21
