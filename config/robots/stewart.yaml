# 6-UPS Stewart-Gough platform of seed 000 (Shukla et al., PID + compensator), driven by six
# coreless DC motors through a 16:1 reduction and a 2 mm-lead ball screw per leg.
# Every physical value: {value, unit (SI), source}. Unit repairs of Table 1 follow
# /work/shared/notes/pkm-parameters.md section 1.1 (reasoning repeated in each source).
name: stewart
model: stewart
description: >
  Joint layout (not in the seed; standard 6-6 zig-zag convention, notes 1.3): platform joints
  of pair k (k = 0, 1, 2) at 120 deg k -/+ La/2 on radius ra; base joint pairs centred at
  120 deg k + 60 deg with joints at -/+ Lb/2 on radius rb; leg 2k joins the platform joint at
  120k - La/2 to the base joint at 120k - 60 + Lb/2, leg 2k+1 the one at 120k + La/2 to
  120k + 60 - Lb/2 (each upper joint to its nearest lower joint). Home: platform joint plane
  H above the base joint plane, level, yaw 0; every leg is then 0.34549 m long joint to joint.
  Task coordinates X = (x, y, z, roll, pitch, yaw) relative to home, R = Rz(yaw) Ry(pitch)
  Rx(roll). Actuated coordinates: the six motor shaft angles theta_m = 2 pi gamma
  (l - l_home) / Lbs [rad], zero at home; commands are motor voltages [V].
  Reading of lio (0.250 m, "middle actuator length"): it cannot be the joint-to-joint length
  (0.3455 m at home from H, ra, rb, La, Lb), so it is read as the length of the actuator body:
  the cylinder (rotating part, mb, ib) has its COM lio/2 above the base universal joint, the
  piston (actuating part, ma, ia) its COM lio/2 below the platform spherical joint (Meng-type
  leg split). ia and ib are transverse inertias about each part's own COM (both match a
  uniform rod of ~0.134 m: m L^2 / 12).
  Drive train (pkm_ros/core/plant/dc_motor.py): leg force F = eta Kt k i with k = 2 pi gamma
  / Lbs = 50265 rad/m and eta = 1 (assumed: no screw/gear losses, no friction); the rotor and
  screw inertia enter the Pinocchio model as `model.armature` on the prismatic joints,
  k^2 J_rotor + (2 pi / Lbs)^2 J_screw = 470.6 kg of reflected mass per leg (the legs and
  platform weigh ~2 kg in all, so each motor sees an almost constant load). The drive clips
  the voltage to the supply and lowers it so that |i| <= i_max. Sensors: a motor encoder per
  leg (encoder_counts_per_rev) and the drive's current measurement (exact at the sample
  instant); no speed sensor.
