# Seed 003 Test 2's ellipse and obstacle under the Test 1 motion control only (inverse dynamics, no force loop):
# what the impedance buys (pkm compare h4_ellipse_impedance h4_ellipse_motion_only).
extends: h4_ellipse_impedance
name: h4_ellipse_motion_only
controller:
  scheme: inverse_dynamics
  gains: h4_inverse_dynamics
paper:
  inherit: true
  source: "seed 003 section 3, experimental, with impedance control (not this variant)"
