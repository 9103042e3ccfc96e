# Seed 003 Test 1 with the friction table 20 % too high (config/controllers/h4_inverse_dynamics_wrong_table.yaml).
extends: h4_sphere_circle_id
name: h4_sphere_circle_id_wrong_table
controller:
  gains: h4_inverse_dynamics_wrong_table
paper:
  inherit: true
  source: "seed 003 section 2, experimental, with the seed's table (not this variant)"
