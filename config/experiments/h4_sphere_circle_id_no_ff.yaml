# Seed 003 Test 1 without the friction feed-forward (config/controllers/h4_inverse_dynamics_no_ff.yaml): what the
# Coulomb table buys.
extends: h4_sphere_circle_id
name: h4_sphere_circle_id_no_ff
controller:
  gains: h4_inverse_dynamics_no_ff
paper:
  inherit: true
  source: "seed 003 section 2, experimental, with the friction feed-forward (not this variant)"
