# Seed 002 section 5 on ARROW: the whole pyramid program (config/gcode/arrow_pyramid.nc, three finishing passes with
# the table tilts and tool swivels, about 122 s at 10 mm/s) tracked by PIDFF, as Fig. 28-33 and Table 3.
name: arrow_pyramid_pidff
extends: arrow_pyramid_pidff_pass
trajectory:
  file: gcode/arrow_pyramid.nc
  origin: [0.0, 0.50, 0.0, 0.0, 0.0]   # [m, m, m, rad, rad] program zero: centre of the frustum's top face
duration_s: 122.2                      # the program's motion ends at 121.94 s (`pkm path`)
paper: inherit
