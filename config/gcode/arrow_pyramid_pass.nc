%
(arrow_pyramid_pass.nc: one finishing stroke of the seed 002 pyramid, notes pkm-parameters.md 3.3:)
(the top edge of the 60 mm top square, from the program zero at its corner X-30 Z+30, the experiment origin,)
(the table first tilts to A = 30 deg towards the tool, then the tool swivels C 0 -> -10 deg along the edge;)
(F600 = 10 mm/s, points every 5 mm, machine coordinates in mm / deg.)
G21 G90
G1 A5 C0 F600
G1 A10 C0
G1 A15 C0
G1 A20 C0
G1 A25 C0
G1 A30 C0
G1 X5 A30 C-0.833
G1 X10 A30 C-1.667
G1 X15 A30 C-2.5
G1 X20 A30 C-3.333
G1 X25 A30 C-4.167
G1 X30 A30 C-5
G1 X35 A30 C-5.833
G1 X40 A30 C-6.667
G1 X45 A30 C-7.5
G1 X50 A30 C-8.333
G1 X55 A30 C-9.167
G1 X60 A30 C-10
%
