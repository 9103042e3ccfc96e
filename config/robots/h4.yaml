# H-4 5-axis hybrid of seed 003 ("Embedded Force Control for a Hybrid 5-Axis H-4 Family Parallel Manipulator"):
# a Pierrot/Company H4 (4 rotary motors, rear arms, forearm parallelograms, articulated travelling plate) plus a
# tilting rotary table carrying the workpiece and the force sensor. Every physical value: {value, unit (SI), source}.
# The seed gives the control laws, gains and the friction table but no geometry or masses: those are the set
# proposed in shared notes pkm-parameters.md section 4.3, split into bodies here.
#
# World frame: z up, gravity -z. The H4 is wall-mounted (motor plane y = base_y, rotation axis e = +y horizontal),
# so its plate rotation is the tool tilt ("pitch", about +y); the table tilts the workpiece about +x ("alpha").
# Why a tilting and not a turning table: with a vertical turntable and one tool tilt, the tool normal on a circle
# of constant Zw needs a constant tilt and a full turn of the table, while seed 003 section 2 (Fig. 5) describes
# the tool orientation and the table angle as sinusoidal like Xw and Yw; two orthogonal tilts give exactly that.
name: h4
model: h4
description: >
  Four motors at the corners of a 0.30 m square in a vertical wall plane, tangential axes; rear arms and
  parallelogram forearms; chains 2, 3 hold the left side bar, chains 1, 4 the right one; the central bar, joined to
  both by revolute joints of axis e, carries the tool and turns by theta = asin(Delta / c). Table axis: world x
  through the origin; the workpiece frame is the table frame (origin on the table axis, Zw normal to the table).
