# arrow_pyramid_pidff_pass without the regularisation of seed 002 section 3.2 (R_m = I in eq 43-46): the same
# Table 2 gains, anti-windup and feedforward. The null-space part of the joint error, which the plant's assembly
# offsets create, winds up in the integral until the actuators saturate against each other (section 3.2.1).
name: arrow_pyramid_pid_noreg_pass
extends: arrow_pyramid_pidff_pass
controllers:
  - {name: module_controller, scheme: pid_noreg, gains: arrow_pidff_module, actuators: [q1, q2, q3, q4, q5, q6]}
  - {name: turntable_controller, scheme: pid_noreg, gains: arrow_pidff_turntable, actuators: [qT1, qT2]}
paper: inherit
