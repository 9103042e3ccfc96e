# arrow_pyramid_pidff_pass with a cutting force on the tool (and its reaction on the part) through the plant's
# external-wrench slot: config/robots/arrow_cutting.yaml (a constant 38 N plus a 400 Hz tooth ripple). The
# controllers are unchanged and do not know the force.
name: arrow_pyramid_pidff_pass_cutting
extends: arrow_pyramid_pidff_pass
robot: arrow_cutting
paper: inherit
