# VELOCE 4-DOF (3T-1R) parallel robot of seed 004 (Saied et al., LIRMM), nominal scenario (no payload).
# Every physical value: {value, unit (SI), source}. The seed gives the actuators, the encoders and the
# structure (section 2.1) but no geometry or masses: those are the Par4/VELOCE-class "light" set proposed
# in shared notes pkm-parameters.md section 5.3, split into bodies so that the lumped paper parameters
# Phi = [MTP, MUTP, Ms, Ia, ma_ra] = [0.6 kg, 0.25 kg, 0.6 kg, 0.03 kg m^2, 0.05 kg m] come out exactly.
name: veloce
model: veloce
description: >
  Four direct-drive motors (azimuths 45, 135, 225, 315 deg, tangential axes), rear arms, parallelogram
  forearms with ball joints; chains 1 and 3 hold the lower plate part, chains 2 and 4 the upper part;
  both parts ride on one screw whose rotation, driven by their relative z motion, is the tool angle theta_z.
parameters:
  base_radius:       {value: 0.275,  unit: m, source: "assumed: notes pkm-parameters.md 5.3 (Par4-class size); seed 004 gives no geometry"}
  rear_arm_length:   {value: 0.375,  unit: m, source: "assumed: notes 5.3; 57.6 rad/s x 0.375 m = 21 m/s of elbow speed, ample for the seed's 10 m/s"}
  forearm_length:    {value: 0.80,   unit: m, source: "assumed: notes 5.3 (Delta-like l/L = 2.1)"}
  plate_radius:      {value: 0.10,   unit: m, source: "assumed: notes 5.3 (plate attachment radius)"}
  plate_separation:  {value: 0.05,   unit: m, source: "assumed: notes 5.3 (h0, upper part above the lower one at theta = 0)"}
  separation_min:    {value: 0.02,   unit: m, source: "assumed: screw stroke h0 - 30 mm (theta >= -108 deg), keeps the parts apart"}
  separation_max:    {value: 0.08,   unit: m, source: "assumed: screw stroke h0 + 30 mm (theta <= +108 deg)"}
  screw_lead:        {value: 0.10,   unit: m, source: "assumed: notes 5.3 (0.1 m/rev, k = 0.0159 m/rad; theta = +-pi needs +-50 mm)"}
  q_min:             {value: -0.7853981634, unit: rad, source: "assumed: end stop at -45 deg (arm above horizontal); the working volume needs -6 deg"}
  q_max:             {value: 1.3962634016,  unit: rad, source: "assumed: end stop at +80 deg; the working volume needs +35 deg"}
  home_z:            {value: -0.70,  unit: m, source: "assumed: notes 5.3 waypoint P0 = (0, 0, -0.70 m, 0), centre of the working volume"}
  gravity:           {value: 9.81,   unit: "m/s^2", source: "assumed: gravity ON in model and plant. Seed 004 section 2.3 says it 'can be omitted at high speeds' but keeps G(q) in eq 3 and ma_ra in Phi, which only gravity makes identifiable"}
  lower_plate_mass:  {value: 0.25,   unit: kg, source: "assumed: lower part + tool + screw mass, so that MTP = 0.25 + 0.15 + 4 x 0.05 = 0.6 kg (notes 5.3 light set)"}
  upper_plate_mass:  {value: 0.15,   unit: kg, source: "assumed: upper part with its nut, so that MUTP = 0.15 + 2 x 0.05 = 0.25 kg (notes 5.3 light set)"}
  forearm_mass:      {value: 0.10,   unit: kg, source: "assumed: one parallelogram, two carbon bars of 50 g, 0.8 m (notes 5.3 light set: carbon arms)"}
  forearm_inertia:   {value: 0.005333333333, unit: "kg*m^2", source: "assumed: uniform bars, m l^2 / 12 about the centre across the bars (the plant's truth; the paper model's split masses amount to m l^2 / 4)"}
  rear_arm_mass:     {value: 0.1666666667, unit: kg, source: "assumed: uniform carbon rear arm, so that ma_ra = m L/2 + (m_f/2) L = 0.03125 + 0.01875 = 0.05 kg m (notes 5.3 light set)"}
  rear_arm_com:      {value: 0.1875, unit: m, source: "assumed: uniform arm, L/2"}
  rear_arm_inertia:  {value: 0.0078125, unit: "kg*m^2", source: "assumed: uniform arm about the motor axis, m L^2 / 3"}
  rotor_inertia:     {value: 0.01515625, unit: "kg*m^2", source: "assumed: TMB0140 rotor + clamp hub, so that Ia = 0.01515625 + 0.0078125 + 0.05 x 0.375^2 = 0.03 kg m^2 (notes 5.3 light set; notes give 0.004 for the bare rotor, from seed 002 Table 1)"}
  screw_inertia:     {value: 8.8656036e-5, unit: "kg*m^2", source: "assumed: screw + tool about the vertical axis, so that Ms = MUTP + I/k^2 = 0.25 + 0.35 = 0.6 kg (notes 5.3 light set)"}
  # Seed 004 section 4: "incremental optical encoders of 5000 pulses per revolution". Read as 5000 sin/cos periods
  # interpolated x4096 by the drive (12-bit interpolation): 20.48e6 counts/rev, 3.07e-7 rad/count. The seed's own
  # simulated APD/AFFPD errors (Table 2: 2.1e-5 / 1.1e-5 cm = 0.2 / 0.1 um) are ~500x below one count of a plain x4
  # decoding (3.14e-4 rad, ~0.1 mm at the plate), so its simulation resolved far below x4 counts; veloce_x4_encoder.yaml
  # is the x4 reading (20000 counts/rev) and shows what that quantization does to the comparison.
