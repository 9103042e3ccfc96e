%
(pkm demo: a five-pointed star of radius 40 mm in G91 incremental moves, then a)
(turn of the tool alone, C only: a rotary-only move, then back to the program zero)
G21 G91
G1 X0 Y40 F4800               (to the first tip, 80 mm/s)
X23.511 Y-72.361
X-61.554 Y44.721
X76.085 Y0
X-61.554 Y-44.721
X23.511 Y72.361
C25 F1200                     (rotary-only: 25 deg at 20 mm/s of path, rho = 0.05 m/rad)
G90 X0 Y0 C0 F4800
%