parameters:
  # -- geometry, Table 2 ----------------------------------------------------------------------
  H:    {value: 0.227, unit: m, source: "seed 000 Table 2 (total height H), read as the home distance between the joint planes"}
  ra:   {value: 0.110, unit: m, source: "seed 000 Table 2 (upper joint radius)"}
  rb:   {value: 0.345, unit: m, source: "seed 000 Table 2 (lower joint radius)"}
  La:   {value: 0.6457718232379019, unit: rad, source: "seed 000 Table 2 (upper joint spacing 37 deg, angle between the two joints of a pair)"}
  Lb:   {value: 0.2792526803190927, unit: rad, source: "seed 000 Table 2 (lower joint spacing 16 deg)"}
  lio:  {value: 0.250, unit: m, source: "seed 000 Table 2 (middle actuator length); read as the actuator body length placing both leg COMs (see description)"}
  # -- inertia, Table 2 -----------------------------------------------------------------------
  mp:   {value: 1.4235, unit: kg, source: "seed 000 Table 2 (upper platform mass)"}
  platform_ixx: {value: 4.3060875e-3, unit: "kg*m^2", source: "assumed: Table 2 gives no platform inertia (I_pp of eq 34); uniform thin disc of radius ra, mp ra^2 / 4"}
  platform_izz: {value: 8.612175e-3, unit: "kg*m^2", source: "assumed: uniform thin disc of radius ra, mp ra^2 / 2"}
  ma:   {value: 0.37, unit: kg, source: "seed 000 Table 2 (actuator's actuating part mass), modelled as the piston moving with the leg extension"}
  mb:   {value: 0.06, unit: kg, source: "seed 000 Table 2 (actuator's rotating part mass), modelled as the cylinder on the base universal joint"}
  ia:   {value: 0.00055, unit: "kg*m^2", source: "seed 000 Table 2 (actuating part inertia), read as transverse, about the part's COM"}
  ib:   {value: 0.00009, unit: "kg*m^2", source: "seed 000 Table 2 (rotating part inertia), read as transverse, about the part's COM"}
  ia_axial: {value: 1.85e-5, unit: "kg*m^2", source: "assumed: not in the seed; piston as a solid cylinder of radius 10 mm, ma r^2 / 2"}
  ib_axial: {value: 6.75e-6, unit: "kg*m^2", source: "assumed: not in the seed; cylinder as a solid cylinder of radius 15 mm, mb r^2 / 2"}
  # -- transmission, Table 2 ------------------------------------------------------------------
  gamma: {value: 16.0, unit: "1", source: "seed 000 Table 2 (reduction ratio from actuator to motor): 16 motor turns per screw turn"}
  Lbs:  {value: 0.002, unit: m, source: "seed 000 Table 2 (lead of ball screw, per screw revolution)"}
  half_stroke: {value: 0.080, unit: m, source: "assumed: not in the seed; +-80 mm about the home length covers the whole section-4 workspace box (its extremes, at the corners of the 6-D box, need -61.7 mm and +72.9 mm; eq 51 needs -32.3 .. +36.3 mm) and keeps the shortest leg (0.2655 m) longer than the actuator body lio"}
  # -- workspace, section 4 -------------------------------------------------------------------
  x_max:     {value: 0.020, unit: m, source: "seed 000 section 4 (Xmax)"}
  y_max:     {value: 0.020, unit: m, source: "seed 000 section 4 (Ymax)"}
  z_max:     {value: 0.017, unit: m, source: "seed 000 section 4 (Zmax)"}
  roll_max:  {value: 0.17453292519943295, unit: rad, source: "seed 000 section 4 (phi_max = 10 deg)"}
  pitch_max: {value: 0.17453292519943295, unit: rad, source: "seed 000 section 4 (theta_max = 10 deg)"}
  yaw_max:   {value: 0.3490658503988659, unit: rad, source: "seed 000 section 4 (psi_max = 20 deg)"}
  # -- coreless DC motor rotor, Table 1 (units repaired; its electrics are under plant) --------
  J_rotor: {value: 1.85e-7, unit: "kg*m^2", source: "seed 000 Table 1 prints 1.85 kgm2; read as 1.85 g*cm^2 (tau_m = Ra J / (Kt Ke) = 4.8 ms, typical; 1.85 kg*m^2 would give 4.8e4 s) (notes 1.1)"}
  J_screw: {value: 3.2e-7, unit: "kg*m^2", source: "assumed: steel ball screw 8 mm x 0.1 m, rho pi r^4 L / 2 = 3.2e-7 (notes 1.3 write 3e-6, a factor 10 too large); it turns at motor speed / gamma, so it adds only J_screw / gamma^2 = 1.2e-9 to the rotor's 1.85e-7"}
