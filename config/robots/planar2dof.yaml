# 2-DOF planar parallel stage of seed 001 (Cheung & Hung, AIM 2005).
# Every physical value: {value, unit (SI), source}. Seed values are converted from the paper's mm.
name: planar2dof
model: planar2dof
description: >
  Two linear motors on one rail (d1 < d3), links l2 = l4 = l meeting at an outer joint, a belt
  keeping the end-effector platform from rotating; horizontal plane (no gravity).
parameters:
  l:            {value: 0.070,   unit: m,      source: "seed 001 Table I (l2 and l4 = 70 mm)"}
  r2:           {value: 0.043,   unit: m,      source: "seed 001 Table I (r2 = 43 mm); assumed measured from the slider-side joint (Fig. 2 not in the extracted text)"}
  r4:           {value: 0.046,   unit: m,      source: "seed 001 Table I (r4 = 46 mm); assumed measured from the slider-side joint, as r2"}
  dy:           {value: 0.010,   unit: m,      source: "seed 001 Table I (dy = 10 mm); read as the offset of G above the outer joint, which makes the paper's start point (109.5, 73.246) mm come out of mid-stroke actuators exactly"}
  m1:           {value: 0.7,     unit: kg,     source: "seed 001 Table I (m1 and m3)"}
  m3:           {value: 0.7,     unit: kg,     source: "seed 001 Table I (m1 and m3)"}
  m2:           {value: 0.104,   unit: kg,     source: "seed 001 Table I"}
  m4:           {value: 0.094,   unit: kg,     source: "seed 001 Table I"}
  mp:           {value: 0.034,   unit: kg,     source: "seed 001 Table I (end-effector)"}
  I2:           {value: 7.2e-5,  unit: "kg*m^2", source: "seed 001 Table I (about the link's centre of mass)"}
  I4:           {value: 5.5e-5,  unit: "kg*m^2", source: "seed 001 Table I (about the link's centre of mass)"}
  d1_min:       {value: 0.0595,  unit: m,      source: "seed 001 Table I (actuator ranges)"}
  d1_max:       {value: 0.0995,  unit: m,      source: "seed 001 Table I"}
  d3_min:       {value: 0.1195,  unit: m,      source: "seed 001 Table I"}
  d3_max:       {value: 0.1595,  unit: m,      source: "seed 001 Table I"}
plant:
  # One ClosedChainPlant (pkm_ros/core/plant/assembly.py): Pinocchio constraint dynamics by the
  # explicit midpoint rule (RK2) in substeps of at most max_substep_s (5 per 2 kHz period).
  # The Baumgarte corrector is critically damped at w = 5000 1/s (Kp = w^2, Kd = 2 w):
  # w h = 0.5 at h = 100 us, |R| = 0.625 < 1 (closed_chain.py gives the bound).
  integrator:
    max_substep_s: 1.0e-4
    baumgarte_kp: 2.5e7
    baumgarte_kd: 1.0e4
  actuators:
    type: force_source          # ironless linear motors, current loop taken as ideal
    effort_limit: {value: 40.0,    unit: N,      source: "assumed: seed 001 Table III gives a 3 A peak current but no force constant; ironless linear motors of this size give 10-20 N/A, and 40 N is 4x the 9.4 N the 70 ms quintic needs"}
  sensors:
    encoder:
      resolution: {value: 2.0e-7, unit: m, source: "seed 001 section IV (linear encoders, 0.2 um/count)"}
# What the plant does once its command watchdog trips (core/plant/safe_action.py), to the end of the run.
safe_action:
  kind: hold_position
  reason: >-
    Zero force is not safe: the plant has no friction, so after a trip mid-move (0.2 m/s on the seed 001 quintic)
    both sliders would coast on into their end stops. A stiff PD on the encoder positions about the position
    latched at the trip stops them within a fraction of a millimetre and holds there; no gravity compensation,
    since the stage lies in a horizontal plane (the model has no gravity term).
  watchdog_timeout: {value: 0.005, unit: s, source: "assumed: 10 periods of the 2 kHz loop (seed 001 section V): tolerates a few late samples, and a command held that long at the 40 N limit moves a 0.8 kg slider at most 0.6 mm from rest"}
  gravity_compensation: false
  gains:
    kp: {value: 5.0e+4, unit: N/m, source: "assumed: the planar2dof_pid design, m wn^2 with m = 0.8 kg (the plant's actuator-space modes are 0.74 and 0.82 kg at the start pose) and wn = 2 pi 40 Hz: wn T = 0.13 at 2 kHz"}
    kd: {value: 400.0, unit: "N*s/m", source: "assumed: 2 zeta m wn with zeta = 1 (0.99-1.04 on both modes); sampled with ZOH and the backward-difference velocity at 2 kHz the loop's spectral radius is 0.92 < 1"}
