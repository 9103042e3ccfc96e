# ARROW redundant 5-DOF machining PKM of seed 002 (Saied, Chemori, Michelin, El Rafei, Francis, Pierrot; LIRMM).
# Every physical value: {value, unit (SI), source}. The seed gives Table 1 (masses, lengths, inertias), the actuators
# and the workspace (eq 25) but no joint coordinates: the geometry is the self-consistent set proposed in shared notes
# pkm-parameters.md section 3.3 (checked there over 875 poses: eq 7 solvable, assembly order eq 2, no singularity).
name: arrow
model: arrow
description: >
  Six ETEL ILM12-060 linear motors, two per rail on three horizontal rails in the wall plane y = 0 (z = +Lz, 0, -Lz);
  simple arms I, II, V, VI (L_s) and parallelograms III, IV (L_p) with spherical joints on the sliders and revolute
  joints at the platform (B_i horizontal axis, D_i vertical axis). The platform moves in x, y, z, theta_z; the
  turntable, driven by two ETEL TMB0140 motors on one axis parallel to x through (0, y0, 0), adds theta_x.
parameters:
  rail_spacing:       {value: 0.35,  unit: m, source: "proposed: notes 3.3 (Lz; z of rails 1 and 3 = +-Lz, rail 2 at z = 0); eq 1 needs Lz > a"}
  rail_y:             {value: 0.0,   unit: m, source: "proposed: notes 3.3 (all rails in the wall plane y_i = 0)"}
  simple_point:       {value: 0.15,  unit: m, source: "proposed: notes 3.3 (a: PD_1,2 = (0, 0, +a), PD_5,6 = (0, 0, -a); D on the platform z axis, so the simple arms carry translation only)"}
  parallelogram_point: {value: 0.30, unit: m, source: "proposed: notes 3.3 (PD_3 = PD_4 = (0, -0.30, 0), on the platform y axis towards the wall: the parallelograms make theta_z, seed 002 section 2.1)"}
  r:                  {value: 0.05,  unit: m, source: "proposed: notes 3.3 (r_i = |B_i C_i|, eq 5)"}
  r_prime:            {value: 0.05,  unit: m, source: "proposed: notes 3.3 (r'_i = |C_i D_i|, eq 4)"}
  table_axis_y:       {value: 0.60,  unit: m, source: "proposed: notes 3.3 (y0: workspace centre and turntable axis, eq 25)"}
  simple_arm_length:  {value: 0.96,  unit: m, source: "seed 002 Table 1 (simple arms' length L_s)"}
  parallelogram_arm_length: {value: 0.61, unit: m, source: "seed 002 Table 1 (parallelograms' length L_p)"}
  simple_cart_mass:   {value: 11.1,  unit: kg, source: "seed 002 Table 1 (simple slider cart's mass)"}
  parallelogram_cart_mass: {value: 11.34, unit: kg, source: "seed 002 Table 1 (parallelogram slider cart's mass)"}
  simple_arm_linear_mass: {value: 1.744, unit: "kg/m", source: "seed 002 Table 1 (1.674 kg per simple arm)"}
  parallelogram_arm_linear_mass: {value: 3.488, unit: "kg/m", source: "seed 002 Table 1 (2.128 kg per parallelogram)"}
  platform_mass:      {value: 10.2,  unit: kg, source: "seed 002 Table 1 (platform with its spindle)"}
  platform_inertia:   {value: 0.414, unit: "kg*m^2", source: "seed 002 Table 1 (platform about the vertical through the TCP)"}
  platform_com_x:     {value: 0.0,   unit: m, source: "proposed: notes 3.3 (b = 0: spindle on the TCP axis; the arms' half masses at B_i give the cluster (b, b_y) = (0.009, -0.051) m)"}
  yoke_mass:          {value: 0.1,   unit: kg, source: "assumed: one B-C-D revolute yoke (0.05 + 0.05 m of light alloy); Table 1 lists none, so the paper model has none: plant truth only"}
  turntable_actuator_inertia: {value: 0.004, unit: "kg*m^2", source: "seed 002 Table 1 (TMB0140 rotor, I_act)"}
  turntable_total_inertia: {value: 1.204, unit: "kg*m^2", source: "seed 002 Table 1 (I_T = 2 I_act + I_txx, eq 23: I_txx = 1.196)"}
  gravity:            {value: 9.8,   unit: "m/s^2", source: "seed 002 eq 17 (g = (0, 0, -9.8 m/s^2, 0))"}
  slider_stroke:      {value: 1.5,   unit: m, source: "seed 002 eq 25 (-1.5 m <= q_i <= 1.5 m)"}
  y_range:            {value: 0.15,  unit: m, source: "seed 002 eq 25 (|y - y0| <= 0.15 m)"}
  z_range:            {value: 0.15,  unit: m, source: "seed 002 eq 25 (|z| <= 0.15 m)"}
  theta_z_max:        {value: 0.7853981634, unit: rad, source: "seed 002 eq 25 and section 2.1 (+-45 deg)"}
  theta_x_max:        {value: 0.7853981634, unit: rad, source: "seed 002 eq 25 (+-45 deg)"}