plant:
  # One ClosedChainPlant: platform free-flyer + six U-P legs closed by 3D contacts at the
  # spherical joints, explicit midpoint rule (RK2), one 100 us substep per 10 kHz period, the
  # motors' RL circuits integrated exactly over each half substep (Strang split). Corrector
  # critically damped at w = 5000 1/s: Kp = w^2, Kd = 2 w, w h = 0.5 (|R| = 0.625 < 1).
  integrator:
    max_substep_s: 1.0e-4
    baumgarte_kp: 2.5e7
    baumgarte_kd: 1.0e4
  actuators:
    type: dc_motor_ball_screw   # coreless DC motor, 16:1 gear, 2 mm ball screw (Table 1-2)
    torque_constant:   {value: 0.0117, unit: "N*m/A", source: "seed 000 Table 1 prints 0.0117 mNm/A; unit typo: Ke = 0.00123 V/rpm = 0.01175 V*s/rad equals Kt in SI, so Kt = 11.7 mN*m/A (notes 1.1)"}
    back_emf_constant: {value: 0.011745634800260429, unit: "V*s/rad", source: "seed 000 Table 1 (0.00123 V/rpm) converted: 0.00123 * 60 / (2 pi)"}
    resistance:        {value: 3.6, unit: ohm, source: "seed 000 Table 1 (armature resistance)"}
    inductance:        {value: 2.2e-4, unit: H, source: "seed 000 Table 1 prints 0.00022 mH; read as 0.22 mH (tau_e = La/Ra = 61 us, typical of a 5 W coreless motor; 0.22 uH would give an unphysical 61 ns) (notes 1.1)"}
    current_limit:     {value: 3.4, unit: A, source: "seed 000 Table 1 (maximum current Ia,max); enforced by the drive, which limits the applied voltage so |i| <= i_max"}
    supply_voltage:    {value: 48.0, unit: V, source: "assumed: the eq-51 trajectory needs up to 2.2e3 rad/s (21 krpm, above the 8200 rpm rating, notes 1.3), i.e. 26 V of back-emf; a 48 V bus (standard) gives the current loop headroom so no reference is ever clipped by the supply"}
  sensors:
    encoder:
      resolution: {value: 0.0015339807878856412, unit: rad, source: "assumed: 1024-line incremental encoder on the motor shaft, x4 quadrature: 2 pi / 4096 rad (30 nm of leg travel)"}
    drive_current: {}         # the drive measures the armature current (exact at the sample)
  ratings:
    # The eq-51 trajectory needs about 21 krpm (notes 1.3): reported, not enforced.
    policy: warn
    speed:   {value: 858.7019919812102, unit: "rad/s", source: "seed 000 Table 1 (rated speed 8200 rpm)"}
    current: {value: 3.4, unit: A, source: "seed 000 Table 1 (Ia,max)"}
    voltage: {value: 12.0, unit: V, source: "assumed: notes 1.1 propose 12 V nominal (Ia,max = 3.4 A is about the stall current 12 V / 3.6 ohm); the drive's bus is 48 V"}
# What the plant does once its command watchdog trips (core/plant/safe_action.py), to the end of the run.
safe_action:
  kind: zero_command
  reason: >-
    0 V on every motor, i.e. the armature short-circuited through the drive: the back-emf then brakes each leg with
    F = -(eta Kt Ke k^2 / R) l_dot = -96.4 kN*s/m x l_dot (k = 50265 rad/m), so the 8.1 N of gravity per leg at home
    (platform_inverse_dynamics at rest) lets the platform sink at only 84 um/s of leg travel, 0.8 mm over a 10 s run
    against the +-80 mm stroke, with a 4.9 ms time constant on the 472 kg reflected leg mass; from speed the drive's
    3.4 A limit caps the braking force at 2 kN per leg (a 44 mm/s leg stops in about 10 ms). It needs no encoder and
    no model, and it is passive, so it stays stable whatever the platform does. A position hold in volts would
    have to model the electrics inside the law; the short circuit already holds the platform to within tens of um.
  watchdog_timeout: {value: 0.001, unit: s, source: "assumed: 10 periods of the 10 kHz loop (stewart_sine_cascade): at the 48 V supply a held command moves a leg from rest by at most 48 V / (Ke k) x 1 ms = 81 um"}