payload:
  mass:       {value: 0.0, unit: kg, source: "seed 004 section 4.1: the nominal scenario has no payload"}
  inertia_zz: {value: 0.0, unit: "kg*m^2", source: "seed 004 section 4.1: no payload"}
plant:
  # One ClosedChainPlant: explicit midpoint rule (RK2), one 100 us substep per 10 kHz period;
  # corrector critically damped at w = 5000 1/s (Kp = w^2, Kd = 2 w, w h = 0.5, |R| = 0.625).
  integrator:
    max_substep_s: 1.0e-4
    baumgarte_kp: 2.5e7
    baumgarte_kd: 1.0e4
  actuators:
    type: direct_drive          # ETEL TMB0140 torque motors, current loop taken as ideal
    effort_limit: {value: 127.0,  unit: "N*m", source: "seed 004 section 4 (ETEL TMB0140-100-3RBS peak torque)"}
  sensors:
    encoder:
      resolution: {value: 3.0679615757712823e-07, unit: rad, source: "2 pi / 20480000 counts per rev: seed 004 section 4 (5000 pulses/rev); assumed sin/cos periods interpolated x4096 by the drive (3.07e-7 rad/count)"}
  ratings:
    policy: warn
    speed: {value: 57.5958653, unit: "rad/s", source: "seed 004 section 4 (550 rpm)"}
# What the plant does once its command watchdog trips (core/plant/safe_action.py), to the end of the run.
safe_action:
  kind: hold_position
  reason: >-
    Zero torque would drop the plate under gravity onto the arms' end stops (the plant has no friction). A stiff
    PD on the encoder positions about the position latched at the trip, plus the paper model's gravity term
    G(q) (seed 004 eq 3) at that position, stops the arms within millimetres at the plate and holds them there.
    With the 1 kg payload (veloce_payload_1kg, unknown to the nominal model) the PD carries the missing 2.2 N*m
    on each lower-part arm with a static error of 5.6e-4 rad (0.25 mm of the lower part, 0.9 deg of tool angle).
  watchdog_timeout: {value: 0.001, unit: s, source: "assumed: 10 periods of the 10 kHz loop (seed 004 section 4, Ts = 0.1 ms)"}
  gravity_compensation: true
  gains:
    kp: {value: 4000.0, unit: "N*m/rad", source: "seed 004 Table 1 (K_p of PD), the stiffness the seed holds the robot with: on the plant's actuator-space modes of 0.058-0.129 kg*m^2 (start pose) wn = 176-262 rad/s, wn T = 0.026 at 10 kHz, far above the gravity stiffness |dG/dq| = 1.1 N*m/rad"}
    kd: {value: 40.0, unit: "N*m*s/rad", source: "assumed: critically damped on the 0.093 kg*m^2 arm (2 sqrt(kp J) = 38.6), zeta 0.88-1.31 over the modes (the seed's 6 N*m*s/rad gives 0.2); sampled with ZOH, the backward-difference velocity and its filter at 10 kHz the spectral radius is 0.990 < 1"}
    velocity_filter_tau: {value: 0.001, unit: s, source: "assumed: 10 periods; without it one count of the x4 encoder (veloce_x4_encoder, 3.1e-4 rad in 0.1 ms = 3.1 rad/s) would put 126 N*m through kd, the drive's limit; the phase lag at wn is at most 15 deg"}