# The plant's assembly errors against the nominal geometry above (the controllers' model). Seed 002 section 3.2.1
# names "inaccuracies in the model geometry, measurement errors, assembly errors" as what makes the joint error leave
# the range of J_m on a redundant robot; with none, a rigid plant keeps it in C(J_m) and regularisation changes nothing.
plant_geometry_offsets:
  rail_y:       {value: [2.0e-4, -1.0e-4, 1.5e-4], unit: m, source: "proposed: rails 1-3 off the wall plane by a few 0.1 mm (a rail alignment tolerance)"}
  rail_z:       {value: [-1.0e-4, 2.0e-4, -1.5e-4], unit: m, source: "proposed: rail heights off by a few 0.1 mm"}
  arm_length:   {value: [1.0e-4, -1.0e-4, 1.0e-4, 0.0, -1.0e-4, 1.0e-4], unit: m, source: "proposed: arm lengths off by 0.1 mm (joint centre to joint centre)"}
  slider_encoder_zero: {value: [5.0e-5, -5.0e-5, 0.0, 5.0e-5, -5.0e-5, 0.0], unit: m, source: "proposed: slider encoder zeros (homing) off by 50 um"}
  turntable_encoder_zero: {value: [0.0, 3.0e-4], unit: rad, source: "proposed: the two turntable motors' index pulses one count (3.1e-4 rad) apart"}
plant:
  # One ClosedChainPlant: explicit midpoint rule (RK2), two 100 us substeps per 5 kHz period;
  # corrector critically damped at w = 5000 1/s (Kp = w^2, Kd = 2 w, w h = 0.5), as on VELOCE.
  integrator:
    max_substep_s: 1.0e-4
    baumgarte_kp: 2.5e7
    baumgarte_kd: 1.0e4
  actuators:
    - type: force_source          # ETEL ILM12-060 ironless linear motors, current loop taken as ideal
      actuators: [q1, q2, q3, q4, q5, q6]
      effort_limit: {value: 2500.0, unit: N, source: "seed 002 section 5.1 (ILM12-060, 2500 N maximum force)"}
    - type: direct_drive          # ETEL TMB0140-100-3RBS torque motors
      actuators: [qT1, qT2]
      effort_limit: {value: 127.0, unit: "N*m", source: "seed 002 section 5.1 (TMB0140, 127 N m peak torque)"}
  sensors:
    # One group per unit (linear scales in m, rotary encoders in rad): the form this robot needs from
    # core/plant/assembly.py, which today takes one encoder mapping of one unit (README "ARROW").
    encoder:
      - actuators: [q1, q2, q3, q4, q5, q6]
        resolution: {value: 1.0e-7, unit: m, source: "assumed: 0.1 um linear scales on the ILM12 axes (seed 002 gives none; a 20 um grating interpolated x200)"}
      - actuators: [qT1, qT2]
        resolution: {value: 3.1415926535897930e-04, unit: rad, source: "seed 002 section 5.1 (5000 pulses per revolution on each TMB0140), decoded x4: 2 pi / 20000; each motor quantised separately"}
  ratings:                      # seed 002 section 5.1: reported, not enforced
    - actuators: [q1, q2, q3, q4, q5, q6]
      policy: warn
      speed: {value: 15.0, unit: "m/s", source: "seed 002 section 5.1 (ETEL ILM12-060, 15 m/s)"}
    - actuators: [qT1, qT2]
      policy: warn
      speed: {value: 57.59586531581288, unit: "rad/s", source: "seed 002 section 5.1 (TMB0140-100-3RBS, 550 rpm)"}
# What the plant does once its command watchdog trips (core/plant/safe_action.py), to the end of the run.
safe_action:
  kind: hold_position
  reason: >-
    Zero force would let the 10 kg platform fall: the rails are horizontal and frictionless in the plant, so the
    arms' thrust drives the sliders along them (7 mm of fall in the first 40 ms from the pass's start pose). A
    stiff PD on every encoder position about the position
    latched at the trip, plus the paper model's gravity term at that pose (eq 22 at rest: the minimum-norm slider
    forces that carry m_P g, no internal force between the redundant sliders), holds the platform; the turntable
    needs no gravity term (eq 24: springs cancel it) and is held by its two motors' PD alone.
  watchdog_timeout: {value: 0.002, unit: s, source: "assumed: 10 periods of the 5 kHz loop (seed 002 section 5.1)"}
  gravity_compensation: true
  gains:
    - actuators: [q1, q2, q3, q4, q5, q6]
      kp: {value: 3.45e+6, unit: N/m, source: "assumed: m wn^2 with m = 35 kg (the heaviest slider's effective mass at the start pose; the plant's non-rigid actuator-space modes are 14.6-71 kg) and wn = 2 pi 50 Hz: wn = 220-487 rad/s over the modes, wn T <= 0.1 at 5 kHz (seed 002 Table 2's kp is 5.9e6)"}
      kd: {value: 2.2e+4, unit: "N*s/m", source: "assumed: 2 m wn (zeta = 1 on 35 kg; 0.70-1.55 over the modes); sampled with ZOH and the backward-difference velocity at 5 kHz the spectral radius is 0.968 < 1"}
    - actuators: [qT1, qT2]
      kp: {value: 600.0, unit: "N*m/rad", source: "assumed: the table axis (I_T = 1.204 kg*m^2, both motors: the plant's mode of 0.602 kg*m^2 per motor) at wn = sqrt(kp / 0.602) = 31.6 rad/s (5 Hz); soft, because the 3.1e-4 rad encoder steps would otherwise saturate the D term"}
      kd: {value: 38.0, unit: "N*m*s/rad", source: "assumed: 2 x 0.602 x wn, zeta = 1; one encoder step is a 1.57 rad/s velocity step at 5 kHz, which the velocity filter spreads over 2 ms"}
      velocity_filter_tau: {value: 0.002, unit: s, source: "assumed: 10 periods; the phase lag at wn is 3.6 deg, and with it the sampled loop's spectral radius is 0.995 < 1"}
