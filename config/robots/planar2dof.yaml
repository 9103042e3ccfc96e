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
