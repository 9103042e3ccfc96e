# ARROW with PIDFF running any G-code program in machine coordinates from the program zero at the centre of the
# frustum's top face: `pkm run arrow_gcode --gcode MY.nc` (X Y Z [mm], A = theta_x, C = theta_z [deg]). Its own
# program is the pyramid's; --gcode sets the run's length to the new program's end plus the rest left here.
name: arrow_gcode
extends: arrow_pyramid_pidff
paper:
  source: "none: seed 002 reports Table 3 for its pyramid program only"
