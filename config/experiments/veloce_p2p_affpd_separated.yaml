# veloce_p2p_affpd with the converging adaptation gains (config/controllers/veloce_affpd_separated.yaml: adaptation
# slower than the PD loop, low-pass on the adaptation signal) instead of the seed's Table 1 K.
name: veloce_p2p_affpd_separated
extends: veloce_p2p_affpd
controller:
  gains: veloce_affpd_separated
paper:                           # seed 004 Table 2 is for its Table 1 gains (veloce_p2p_affpd); shown for scale
  inherit: true
  source: "seed 004 Table 2, simulation, with the paper's Table 1 gains (not these)"