parameters:
  base_origin:         {value: [0.0, 0.40, 0.22], unit: m, source: "proposed: motor-square centre 0.40 m behind the table axis and 0.22 m above it, so the plate hangs 0.40 m from the wall with the arms near 27 deg at the circle (notes 4.3 give no mounting)"}
  motor_half_side:     {value: 0.15,  unit: m, source: "proposed: notes 4.3, motor axes at the corners of a 0.30 x 0.30 m square"}
  rear_arm_length:     {value: 0.20,  unit: m, source: "proposed: notes 4.3 (L = 0.20 m)"}
  forearm_length:      {value: 0.45,  unit: m, source: "proposed: notes 4.3 (l = 0.45 m)"}
  side_bar_length:     {value: 0.10,  unit: m, source: "proposed: notes 4.3 (side bars 0.10 m; forearms attached at their ends)"}
  central_bar_length:  {value: 0.08,  unit: m, source: "proposed: notes 4.3 (c = 0.08 m; theta = asin(Delta / c))"}
  tool_length:         {value: 0.10,  unit: m, source: "proposed: tool tip 0.10 m from the central bar's centre (a spindle-like tool; the seed gives none)"}
  q_min:               {value: -0.5,  unit: rad, source: "proposed: end stop at -29 deg (arm towards the wall); the circle needs about +13 deg"}
  q_max:               {value: 1.5,   unit: rad, source: "proposed: end stop at +86 deg; the circle needs about +45 deg"}
  pitch_limit:         {value: 0.7854, unit: rad, source: "proposed: +-45 deg stroke of the central bar's revolute joints (Delta = +-57 mm of side-bar displacement); the circle needs +-16.9 deg"}
  table_pivot:         {value: [0.0, 0.0, 0.0], unit: m, source: "proposed: the table axis (world x) through the world origin; workpiece frame origin on it"}
  alpha_limit:         {value: 0.7854, unit: rad, source: "proposed: +-45 deg tilting-table stroke; the circle needs +-16.9 deg"}
  home_pose:           {value: [0.0, 0.0, 0.12, 0.0, 0.0], unit: "m, m, m, rad, rad", source: "proposed: centre of the working volume above the workpiece (start of FK's Newton)"}
  gravity:             {value: 9.81,  unit: "m/s^2", source: "standard gravity, along -z_W; the seed's eq 1 keeps g(q)"}
  rear_arm_mass:       {value: 0.30,  unit: kg, source: "proposed: notes 4.3 (rear arm 0.30 kg)"}
  rear_arm_com:        {value: 0.10,  unit: m, source: "proposed: uniform arm, L/2"}
  rear_arm_inertia:    {value: 0.004, unit: "kg*m^2", source: "proposed: uniform arm about the motor axis, m L^2 / 3"}
  rotor_inertia:       {value: 0.002, unit: "kg*m^2", source: "proposed: notes 4.3 (motor + gearhead reflected inertia 2e-3 kg m^2)"}
  forearm_mass:        {value: 0.10,  unit: kg, source: "proposed: notes 4.3 (0.10 kg per parallelogram)"}
  forearm_inertia:     {value: 0.0016875, unit: "kg*m^2", source: "proposed: uniform bars, m l^2 / 12 about the centre (the plant's truth; the paper model's split masses amount to m l^2 / 4)"}
  side_bar_mass:       {value: 0.15,  unit: kg, source: "proposed: notes 4.3 (side bars 0.15 kg each)"}
  central_bar_mass:    {value: 0.10,  unit: kg, source: "proposed: notes 4.3 (central bar 0.10 kg)"}
  central_bar_inertia: {value: 5.333333e-5, unit: "kg*m^2", source: "proposed: uniform bar, m c^2 / 12 about its centre"}
  tool_mass:           {value: 0.50,  unit: kg, source: "proposed: notes 4.3 (tool 0.5 kg)"}
  tool_com:            {value: 0.05,  unit: m, source: "proposed: uniform tool, centre of mass halfway to the tip"}
  tool_inertia:        {value: 4.166667e-4, unit: "kg*m^2", source: "proposed: uniform rod, m l_t^2 / 12 about its centre"}
  viscous_friction:    {value: 0.0,   unit: "N*m*s/rad", source: "seed 003 eq 1 has F q_dot but gives no value; the seed's only friction model is the Coulomb table (the controller's feed-forward), so the paper model's F is 0"}
  table_inertia:       {value: 0.02,  unit: "kg*m^2", source: "proposed: notes 4.3 (rotary table 0.02 kg m^2, rotor included) about its axis"}
  table_mass:          {value: 3.0,   unit: kg, source: "proposed: cradle of a small tilting table, balanced (centre of mass on the axis)"}
  workpiece_mass:      {value: 1.0,   unit: kg, source: "proposed: the spherical workpiece (a 150 mm radius cap, hollow; the seed gives none)"}
  workpiece_com:       {value: [0.0, 0.0, 0.08], unit: m, source: "proposed: 80 mm above the table axis, so the force sensor's tare must follow alpha"}
  workpiece_inertia:   {value: 0.004, unit: "kg*m^2", source: "proposed: about its centre of mass, each axis (m r^2 / 4 with r = 0.13 m)"}
