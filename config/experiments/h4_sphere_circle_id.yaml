# Seed 003 Test 1 (section 2): a circle on the spherical workpiece, tool normal to the surface, operational-space
# inverse dynamics (eq 1-8) on the H-4 with the seed's Coulomb friction feed-forward, PD on the table.
# No contact: the paper's Test 1 is motion control along the surface (the tool follows it, no force loop).
name: h4_sphere_circle_id
robot: h4
controller:
  scheme: inverse_dynamics
  gains: h4_inverse_dynamics
trajectory:
  type: sphere_circle
  # Proposed (the seed gives neither radius nor sphere, shared notes 4.3): r = 43.5 mm closes one circle in
  # 10.0 s at the seed's feed; R = 150 mm; the circle at Zw = 116 mm (seed Fig. 3), so the sphere centre sits
  # at Zw = 116 - sqrt(150^2 - 43.5^2) = -27.554 mm on the table axis normal (a spherical cap on the table).
  sphere_centre_m: [0.0, 0.0, -0.027554]
  sphere_radius_m: 0.150
  circle_radius_m: 0.0435
  standoff_m: 0.0
  feed_m_s: 0.0273273            # seed 003 section 2: 27.3273 mm/s (1639.638 mm/min)
  ramp_s: 0.5                    # proposed: rest-to-rest speed ramps (the seed does not say how it starts)
  revolutions: 1.0
  start_angle_rad: 0.0
  start_time_s: 0.2              # proposed: rest at the start pose first
rate_hz: 1000.0                  # proposed: 1 kHz sampling (notes 4.3; the seed gives none)
duration_s: 11.2                 # 0.2 s rest + 10.5 s of circle (10.0 s at the feed + one ramp) + 0.5 s
command_delay_steps: 0
timing: lockstep
metrics:
  kind: sphere_circle
paper:
  source: "seed 003 section 2 and abstract, experimental"
  max_error_w_mm: {xw: 0.4}      # "The maximum error occurs in the Xw direction is less than 0.4 mm" (upper bound)
  max_error_orientation_deg: 0.12
  max_error_table_deg: 0.15