plant:
  integrator:
    max_substep_s: 1.0e-4
    baumgarte_kp: 2.5e7
    baumgarte_kd: 1.0e4
  actuators:
    type: direct_drive
    effort_limit: {value: 30.0, unit: "N*m", source: "proposed: geared servo motors (e.g. 0.6 N m x 50); the 140 N contact of seed 003 Fig. 13 needs about 15 N m on an arm"}
  sensors:
    encoder:
      resolution: {value: 1.5339807878856412e-06, unit: rad, source: "proposed: 2 pi / 4096000 (a 1000-line x4 encoder behind a 1:1024 equivalent reduction); the seed gives none"}
  # Friction (core/plant/friction.py, table form): the seed's Coulomb table (the controller's feed-forward) plus
  # what a table cannot know: stiction above it, a Stribeck drop, viscous friction, presliding bristles.
  # Motors 1-4: the seed 003 section 2 lines, slopes converted from N*m/deg (q in deg) to N*m/rad (x 180/pi), q0 = the
  # home-pose angle (assumed encoder zero). Table (5th): no table in the seed; a constant proposed level.
  friction:
    coulomb_positive:        {value: [0.15, 0.15, 0.15, 0.3, 0.1], unit: "N*m", source: "seed 003 section 2 (t_friction1 offsets, q_dot > 0); table: proposed"}
    coulomb_negative:        {value: [0.1, 0.1, 0.1, 0.2, 0.1], unit: "N*m", source: "seed 003 section 2 (t_friction2 offsets, q_dot < 0); table: proposed"}
    coulomb_slope_positive:  {value: [0.1131191, -0.0646382, -0.1292765, -0.0064638, 0.0], unit: "N*m/rad", source: "seed 003 section 2: 0.0019743, -0.00112815, -0.0022563, -0.000112815 N*m/deg x 180/pi"}
    coulomb_slope_negative:  {value: [-0.1285087, -0.1939147, 0.0646382, 0.0646382, 0.0], unit: "N*m/rad", source: "seed 003 section 2: -0.0022429, -0.00338445, 0.00112815, 0.00112815 N*m/deg x 180/pi"}
    coulomb_position_offset: {value: [0.47055825, 0.47055825, 0.47055825, 0.47055825, 0.0], unit: rad, source: "assumed: the seed's q = 0 is the home pose (its encoder zero)"}
    coulomb_min:             {value: 0.05, unit: "N*m", source: "proposed: a Coulomb level is positive; the seed's lines are clipped at 50 mN m (the floor also bounds the bristle damping mode, friction.py)"}
    coulomb_max:             {value: 0.4,  unit: "N*m", source: "proposed: above the largest level the seed's lines reach over the circle (0.31 N m)"}
    static_excess:           {value: 0.05, unit: "N*m", source: "proposed: stiction 50 mN m above the Coulomb level (the table cannot know it)"}
    stribeck_velocity:       {value: 0.02, unit: "rad/s", source: "proposed: Stribeck drop over 0.02 rad/s (the circle's motors run at 0.05-0.2 rad/s)"}
    viscous:                 {value: 0.05, unit: "N*m*s/rad", source: "proposed: gearhead viscous friction (the paper model's F is 0)"}
    bristle_stiffness:       {value: 1.0e4, unit: "N*m/rad", source: "proposed: 20 urad of presliding at 0.2 N m; w = sqrt(1e4 / 0.01) = 1e3 rad/s, w h = 0.1"}
    bristle_damping:         {value: 0.5, unit: "N*m*s/rad", source: "proposed: bristle damping ratio 0.025 on a 0.01 kg m^2 joint, low enough that the damping mode (friction.py bound over the joint inertia) stays inside the 100 us substep's stability region"}
  ratings:
    policy: warn
    speed: {value: 10.0, unit: "rad/s", source: "proposed: geared output speed (about 100 rpm); the circle needs under 0.2 rad/s"}
# What the plant does once its command watchdog trips (core/plant/safe_action.py), to the end of the run.
safe_action:
  kind: hold_position
  reason: >-
    Zero torque would drop the plate and tool under gravity: the plant's arm friction (at most 0.45 N*m with
    stiction) is below the 0.8-1.5 N*m of gravity load at the Test 1 start pose. A stiff PD on every encoder
    position about the position latched at the trip, plus the paper model's gravity term at that pose (eq 1 at
    rest on the four motors; the table has no model in seed 003 and gets 0: its cradle is balanced, and the PD
    carries the workpiece's m g d sin(alpha) <= 0.55 N*m), holds tool and table.
  watchdog_timeout: {value: 0.010, unit: s, source: "assumed: 10 periods of the 1 kHz loop (notes 4.3)"}
  gravity_compensation: true
  gains:
    kp: {value: 800.0, unit: "N*m/rad", source: "assumed: J wn^2 with J = 0.051 kg*m^2 (the heaviest arm's effective inertia at the Test 1 start pose; the plant's actuator-space modes are 0.023-0.095 kg*m^2) and wn = 2 pi 20 Hz: wn = 92-185 rad/s over the modes, wn T <= 0.19 at 1 kHz; friction (<= 0.4 N*m) then leaves at most 5e-4 rad"}
    kd: {value: 13.0, unit: "N*m*s/rad", source: "assumed: 2 J wn (zeta = 1 on 0.051 kg*m^2; 0.74-1.51 over the modes); sampled with ZOH and the backward-difference velocity at 1 kHz the spectral radius is 0.935 < 1"}
